"""MuJoCo physics against the kinematic baseline: the same commands and seeds, side by side.

For each agent type and each simulator, the controller trained on that simulator (its shipped
checkpoint, or one given) runs the same episodes (:func:`episode_plan`): without ``seeds``,
episode e holds command ``commands[e % len(commands)]`` from the start poses of seed e; with
``seeds``, every seed runs ``episodes`` episodes from its own start poses, episode e holding
command ``e % len(commands)`` (the default 4: each command once). Per (agent type, simulator):

- ``success_rate``: fraction of formation robots within one grid cell of their targets at the end,
  over all episodes;
- ``reached_rate``: fraction of episodes whose whole formation was reached (every robot within
  one cell and stopped);
- ``mean_final_distance`` (m), over all formation robots;
- ``mean_time_to_formation_s``: over the episodes that reached it (None if none did);
- ``collisions_per_episode``: robot-periods in contact;
- ``wall_s_per_episode``: seconds of stepping, planning and rendering (world building excluded).

Each row also holds ``seeds``, ``per_seed`` (the same figures per seed), ``pooled``,
``worst_seed`` (per figure, the seed and its value) and ``ci95``: the Wilson interval for the
success rate (over the pooled robots) and the reached rate (over the pooled episodes), a t
interval over the per-seed means for the distance and the time (one seed: a bootstrap over its
episodes with a fixed rng seed), the methods named under ``ci95.methods``
(:mod:`nlswarm_mj.app.seeds`).

``nlswarm compare`` writes them as JSON, as a markdown table (the README's) and as a figure.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from nlswarm_mj.agents import AGENT_TYPES
from nlswarm_mj.sim.backends import BACKENDS
from nlswarm_mj.app.figures import check_figure_path, save_figure
from nlswarm_mj.app import seeds as seed_stats
from nlswarm_mj.app import training
from nlswarm_mj.app.pipeline import EpisodeResult, RoomNotReached, RunConfig, run_commands
from nlswarm_mj.app.sequence import parse_sequence

COMMANDS: tuple[str, ...] = (
    "form a circle around agent 1",
    "form a line at the top",
    "form a square in the center",
    "form a triangle left of agent 4",
)
"""The commands every comparison cycles through."""


@dataclass(frozen=True)
class CompareConfig:
    """What to compare."""

    agent_types: tuple[str, ...] = ("holonomic",)
    """Agent types, one row pair each."""
    sims: tuple[str, ...] = BACKENDS
    """Simulators side by side (each with its own trained controller)."""
    episodes: int = 4
    """Episodes per (agent type, simulator), episode e from seed e; with ``seeds``, per seed."""
    seeds: tuple[int, ...] | None = None
    """Seeds whose start poses every command is run from (None: seeds 0..episodes-1, one
    episode each)."""
    commands: tuple[str, ...] = COMMANDS
    """Commands cycled through by the episodes."""
    n_agents: int = 10
    """Robots per episode."""
    steps: int = 600
    """Most control periods per episode."""
    gating: bool = True
    """Lidar gating."""
    arena_size: float = 10.0
    """Side of the square arena (m); each controller must cover it."""

    def __post_init__(self) -> None:
        for kind in self.agent_types:
            if kind not in AGENT_TYPES:
                raise ValueError(f"unknown agent type {kind!r}; allowed: {', '.join(AGENT_TYPES)}")
        for sim in self.sims:
            if sim not in BACKENDS:
                raise ValueError(f"unknown simulator {sim!r}; allowed: {', '.join(BACKENDS)}")
        if not self.agent_types or not self.sims or not self.commands:
            raise ValueError("compare needs at least one agent type, simulator and command")
        if not isinstance(self.episodes, int) or self.episodes < 1:
            raise ValueError(f"episodes must be a whole number >= 1, got {self.episodes!r}")
        if self.seeds is not None:
            object.__setattr__(self, "seeds", seed_stats.parse_seeds(self.seeds))


def episode_plan(config: CompareConfig) -> list[tuple[int, int]]:
    """(seed, command index) of every episode of one (agent type, simulator), in order."""
    n = len(config.commands)
    if config.seeds is None:
        return [(e, e % n) for e in range(config.episodes)]
    return [(s, e % n) for s in config.seeds for e in range(config.episodes)]


@dataclass
class Row:
    """The figures of one (agent type, simulator)."""

    agent_type: str
    sim: str
    checkpoint: str
    episodes: int
    success_rate: float
    reached_rate: float
    mean_final_distance: float
    mean_time_to_formation_s: float | None
    collisions_per_episode: float
    wall_s_per_episode: float
    per_episode: list[dict[str, Any]] = field(default_factory=list)
    robots: int = 0
    """Formation robots over every episode (success_rate = arrived / robots)."""
    arrived: int = 0
    seeds: list[int] = field(default_factory=list)
    per_seed: list[dict[str, Any]] = field(default_factory=list)
    """The row's figures per seed (``seed``, ``episodes``, ``reached`` k, and the rates and means)."""
    pooled: dict[str, Any] = field(default_factory=dict)
    """The row's figures over every seed (the same as its fields)."""
    worst_seed: dict[str, Any] = field(default_factory=dict)
    ci95: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class FailedEpisode:
    """An episode that ended before its formation was laid out (the object agent found no room)."""

    text: str
    seed: int
    robots: int
    """Formation robots that therefore did not reach a target."""
    reason: str


