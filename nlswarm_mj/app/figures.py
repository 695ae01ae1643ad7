"""The source paper's figures, drawn from this project's own runs (matplotlib, Agg backend).

- Fig. 2, :func:`paths_figure`: one episode seen from above: each robot's start as a square, its
  target as a star, its path as a line in its own colour, labelled with its number K; the
  formation's outline dashed, the object agent ringed, obstacles grey.
- Fig. 3, :func:`training_figure`: the prediction error over training beside the evaluation
  distance (``cml.plots.plot_training``), titled.
- Fig. 4: :func:`paths_figure` of an episode with lidar gating on and obstacles in the way; the
  title says how many robots reached their targets.

:func:`reproduce` runs what the figures need and writes all three: ``nlswarm figures --out DIR``.
Every file is written atomically (a temporary file in the same folder, then renamed), so a crash
never leaves half a PNG under the real name.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from cml.plots import plot_training
from cml.train import TrainLog
from nlswarm_mj.sim.world import Obstacle
from nlswarm_mj.app.pipeline import EpisodeResult

FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
"""File types the figures can be written as."""

FIG2_TEXT = "form a circle around agent 1"
"""The command of Fig. 2."""
FIG4_TEXT = "form a circle in the center"
"""The command of Fig. 4 (gating on, :data:`FIG4_OBSTACLES` in the way)."""
FIG4_OBSTACLES: tuple[Obstacle, ...] = (
    Obstacle(0.0, 2.6), Obstacle(-2.4, -0.4), Obstacle(2.2, -1.2), Obstacle(-0.6, -2.6),
)  # fmt: skip
"""Boxes (0.6 m) on the ways into the centre, where the robots of Fig. 4 must pass them."""


def check_figure_path(path: str | os.PathLike[str]) -> Path:
    """A writable figure path.

    Raises:
        ValueError: an unsupported suffix, a missing folder, or a folder given as the file.
    """
    target = Path(path)
    if target.suffix.lower() not in FIGURE_SUFFIXES:
        raise ValueError(
            f"figure path {str(target)!r} must end in one of {', '.join(FIGURE_SUFFIXES)}"
        )
    if target.is_dir():
        raise ValueError(f"figure path {str(target)!r} is a folder; give a file path")
    if not target.parent.is_dir():
        raise ValueError(
            f"cannot write figure {str(target)!r}: folder {str(target.parent)!r} does not exist"
        )
    return target


def save_figure(fig: Figure, path: str | os.PathLike[str], dpi: int = 130) -> Path:
    """Write ``fig`` to ``path`` atomically and close it.

    Raises:
        ValueError: as :func:`check_figure_path`.
    """
    target = check_figure_path(path)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix,
                                    dir=target.parent)  # fmt: skip
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        fig.savefig(tmp, dpi=dpi)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; a figure is for sharing
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
        plt.close(fig)
    return target


def _colours(n: int) -> list[Any]:
    cmap = plt.get_cmap("tab10" if n <= 10 else "tab20")
    return [cmap(i % cmap.N) for i in range(n)]


def draw_paths(ax: plt.Axes, result: EpisodeResult) -> None:
    """Draw one episode on ``ax``: arena, obstacles, outlines, paths, starts, targets, labels."""
    half = result.config.arena_size / 2.0
    ax.add_patch(Rectangle((-half, -half), 2 * half, 2 * half, fill=False, lw=1.5, color="0.3"))
    for o in result.config.obstacles:
        ax.add_patch(Rectangle((o.x - o.half_x, o.y - o.half_y), 2 * o.half_x, 2 * o.half_y,
                               color="0.55", zorder=1))  # fmt: skip
    for k, segment in enumerate(result.segments):
        last = k == len(result.segments) - 1
        outline = segment.formation.outline
        closed = np.vstack([outline, outline[:1]]) if segment.command.shape != "line" else outline
        ax.plot(*closed.T, ls="--", lw=0.8, color="0.4", alpha=1.0 if last else 0.4, zorder=2)
    colours = _colours(result.paths.shape[0])
    for i, (path, colour) in enumerate(zip(result.paths, colours)):
        ax.plot(*path.T, lw=1.2, color=colour, zorder=3)
        ax.plot(*path[0], marker="s", ms=7, color=colour, mec="k", mew=0.6, zorder=4)
        ax.annotate(str(i), path[0], xytext=(4, 4), textcoords="offset points", fontsize=7)
        for k, segment in enumerate(result.segments):
            target = segment.formation.targets[i]
            if np.isfinite(target).all():
                alpha = 1.0 if k == len(result.segments) - 1 else 0.35
                ax.plot(*target, marker="*", ms=11, color=colour, mec="k", mew=0.5,
                        alpha=alpha, zorder=5)  # fmt: skip
        if result.last.formation.object_agent == i:
            ax.plot(*path[-1], marker="o", ms=13, mfc="none", mec="k", mew=1.2, zorder=5)
        ax.plot(*path[-1], marker="o", ms=4, color=colour, mec="k", mew=0.4, zorder=5)
    ax.set_xlim(-half - 0.3, half + 0.3)
    ax.set_ylim(-half - 0.3, half + 0.3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.plot([], [], "s", color="0.6", mec="k", label="start")
    ax.plot([], [], "*", ms=10, color="0.6", mec="k", label="target")
    ax.plot([], [], "-", color="0.6", label="path")
    # below the axes: inside, any corner can hold robots (a formation "at the top right")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=3, fontsize=7, frameon=False)


def paths_title(result: EpisodeResult) -> str:
    """Default title: the text, simulator, types, how many robots arrived, and the two times named
    apart: when the formation was reached, and how long the episode ran."""
    last = result.last
    arrived = int(round(last.success_rate * np.isfinite(last.final_distances).sum()))
    total = int(np.isfinite(last.final_distances).sum())
    gating = "gating on" if result.config.gating else "gating off"
    if len(result.segments) > 1:
        reached = f"{sum(s.reached for s in result.segments)}/{len(result.segments)} formations reached"
    elif last.reached:
        reached = f"formation reached at {last.reached_at * result.control_dt:.1f} s"
    else:
        reached = "formation not reached"
    return (
        f'"{result.text}" — {result.config.sim}, {result.config.agent_type}, {gating}\n'
        f"{arrived}/{total} robots within {last.success_radius:g} m of their targets at the end\n"
        f"{reached}; episode {result.steps * result.control_dt:.1f} s"
    )


def paths_figure(
    result: EpisodeResult, path: str | os.PathLike[str], title: str | None = None
) -> Path:
    """Fig. 2 (and Fig. 4): the episode's paths, written to ``path``.

    Raises:
        ValueError: as :func:`check_figure_path`.
    """
    check_figure_path(path)
    fig, ax = plt.subplots(figsize=(6.2, 6.4), constrained_layout=True)
    draw_paths(ax, result)
    ax.set_title(title if title is not None else paths_title(result), fontsize=9)
    return save_figure(fig, path)


def training_figure(log: TrainLog, path: str | os.PathLike[str], title: str) -> Path:
    """Fig. 3: prediction error over training beside the evaluation distance, titled.

    Raises:
        ValueError: as :func:`check_figure_path`, or a log with no minibatches.
    """
    check_figure_path(path)
    if not log.prediction_error:
        raise ValueError("the training log has no minibatches to plot")
    fig = plot_training(log)
    fig.suptitle(title)
    return save_figure(fig, path)


def rl_curve_figure(curve: list[dict[str, float]], path: str | os.PathLike[str], title: str) -> Path:
    """The RL policy's learning curve: per rollout, the share of robots that arrived in the swarm
    episodes that ended in it and the robot episodes' mean return, over environment samples (``nlswarm rl train --plot``).

    Raises:
        ValueError: as :func:`check_figure_path`, or a curve with no rollouts.
    """
    check_figure_path(path)
    if not curve:
        raise ValueError("the learning curve has no rollouts to plot")
    samples = [p["samples"] for p in curve]
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.4))
    left.plot(samples, [100 * p["arrival_rate"] for p in curve])
    left.set(xlabel="environment samples (robot-periods)", ylabel="robots arrived per swarm episode (%)", ylim=(0, 102))
    right.plot(samples, [p["mean_return"] for p in curve])
    right.set(xlabel="environment samples (robot-periods)", ylabel="mean episode return")
    for ax in (left, right):
        ax.grid(alpha=0.3)
    fig.suptitle(f"{title} ({curve[-1]['wall_s']:.0f} s)")
    fig.tight_layout()
    return save_figure(fig, path)


def training_log_path(checkpoint: str | os.PathLike[str]) -> Path:
    """Where a checkpoint's training log lives: ``<name>.log.json`` beside ``<name>.safetensors``
    (``nlswarm train --log`` writes it; the shipped checkpoints have theirs)."""
    return Path(checkpoint).with_suffix(".log.json")


def load_training_log(path: str | os.PathLike[str]) -> TrainLog:
    """Read a ``TrainLog`` JSON.

    Raises:
        FileNotFoundError: no such file; the message says how to make one.
        ValueError: a file that is not a training log.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(
            f"no training log at {path}; write one with: nlswarm train ... --log {path}"
        )
    try:
        return TrainLog.load(path)
    except (ValueError, TypeError, KeyError) as err:
        raise ValueError(
            f"{path} is not a training log written by nlswarm train --log: {err}"
        ) from err


