"""Videos are written whole (mp4 or GIF) and decode to the frames given; bad paths are refused."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import pytest

from nlswarm_mj.app.video import write_video


def _frames(n: int, h: int = 48, w: int = 64) -> list[np.ndarray]:
    return [np.full((h, w, 3), (10 * i) % 256, dtype=np.uint8) for i in range(n)]


def test_mp4_decodes_to_the_frame_count_and_leaves_no_temp_file(tmp_path: Path) -> None:
    path = write_video(tmp_path / "episode.mp4", _frames(15), fps=10)
    assert path == tmp_path / "episode.mp4"
    with imageio.get_reader(path) as reader:
        decoded = [f for f in reader]
    assert len(decoded) == 15
    assert decoded[0].shape == (48, 64, 3)
    assert abs(int(decoded[14].mean()) - 140) <= 3  # brightness of frame 14 survives the codec
    assert sorted(p.name for p in tmp_path.iterdir()) == ["episode.mp4"]


def test_gif_holds_every_frame(tmp_path: Path) -> None:
    path = write_video(tmp_path / "episode.gif", _frames(7, 31, 33), fps=5)
    assert len(imageio.mimread(path)) == 7


def test_existing_file_is_replaced(tmp_path: Path) -> None:
    target = tmp_path / "v.mp4"
    target.write_bytes(b"old")
    write_video(target, _frames(3), fps=10)
    assert target.stat().st_size > 3


@pytest.mark.parametrize(
    ("name", "message"),
    [("missing/v.mp4", "does not exist"), ("v.avi", "must end in"), ("v.txt", "must end in")],
)
def test_bad_paths_are_refused_with_a_clear_message(
    tmp_path: Path, name: str, message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        write_video(tmp_path / name, _frames(2))


def test_bad_frames_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="at least one frame"):
        write_video(tmp_path / "v.mp4", [])
    with pytest.raises(ValueError, match="first frame"):
        write_video(
            tmp_path / "v.mp4", [np.zeros((4, 4, 3), np.uint8), np.zeros((6, 4, 3), np.uint8)]
        )
    with pytest.raises(ValueError, match="uint8"):
        write_video(tmp_path / "v.mp4", [np.zeros((4, 4, 3), np.float32)])
    with pytest.raises(ValueError, match="fps"):
        write_video(tmp_path / "v.gif", _frames(2), fps=0)