_FIGURES = {"success_rate": True, "reached_rate": True, "mean_final_distance": False,
            "mean_time_to_formation_s": False, "collisions_per_episode": False}  # fmt: skip
"""The figures of a row per seed, and whether higher is better (picks the worst seed)."""


def _seed_of(outcome: EpisodeResult | FailedEpisode) -> int:
    return outcome.seed if isinstance(outcome, FailedEpisode) else outcome.config.seed


def _row(kind: str, sim: str, checkpoint: str, outcomes: Sequence[EpisodeResult | FailedEpisode]) -> Row:
    """The row of ``outcomes``: pooled figures, per seed, the worst seed and the intervals."""
    row = _pooled_row(kind, sim, checkpoint, outcomes)
    seeds = list(dict.fromkeys(_seed_of(o) for o in outcomes))
    per_seed = []
    for seed in seeds:
        part = _pooled_row(kind, sim, checkpoint, [o for o in outcomes if _seed_of(o) == seed])
        per_seed.append({"seed": seed, "episodes": part.episodes, "reached": round(part.reached_rate * part.episodes),
                         "robots": part.robots, "arrived": part.arrived,
                         **{k: getattr(part, k) for k in _FIGURES}})  # fmt: skip
    ci: dict[str, Any] = {
        "success_rate": seed_stats.interval_json(seed_stats.wilson(row.arrived, row.robots)),
        "reached_rate": seed_stats.interval_json(seed_stats.wilson(round(row.reached_rate * row.episodes), row.episodes)),
    }  # fmt: skip
    methods = {"success_rate": seed_stats.RATE_CI + " (robots)", "reached_rate": seed_stats.RATE_CI + " (episodes)"}
    groups = {"mean_final_distance": [e.get("final_distances", []) for e in row.per_episode],
              "mean_time_to_formation_s": [[e["time_to_formation_s"]] for e in row.per_episode
                                           if e.get("time_to_formation_s") is not None]}  # fmt: skip
    for key, episode_values in groups.items():
        interval, methods[key] = seed_stats.mean_interval([p[key] for p in per_seed], episode_values)
        ci[key] = seed_stats.interval_json(interval)
    ci["methods"] = methods
    row.seeds = seeds
    row.per_seed = per_seed
    row.pooled = {"episodes": row.episodes, "reached": round(row.reached_rate * row.episodes),
                  "robots": row.robots, "arrived": row.arrived, **{k: getattr(row, k) for k in _FIGURES}}  # fmt: skip
    row.worst_seed = {k: seed_stats.worst(per_seed, k, better) for k, better in _FIGURES.items()}
    row.ci95 = ci
    return row