def reproduce(
    out: str | os.PathLike[str],
    run_episode: Callable[[str, bool, tuple[Obstacle, ...]], EpisodeResult],
    log: TrainLog | None,
    log_source: str,
    train_title: str,
) -> dict[str, Any]:
    """Write Fig. 2, 3 and 4 into the folder ``out``; return what each shows (for JSON).

    Args:
        out: an existing folder.
        run_episode: (text, gating, obstacles) -> the episode (the CLI binds world and seed).
        log: the training log for Fig. 3, or None when there is none (Fig. 3 is then skipped and
            the summary says why).
        log_source: where the log came from, or why there is none.
        train_title: Fig. 3's title.

    Raises:
        ValueError: ``out`` is not a folder.
    """
    folder = Path(out)
    if not folder.is_dir():
        raise ValueError(f"--out {str(out)!r} is not an existing folder")
    summary: dict[str, Any] = {}
    fig2 = run_episode(FIG2_TEXT, False, ())
    summary["fig2"] = {"path": str(paths_figure(fig2, folder / "fig2_paths.png")),
                       **_figures_of(fig2)}  # fmt: skip
    if log is not None:
        path = training_figure(log, folder / "fig3_training.png", train_title)
        summary["fig3"] = {"path": str(path), "log": log_source,
                           "minibatches": len(log.prediction_error),
                           "best_minibatch": log.best_minibatch}  # fmt: skip
    else:
        summary["fig3"] = {"path": None, "skipped": log_source}
    fig4 = run_episode(FIG4_TEXT, True, FIG4_OBSTACLES)
    summary["fig4"] = {"path": str(paths_figure(fig4, folder / "fig4_gated.png")),
                       **_figures_of(fig4)}  # fmt: skip
    return summary


def _figures_of(result: EpisodeResult) -> dict[str, Any]:
    d = result.as_dict()
    keys: Sequence[str] = ("text", "success_rate", "mean_final_distance", "reached", "steps",
                           "collisions", "config")  # fmt: skip
    return {k: d[k] for k in keys}
