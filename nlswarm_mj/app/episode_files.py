"""What an episode leaves behind: the video, the paths plot, the JSON figures, a short table.

``nlswarm run``, ``nlswarm play`` and sequences all end here. Where the user names no file, the
outputs go to one folder per run (``pipeline.default_output_dir``: ``runs/<UTC time>-<slug>/``
under the current directory) as ``episode.mp4``, ``paths.png`` and ``result.json``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from nlswarm_mj.app.figures import check_figure_path, paths_figure
from nlswarm_mj.app.pipeline import EpisodeResult, FrameSink
from nlswarm_mj.app.video import VIDEO_SUFFIXES, VideoWriter, write_video
from nlswarm_mj.sim.env import METADATA

DEFAULT_NAMES = {"video": "episode.mp4", "plot": "paths.png", "json": "result.json"}
"""File names inside the default output folder."""


@dataclass(frozen=True)
class EpisodeFiles:
    """Where one episode's outputs go (None: not written)."""

    video: Path | None
    plot: Path | None
    json: Path | None

    @classmethod
    def resolve(
        cls,
        video: str | os.PathLike[str] | None,
        plot: str | os.PathLike[str] | None,
        json_path: str | os.PathLike[str] | None,
        folder: str | os.PathLike[str],
        want_video: bool = True,
        want_plot: bool = True,
    ) -> EpisodeFiles:
        """The named files; with none named, all three in ``folder`` (made when written). The
        paths plot is always wanted unless ``want_plot`` is False: naming only a video or a JSON
        puts it in ``folder`` rather than dropping it.

        Checked before the episode runs, so a bad path fails at once, not after the simulation.

        Raises:
            ValueError: a bad suffix or a missing folder for a named file.
        """
        if video is None and plot is None and json_path is None:
            base = _out_folder(folder)
            video = base / DEFAULT_NAMES["video"] if want_video else None
            plot = base / DEFAULT_NAMES["plot"] if want_plot else None
            return cls(video, plot, base / DEFAULT_NAMES["json"])  # the folder is made when they are written
        files = cls(*(None if p is None else Path(p) for p in (video, plot, json_path)))
        if files.video is not None:
            if files.video.suffix.lower() not in VIDEO_SUFFIXES:
                raise ValueError(
                    f"--video {str(files.video)!r} must end in one of {', '.join(VIDEO_SUFFIXES)}"
                )
            _check_folder("--video", files.video)
        if files.plot is not None:
            check_figure_path(files.plot)
        if files.json is not None:
            if files.json.suffix.lower() != ".json":
                raise ValueError(f"--json {str(files.json)!r} must end in .json")
            _check_folder("--json", files.json)
        if files.plot is None and want_plot:
            files = replace(files, plot=_out_folder(folder) / DEFAULT_NAMES["plot"])
        return files


def _out_folder(folder: str | os.PathLike[str]) -> Path:
    """The default output folder, refused if it is a file (it is made when written)."""
    base = Path(folder)
    if base.exists() and not base.is_dir():
        raise ValueError(f"--out {str(base)!r} is a file; give a folder")
    return base


def _check_folder(flag: str, path: Path) -> None:
    if path.is_dir():
        raise ValueError(f"{flag} {str(path)!r} is a folder; give a file path")
    if not path.parent.is_dir():
        raise ValueError(f"{flag} {str(path)!r}: folder {str(path.parent)!r} does not exist")


def run_and_write(
    episode: Callable[[FrameSink | None], EpisodeResult], files: EpisodeFiles
) -> tuple[EpisodeResult, dict[str, str]]:
    """Run ``episode`` (given where its frames go) with each frame streamed into ``files.video``
    as it is rendered, then write the plot and JSON; return the result and what went where.

    The video is whole or not at all: an episode that fails leaves none (and no temporary file).
    """
    if files.video is None:
        result = episode(None)
        return result, write_episode(result, files)
    folder = files.video.parent
    made = [p for p in (folder, *folder.parents) if not p.exists()]  # deepest first
    folder.mkdir(parents=True, exist_ok=True)
    try:
        with VideoWriter(files.video, fps=METADATA["render_fps"]) as video:
            result = episode(video.append)
    except BaseException:
        for path in made:  # a failed run leaves no empty output folder either
            try:
                path.rmdir()
            except OSError:
                break
        raise
    return result, write_episode(result, files, streamed=video.path)


