"""What a sweep reports: the results JSON, pooled rows over seeds, the markdown table, the figure.

A pooled row is one (controller, agent type, simulator) over the seeds that finished: the
evaluation figures pooled with ``evaluation.SeedsResult`` (Wilson intervals for the rates, a t
interval over the per-seed means for the means, the worst seed per figure: ``seeds`` says why),
and the training wall time and environment samples as a mean with a t interval over the seeds
and the worst (largest) seed.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from nlswarm_mj.app import seeds as seed_stats
from nlswarm_mj.app.evaluation import EvalResult, SeedsResult
from nlswarm_mj.app.sweep import SweepConfig, grid, write_bytes_atomic

TRAIN_FIGURES = ("wall_time_s", "env_samples")
"""Training figures pooled over seeds (lower is better for both)."""


def payload_for(config: SweepConfig, rows: Mapping[str, dict], engine: dict[str, Any],
                ran: Sequence[str]) -> dict[str, Any]:
    """The results JSON: engine, settings, one row per cell, pooled rows, what this run did.

    Rows of ``rows`` outside this grid (an earlier run's other seeds) are kept in ``cells`` but
    not pooled: the pooled rows are over this command's grid."""
    cells = config.cells()
    keys = [c.key for c in cells]
    in_grid = set(keys)
    status = {k: rows.get(k, {}).get("status") for k in keys}
    return {
        "kind": "nlswarm-sweep", **engine, "config": config.to_dict(), "cell_settings": config.cell_settings(),
        "checkpoints": "shipped" if config.shipped else "trained per cell (seeded by the cell's seed)",
        "cells": [rows[k] for k in keys if k in rows] + [r for k, r in rows.items() if k not in in_grid],
        "pooled": [pooled_row(group, [rows.get(c.key) for c in members], [c.seed for c in members])
                   for group, members in grid(cells).items()],
        "run": {"ran": list(ran), "skipped": [k for k in keys if status[k] == "ok" and k not in ran],
                "failed": [k for k in keys if status[k] == "failed"],
                "not_done": [k for k in keys if status[k] is None]},
    }  # fmt: skip


def eval_result(row: dict) -> EvalResult:
    """A finished cell's evaluation back as an ``EvalResult`` (with its samples, for pooling)."""
    return EvalResult(**row["eval"], samples=row["samples"])


def pooled_row(group: tuple[str, str, str], rows: Sequence[dict | None], seeds: Sequence[int]) -> dict[str, Any]:
    """One (controller, type, simulator) over its finished seeds."""
    controller, agent_type, sim = group
    done = [(s, r) for s, r in zip(seeds, rows) if r is not None and r.get("status") == "ok"]
    out: dict[str, Any] = {
        "controller": controller, "agent_type": agent_type, "sim": sim, "seeds": [s for s, _ in done],
        "failed_seeds": [s for s, r in zip(seeds, rows) if r is not None and r.get("status") == "failed"],
        "eval": None, "train": None,
    }  # fmt: skip
    if not done:
        return out
    runs = SeedsResult(tuple(s for s, _ in done), [eval_result(r) for _, r in done]).as_dict()
    out["eval"] = {k: runs[k] for k in ("pooled", "ci95", "worst_seed")}
    per_seed = [{"seed": s, **{k: r["train"].get(k) for k in TRAIN_FIGURES}} for s, r in done]
    out["train"] = {k: _mean_figure(per_seed, k) for k in TRAIN_FIGURES}
    return out


def _mean_figure(per_seed: Sequence[dict], key: str) -> dict[str, Any] | None:
    """Mean, 95 % t interval over the seeds and the worst (largest) seed of one training figure."""
    values = [row[key] for row in per_seed if row.get(key) is not None]
    if not values:
        return None
    return {"mean": float(np.mean(values)), "ci95": seed_stats.interval_json(seed_stats.t_interval(values)),
            "worst_seed": seed_stats.worst(per_seed, key, higher_is_better=False), "method": seed_stats.MEAN_CI}


def _cell(mean: float | None, ci: Sequence[float] | None, worst: dict | None, scale: float = 1.0,
          digits: int = 3, unit: str = "") -> str:
    """``mean [lo–hi], worst S: v`` for the markdown table."""
    if mean is None or (isinstance(mean, float) and math.isnan(mean)):
        return "n/a"
    text = f"{scale * mean:.{digits}f}{unit}"
    if ci is not None:
        text += f" [{scale * ci[0]:.{digits}f}–{scale * ci[1]:.{digits}f}]"
    if worst is not None:
        text += f", worst {worst['seed']}: {scale * worst['value']:.{digits}f}"
    return text


POOLED_HEAD = ("controller", "type", "sim", "seeds", "train wall time (s)", "env samples (k)", "success (%)",
               "path-length ratio", "collisions / episode", "stuck (%)", "final distance (m)")


def markdown(payload: dict[str, Any]) -> str:
    """What each cell's evaluation was, the pooled table (mean [95 % CI], worst seed) and the per-cell table."""
    lines = [evaluation_note(payload["config"]), "", _row(POOLED_HEAD), _row(["---"] * len(POOLED_HEAD))]
    for row in payload["pooled"]:
        seeds = f"{len(row['seeds'])}" + (f" ({len(row['failed_seeds'])} failed)" if row["failed_seeds"] else "")
        names = [row["controller"], row["agent_type"], row["sim"], seeds]
        if row["eval"] is None:
            lines.append(_row(names + ["n/a"] * (len(POOLED_HEAD) - len(names))))
            continue
        pooled, ci, worst = row["eval"]["pooled"], row["eval"]["ci95"], row["eval"]["worst_seed"]
        train = row["train"]

        def trained(key: str, scale: float, digits: int) -> str:
            f = train.get(key)
            return "n/a (shipped)" if f is None else _cell(f["mean"], f["ci95"], f["worst_seed"], scale, digits)

        episodes_per_seed = pooled["episodes"] / len(row["seeds"])  # every cell runs --episodes
        worst_collisions = {**worst["collisions"], "value": worst["collisions"]["value"] / episodes_per_seed}
        lines.append(_row(names + [
            trained("wall_time_s", 1.0, 1), trained("env_samples", 1e-3, 1),
            _cell(pooled["success_rate"], ci["success_rate"], worst["success_rate"], 100.0, 1),
            _cell(pooled["path_length_ratio"], ci["path_length_ratio"], worst["path_length_ratio"]),
            _cell(pooled["collisions"] / pooled["episodes"], None, worst_collisions, digits=1),
            _cell(pooled["stuck_rate"], ci["stuck_rate"], worst["stuck_rate"], 100.0, 1),
            _cell(pooled["mean_final_distance"], ci["mean_final_distance"], worst["mean_final_distance"]),
        ]))  # fmt: skip
    head = ("cell", "status", "train wall time (s)", "env samples", "success (%)", "path-length ratio",
            "collisions", "stuck (%)")
    lines += ["", _row(head), _row(["---"] * len(head))]
    for row in payload["cells"]:
        if row["status"] != "ok":
            lines.append(_row([row["key"], f"failed: {row.get('error', '')}"] + [""] * (len(head) - 2)))
            continue
        e, t = row["eval"], row["train"]
        ratio = "n/a" if e["path_length_ratio"] is None else f"{e['path_length_ratio']:.3f}"
        wall = "shipped" if t["wall_time_s"] is None else f"{t['wall_time_s']:.1f}"
        samples = "shipped" if t["env_samples"] is None else str(t["env_samples"])
        lines.append(_row([row["key"], "ok", wall, samples, f"{100 * e['success_rate']:.1f}", ratio,
                           str(e["collisions"]), f"{100 * e['stuck_rate']:.1f}"]))
    return "\n".join(lines) + "\n"


def evaluation_note(config: Mapping[str, Any]) -> str:
    """One line: the episodes, robots and periods each cell was evaluated on, per simulator where they differ."""
    def per_seed(episodes: int) -> str:
        return f"{episodes} episode{'s' if episodes != 1 else ''} × {config['n_agents']} robots"

    gating = "gating on" if config["gating"] else "gating off"
    text = f"Evaluation per cell and seed: {per_seed(config['episodes'])}, {config['steps']} periods, {gating}"
    mujoco = config.get("mujoco_episodes")
    if mujoco is not None and mujoco != config["episodes"] and "mujoco" in config["sims"]:
        text += f"; MuJoCo rows: {per_seed(mujoco)} (fewer: a MuJoCo episode costs physics)"
    return text + "."


def _row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(c.replace("|", "/") for c in cells) + " |"


PANELS = (("success_rate", "success (%)", 100.0), ("path_length_ratio", "path-length ratio", 1.0),
          ("stuck_rate", "stuck (%)", 100.0), ("wall_time_s", "training wall time (s)", 1.0))


def figure(payload: dict[str, Any], path: str | os.PathLike[str]) -> Path:
    """Bars per (type, simulator), one per controller, with 95 % intervals.

    Raises:
        ValueError: as ``figures.check_figure_path``.
    """
    import matplotlib.pyplot as plt

    from nlswarm_mj.app.figures import check_figure_path, save_figure

    check_figure_path(path)
    rows = [r for r in payload["pooled"] if r["eval"] is not None]
    places = list(dict.fromkeys((r["agent_type"], r["sim"]) for r in rows))
    controllers = list(dict.fromkeys(r["controller"] for r in rows))
    fig, axes = plt.subplots(1, len(PANELS), figsize=(3.6 * len(PANELS), 3.4), constrained_layout=True)
    width = 0.8 / max(1, len(controllers))
    for ax, (key, label, scale) in zip(axes, PANELS):
        for j, name in enumerate(controllers):
            values, errors = [], [[], []]
            for place in places:
                row = next((r for r in rows if (r["agent_type"], r["sim"]) == place and r["controller"] == name), None)
                mean, ci = _figure_of(row, key)
                values.append(np.nan if mean is None else scale * mean)
                low, high = (np.nan, np.nan) if ci is None or mean is None else (mean - ci[0], ci[1] - mean)
                errors[0].append(scale * low)
                errors[1].append(scale * high)
            ax.bar(np.arange(len(places)) + (j - (len(controllers) - 1) / 2) * width, values, width,
                   yerr=errors, capsize=3, label=name)  # fmt: skip
        ax.set_xticks(np.arange(len(places)), [f"{t}\n{s}" for t, s in places])
        ax.set_ylabel(label)
    axes[0].legend(loc="lower right")
    fig.suptitle(f"sweep over seeds {', '.join(map(str, payload['config']['seeds']))} (bars: 95 % CI)")
    return save_figure(fig, path)


def _figure_of(row: dict | None, key: str) -> tuple[float | None, list[float] | None]:
    """(mean, 95 % interval) of an evaluation or training figure of a pooled row."""
    if row is None:
        return None, None
    if key in TRAIN_FIGURES:
        f = row["train"].get(key)
        return (None, None) if f is None else (f["mean"], f["ci95"])
    return row["eval"]["pooled"][key], row["eval"]["ci95"][key]


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` atomically (temp file, then rename)."""
    return write_bytes_atomic(Path(path), text.encode())
