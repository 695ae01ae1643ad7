"""Videos are streamed frame by frame and written whole (mp4 or GIF) or not at all, and decode to
the frames given; bad paths are refused."""

from __future__ import annotations

import json
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import pytest

import nlp
from nlswarm_mj.app.episode_files import EpisodeFiles, run_and_write
from nlswarm_mj.app.pipeline import RunConfig, run_commands
from nlswarm_mj.app.video import VideoWriter, write_video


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


def test_frames_are_streamed_to_a_temp_file_and_renamed_when_closed(tmp_path: Path) -> None:
    target = tmp_path / "v.mp4"
    noise = np.random.default_rng(0).integers(0, 256, (120, 48, 64, 3), dtype=np.uint8)
    with VideoWriter(target, fps=10) as writer:
        for frame in noise:
            writer.append(frame)
            assert not target.exists()  # nothing under the real name while it is written
        (temp,) = tmp_path.iterdir()
        assert temp.name.startswith(".v.") and temp.stat().st_size > 0  # encoded as they came
    assert writer.frames == 120
    with imageio.get_reader(target) as reader:
        assert sum(1 for _ in reader) == 120
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.mp4"]


def test_a_failure_while_streaming_leaves_no_file(tmp_path: Path) -> None:
    target = tmp_path / "v.mp4"
    target_gif = tmp_path / "v.gif"
    for path in (target, target_gif):
        with pytest.raises(RuntimeError, match="diverged"):
            with VideoWriter(path, fps=10) as writer:
                for frame in _frames(5):
                    writer.append(frame)
                raise RuntimeError("the simulation diverged")
    assert list(tmp_path.iterdir()) == []


def test_a_writer_closed_without_frames_writes_nothing(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="at least one frame"):
        with VideoWriter(tmp_path / "v.mp4"):
            pass
    assert list(tmp_path.iterdir()) == []


def _short_episode(sink, steps: int = 12):
    config = RunConfig(n_agents=4, sim="kinematic", steps=steps, render=True, render_size=(240, 240))
    return run_commands("form a line at the top", [nlp.parse("form a line at the top")], config,
                        frame_sink=sink)  # fmt: skip


def test_an_episode_streams_one_frame_per_period_and_keeps_none(tmp_path: Path) -> None:
    files = EpisodeFiles(tmp_path / "episode.mp4", None, tmp_path / "result.json")
    result, written = run_and_write(_short_episode, files)
    assert result.frames == []  # streamed, not held
    with imageio.get_reader(written["video"]) as reader:
        decoded = [f for f in reader]
    assert len(decoded) == result.frame_count == result.steps + 1
    assert decoded[0].shape == (240, 240, 3)
    assert json.loads(files.json.read_text())["frames"] == result.frame_count


def test_a_failed_episode_leaves_no_video(tmp_path: Path) -> None:
    def fails_after_running(sink):
        _short_episode(sink, steps=5)
        raise RuntimeError("the simulation diverged at period 5")

    files = EpisodeFiles(tmp_path / "episode.mp4", None, None)
    with pytest.raises(RuntimeError, match="diverged"):
        run_and_write(fails_after_running, files)
    assert list(tmp_path.iterdir()) == []
