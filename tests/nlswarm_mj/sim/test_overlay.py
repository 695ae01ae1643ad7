"""The numpy overlay: geometry of the top-down mapping and what each primitive paints."""

import numpy as np
import pytest

from nlswarm_mj.sim import overlay


def blank(h: int = 60, w: int = 80) -> np.ndarray:
    return np.zeros((h, w, 3), dtype=np.uint8)


def test_world_to_pixel_puts_top_right_corner_at_top_right():
    px = overlay.world_to_pixel([[0.0, 0.0], [5.0, 5.0], [-5.0, -5.0]], 10.0, 320, 240)
    np.testing.assert_allclose(px, [[160, 120], [280, 0], [40, 240]])


def test_world_to_pixel_margin_shrinks_scale():
    assert overlay.pixels_per_metre(10.0, 320, 240, margin=1.0) == pytest.approx(20.0)
    with pytest.raises(ValueError, match="arena_size"):
        overlay.world_to_pixel([0, 0], 0.0, 320, 240)


def test_disc_area_is_pi_r_squared():
    f = overlay.draw_disc(blank(), 40, 30, 10, (0, 0, 255))
    painted = (f[..., 2] == 255).sum()
    assert painted == pytest.approx(np.pi * 100, rel=0.05)
    assert f[30, 40, 2] == 255 and f[30, 55, 2] == 0


def test_label_inks_only_inside_its_box_and_differs_per_digit():
    f1 = overlay.draw_label(blank(), 40, 30, "1", (255, 255, 255), scale=2)
    f7 = overlay.draw_label(blank(), 40, 30, "7", (255, 255, 255), scale=2)
    rows, cols = np.nonzero(f1[..., 0])
    w, h = overlay.text_size("1", 2)
    assert rows.min() >= 30 - h // 2 - 1 and rows.max() <= 30 + h // 2 + 1
    assert cols.min() >= 40 - w // 2 - 1 and cols.max() <= 40 + w // 2 + 1
    assert not np.array_equal(f1, f7)


def test_label_rejects_unknown_characters():
    with pytest.raises(ValueError, match="cannot draw"):
        overlay.draw_label(blank(), 10, 10, "é", (255, 255, 255))


def test_line_is_continuous_and_clipped():
    f = overlay.draw_line(blank(), -10, 30, 100, 30, (255, 0, 0))
    assert (f[30, :, 0] == 255).all()
    assert f[..., 0].sum() == 255 * 80


def test_star_is_filled_at_centre_and_empty_between_tips():
    f = overlay.draw_star(blank(), 40, 30, 20, (255, 255, 0))
    assert f[30, 40, 0] == 255
    assert f[30 - 19, 40, 0] == 255  # top tip
    assert f[30 - 15, 40 + 12, 0] == 0  # notch between the top and upper-right tips


def test_bad_frame_is_refused():
    with pytest.raises(ValueError, match="uint8"):
        overlay.draw_disc(np.zeros((10, 10)), 5, 5, 2, (1, 1, 1))