def write_episode(
    result: EpisodeResult, files: EpisodeFiles, streamed: Path | None = None
) -> dict[str, str]:
    """Write the video, plot and JSON that ``files`` names; return what was written where.

    The JSON holds :meth:`EpisodeResult.as_dict` plus the paths of the other files. ``streamed``
    is the video :func:`run_and_write` already wrote, which is then only recorded.

    Raises:
        ValueError: a video was asked for but the episode was not rendered.
    """
    written: dict[str, str] = {}
    for path in (files.video, files.plot, files.json):
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
    if streamed is not None:
        written["video"] = str(streamed)
    elif files.video is not None:
        if not result.frames:
            raise ValueError("the episode was run without rendering; no video to write")
        fps = 1.0 / result.control_dt
        written["video"] = str(write_video(files.video, result.frames, fps=fps))
    if files.plot is not None:
        written["plot"] = str(paths_figure(result, files.plot))
    if files.json is not None:
        payload = {**result.as_dict(), "files": dict(written)}
        tmp = files.json.with_name(f".{files.json.name}.tmp")
        tmp.write_text(json.dumps(payload, indent=2, sort_keys=True, default=_jsonable) + "\n")
        os.replace(tmp, files.json)
        written["json"] = str(files.json)
    return written


def _jsonable(value: object) -> object:
    """numpy scalars and arrays in a payload become plain JSON values."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON-serialisable: {type(value).__name__}")


def summary_lines(result: EpisodeResult) -> list[str]:
    """The short result table ``nlswarm run`` prints: one block per command."""
    cfg = result.config
    lines = [
        f"{cfg.agent_type} x{cfg.n_agents} on {cfg.sim}, gating {'on' if cfg.gating else 'off'}, "
        f"seed {cfg.seed}; controllers: {', '.join(result.checkpoints.values())}"
    ]
    for k, segment in enumerate(result.segments, 1):
        d = segment.as_dict(result.control_dt)
        robots = int(np.isfinite(segment.final_distances).sum())
        arrived = int(round(segment.success_rate * robots))
        when = (
            f"yes, at {d['time_to_formation_s']:.1f} s" + (" of this command" if len(result.segments) > 1 else "")
            if segment.reached else f"no, not within {segment.steps * result.control_dt:.1f} s"
        )  # fmt: skip
        head = json.dumps(segment.command.as_dict())
        lines += [
            f"{k}. {head}" if len(result.segments) > 1 else f"command {head}",
            f"   {'formation reached':<20}{when}",
            f"   {'success rate':<20}{100 * segment.success_rate:.1f} % ({arrived}/{robots} robots "
            f"within {segment.success_radius:g} m)",
            f"   {'mean final distance':<20}{segment.mean_final_distance:.3f} m",
            f"   {'collisions':<20}{segment.collisions} robot-periods",
        ]
        if segment.driven is not None:
            lines.append(
                f"   {'following player':<20}agent {segment.driven}: mean distance to the moving "
                f"targets at most {segment.max_tracking_distance:.2f} m in the second half"
            )
            if segment.refusals:
                lines.append(f"   {'no room':<20}{segment.refusals} periods (formation kept)")
        if segment.room_point is not None:
            x, y = segment.room_point
            lines.append(
                f"   {'first':<20}agent {segment.command.agent} moved to ({x:.2f}, {y:.2f}) m, where the "
                f"{segment.command.shape} fits; the others then formed the {segment.command.shape} "
                f"{segment.command.preposition.replace('_', ' ')} it"
            )
        if segment.formation.scale < 1:
            lines.append(f"   {'shrunk to fit':<20}scale {segment.formation.scale:.2f}")
        misses = result.missed(segment)
        for k, miss in enumerate(misses):
            lines.append(f"   {'missed' if k == 0 else '':<20}{miss.line()}")
    lines.append(f"{'episode':<23}{result.steps * result.control_dt:.1f} s ({result.steps} periods), "
                 f"wall time {result.wall_s:.1f} s")
    return lines