def _pooled_row(kind: str, sim: str, checkpoint: str, outcomes: Sequence[EpisodeResult | FailedEpisode]) -> Row:
    results = [r for r in outcomes if isinstance(r, EpisodeResult)]
    failed = [r for r in outcomes if isinstance(r, FailedEpisode)]
    distances = np.concatenate([r.last.final_distances for r in results]) if results else np.zeros(0)
    distances = distances[np.isfinite(distances)]
    arrived = distances <= results[0].last.success_radius if results else np.zeros(0, dtype=bool)
    times = [r.last.reached_at * r.control_dt for r in results if r.last.reached]
    robots = len(distances) + sum(f.robots for f in failed)
    row = Row(
        agent_type=kind, sim=sim, checkpoint=checkpoint, episodes=len(outcomes),
        success_rate=float(arrived.sum() / robots) if robots else 0.0,
        reached_rate=float(sum(r.last.reached for r in results) / len(outcomes)),
        mean_final_distance=float(distances.mean()) if len(distances) else float("nan"),
        mean_time_to_formation_s=float(np.mean(times)) if times else None,
        collisions_per_episode=float(np.mean([r.collisions for r in results])) if results else 0.0,
        wall_s_per_episode=float(np.mean([r.wall_s for r in results])) if results else 0.0,
        per_episode=[{"text": r.text, "seed": r.config.seed, "success_rate": r.last.success_rate,
                      "mean_final_distance": r.last.mean_final_distance, "reached": r.last.reached,
                      "time_to_formation_s": r.last.reached_at * r.control_dt if r.last.reached else None,
                      "final_distances": [float(d) for d in r.last.final_distances if np.isfinite(d)],
                      "steps": r.steps, "collisions": r.collisions, "wall_s": r.wall_s}
                     for r in results]
                    + [{"text": f.text, "seed": f.seed, "success_rate": 0.0, "reached": False,
                        "error": f.reason} for f in failed],
    )  # fmt: skip
    row.robots, row.arrived = robots, int(arrived.sum())
    return row


def compare(
    config: CompareConfig = CompareConfig(),
    checkpoints: Mapping[tuple[str, str], str | os.PathLike[str]] | None = None,
    progress: Callable[[str], None] | None = None,
) -> list[Row]:
    """Run every episode on every simulator for every agent type.

    Args:
        config: what to compare.
        checkpoints: (agent type, simulator) -> checkpoint, for controllers other than the
            shipped ones.
        progress: called with a line after each (agent type, simulator).

    Raises:
        FileNotFoundError: a controller missing (the message says how to train it).
        ValueError: a command that does not parse or fit.
    """
    commands = [parse_sequence(text) for text in config.commands]
    rows = []
    for kind in config.agent_types:
        for sim in config.sims:
            given = (checkpoints or {}).get((kind, sim))
            results = []
            for seed, k in episode_plan(config):
                run = RunConfig(n_agents=config.n_agents, agent_type=kind, sim=sim, gating=config.gating,
                                steps=config.steps, seed=seed, arena_size=config.arena_size)  # fmt: skip
                try:
                    results.append(run_commands(config.commands[k], commands[k], run,
                                                [given] if given else ()))  # fmt: skip
                except RoomNotReached as failure:  # a controller failure, counted, not a user error
                    results.append(FailedEpisode(config.commands[k], seed, config.n_agents - 1, str(failure)))
            checkpoint = str(given or training.default_checkpoint(kind, sim, config.arena_size))
            rows.append(_row(kind, sim, checkpoint, results))
            if progress is not None:
                row = rows[-1]
                progress(f"{kind} on {sim}: success {100 * row.success_rate:.1f} %, "
                         f"{row.wall_s_per_episode:.2f} s per episode")  # fmt: skip
    return rows


def as_json(rows: Sequence[Row], config: CompareConfig) -> dict[str, Any]:
    """The JSON of ``nlswarm compare``."""
    return {"config": asdict(config), "rows": [asdict(r) for r in rows]}


_LABELS = {"success_rate": "success rate", "reached_rate": "formations reached",
           "mean_final_distance": "mean final distance", "mean_time_to_formation_s": "time to formation"}  # fmt: skip


def _ci_cell(interval: list[float] | None, scale: float = 1.0, digits: int = 1) -> str:
    return "" if interval is None else f" [{scale * interval[0]:.{digits}f}–{scale * interval[1]:.{digits}f}]"


