"""The bands around a video frame: caption, clock and key are drawn where a viewer looks."""

import numpy as np
import pytest

from nlswarm_mj.app import hud
from nlswarm_mj.sim.overlay import AGENT_COLORS

SCENE = (200, 200, 200)


def frame(title="form a circle around agent 1", status="forming a circle around agent 1",
          time_s=3.0, types=("holonomic", "tank")) -> np.ndarray:  # fmt: skip
    w, h = hud.scene_size((480, 480))
    scene = np.full((h, w, 3), SCENE, dtype=np.uint8)
    return hud.compose(scene, title, status, time_s, types)


def test_frame_keeps_the_asked_size_with_the_scene_between_the_bands():
    f = frame()
    header, footer = hud.bands(480)
    assert f.shape == (480, 480, 3)
    assert (f[header : 480 - footer] == SCENE).all()
    assert header % 2 == 0 and footer % 2 == 0


def test_caption_writes_the_title_in_white_and_the_status_in_amber():
    f = frame()
    header, _ = hud.bands(480)
    line = header // 2
    title, status = f[:line, :300], f[line:header, :300]
    assert (title == 255).all(axis=2).sum() > 100
    assert (np.abs(status.astype(int) - hud.STATUS_COLOR).sum(axis=2) < 30).sum() > 100
    other = frame(title="form a line at the top", status="agent 3 first drives to (1.0, 2.0)")
    assert not np.array_equal(f[:line, :300], other[:line, :300])
    assert not np.array_equal(f[line:header], other[line:header])


def test_clock_shows_the_time_at_the_right_of_the_title():
    header, _ = hud.bands(480)
    early, late = frame(time_s=1.0), frame(time_s=12.5)
    changed = np.nonzero((early[:header] != late[:header]).any(axis=2))
    assert changed[1].min() > 360  # only the clock's corner changed
    assert changed[0].max() < header // 2 + 2


def test_key_shows_each_type_present_in_its_colour():
    _, footer = hud.bands(480)
    for types in (("holonomic", "tank"), ("bicycle",), ("holonomic", "tank", "bicycle")):
        key = frame(types=types)[480 - footer :].reshape(-1, 3)
        present = {tuple(c) for c in np.unique(key, axis=0)}
        for kind, colour in AGENT_COLORS.items():
            assert (colour in present) == (kind in types), (types, kind)


def test_a_long_title_is_cut_before_the_clock():
    header, _ = hud.bands(480)
    f = frame(title="form a circle around agent 1 " * 5, time_s=1.0)
    g = frame(title="form a circle around agent 1 " * 5, time_s=99.0)
    changed = np.nonzero((f[:header] != g[:header]).any(axis=2))[1]
    clock_left = changed.min()
    title_ink = np.nonzero((f[: header // 2, :clock_left - 2] == 255).all(axis=2))[1]
    assert title_ink.max() < clock_left - 4  # the title stops short of the clock


def test_a_frame_too_small_for_the_bands_is_refused():
    with pytest.raises(ValueError, match="no room for the picture"):
        hud.scene_size((160, 60))