def markdown_table(rows: Sequence[Row], per_seed: bool | None = None) -> str:
    """The comparison as a markdown table, one line per (agent type, simulator), pooled over the
    seeds with the 95 % intervals in brackets; with ``per_seed`` (default: when some seed ran
    more than one episode, as with ``--seeds``), a second table, one line per seed."""
    head = ("| agent type | simulator | success rate | formations reached | mean final distance "
            "| time to formation | collisions / episode | wall time / episode |")  # fmt: skip
    lines = [head, "|---|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        when = "—"
        if r.mean_time_to_formation_s is not None:
            when = f"{r.mean_time_to_formation_s:.1f} s" + _ci_cell(r.ci95.get("mean_time_to_formation_s"))
        lines.append(
            f"| {r.agent_type} | {r.sim} | {100 * r.success_rate:.1f} %{_ci_cell(r.ci95.get('success_rate'), 100)} | "
            f"{round(r.reached_rate * r.episodes)}/{r.episodes}{_ci_cell(r.ci95.get('reached_rate'), 100, 0)} | "
            f"{r.mean_final_distance:.3f} m{_ci_cell(r.ci95.get('mean_final_distance'), digits=3)} | {when} | {r.collisions_per_episode:.1f} | {r.wall_s_per_episode:.2f} s |"
        )
    if per_seed is None:
        per_seed = any(p["episodes"] > 1 for r in rows for p in r.per_seed)
    if per_seed:
        lines += ["", "| agent type | simulator | seed | success rate | formations reached | mean final distance "
                      "| time to formation |", "|---|---|---:|---:|---:|---:|---:|"]  # fmt: skip
        for r in rows:
            worst = (r.worst_seed.get("success_rate") or {}).get("seed")
            for p in r.per_seed:
                when = "—" if p["mean_time_to_formation_s"] is None else f"{p['mean_time_to_formation_s']:.1f} s"
                mark = " (worst)" if p["seed"] == worst else ""
                lines.append(f"| {r.agent_type} | {r.sim} | {p['seed']}{mark} | {100 * p['success_rate']:.1f} % | "
                             f"{p['reached']}/{p['episodes']} | {p['mean_final_distance']:.3f} m | {when} |")
        lines.append("")
        lines.append("95 % intervals in brackets: " + "; ".join(
            f"{_LABELS.get(k, k)}: {v}" for k, v in rows[0].ci95.get("methods", {}).items()))
    return "\n".join(lines) + "\n"


def compare_figure(rows: Sequence[Row], path: str | os.PathLike[str]) -> Path:
    """Bars per agent type, one per simulator: success rate, time to formation, wall time.

    Raises:
        ValueError: as ``figures.check_figure_path``.
    """
    check_figure_path(path)
    return save_figure(draw_compare(rows), path)


def draw_compare(rows: Sequence[Row]) -> plt.Figure:
    """The figure :func:`compare_figure` saves, left open so its bars can be read back."""
    kinds = list(dict.fromkeys(r.agent_type for r in rows))
    sims = list(dict.fromkeys(r.sim for r in rows))
    panels = (("success_rate", "success rate (%)", 100.0),
              ("mean_time_to_formation_s", "time to formation (s)", 1.0),
              ("wall_s_per_episode", "wall time per episode (s)", 1.0))  # fmt: skip
    fig, axes = plt.subplots(1, len(panels), figsize=(4.0 * len(panels), 3.4),
                             constrained_layout=True)  # fmt: skip
    width = 0.8 / len(sims)
    for ax, (key, label, scale) in zip(axes, panels):
        for j, sim in enumerate(sims):
            values = []
            for kind in kinds:
                row = next((r for r in rows if r.agent_type == kind and r.sim == sim), None)
                value = None if row is None else getattr(row, key)
                values.append(np.nan if value is None else scale * value)
            ax.bar(np.arange(len(kinds)) + (j - (len(sims) - 1) / 2) * width, values, width,
                   label=sim)  # fmt: skip
        ax.set_xticks(np.arange(len(kinds)), kinds)
        ax.set_ylabel(label)
    axes[0].legend(loc="lower right")
    fig.suptitle("MuJoCo physics vs kinematic baseline (same commands and seeds)")
    return fig
