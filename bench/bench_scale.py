"""Swarms of a hundred in larger worlds: formation quality and wall time at scale, and where the time goes.

Run:  .venv/bin/python bench/bench_scale.py [--cases holonomic-100-30m-kinematic ...] [--seeds 100-104]
      [--commands "form a circle around the center" ...] [--train-missing] [--out bench/results/scale]

A case is (robot type or ``mixed``, robots, arena side, simulator); the defaults are the issue's:
100 holonomic robots in 30 m on the kinematic baseline, 50 holonomic in 20 m on MuJoCo, a mixed
swarm of 60 in 25 m on the kinematic baseline, each with a circle, a square and a star around the
centre. Every episode is ``nlswarm run TEXT --agents N --arena SIDE --sim SIM --seed SEED`` with
run's defaults (gating on with run's gate) and the controllers for that arena
(``training.default_checkpoint(type, sim, arena)``, e.g. trained with ``nlswarm train --arena 30``;
``--train-missing`` trains the missing ones first, as ``nlswarm run --train-missing`` does), and
``--steps`` scaled with the arena (600 per 10 m).

Per episode: formation reached (every robot arrived and stopped), placed (robots within one cell of
their target when the command ended), simulated time to formation, wall time per simulated second.
Where the time goes: one more episode of each case under cProfile for its first ``--profile-steps``
periods: the env's step (physics or kinematics, lidar, gating), the controllers' act (discretiser,
planner pieces, CML), and the rest (task controller, tracking, records).

Writes ``<out>.json`` after every episode (atomically) and ``<out>.md`` at the end.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from bench_formations import episode_figures, write_json
from nlswarm_mj.app.pipeline import RoomNotReached, RunConfig, run_commands
from nlswarm_mj.app.seeds import parse_seeds
from nlswarm_mj.app.sequence import parse_sequence

CASES: dict[str, tuple[str, int, float, str]] = {
    "holonomic-100-30m-kinematic": ("holonomic", 100, 30.0, "kinematic"),
    "holonomic-50-20m-mujoco": ("holonomic", 50, 20.0, "mujoco"),
    "mixed-60-25m-kinematic": ("mixed", 60, 25.0, "kinematic"),
}
"""(swarm, robots, arena side m, simulator) by name."""

COMMANDS = ("form a circle around the center", "form a square around the center", "form a star around the center")

PARTS = ("simulator", "controller", "rest")
"""Where the time goes (see :func:`where_time_goes`)."""


def case_config(name: str, seed: int, steps: int | None = None) -> RunConfig:
    swarm, n, arena, sim = CASES[name]
    return RunConfig(n_agents=n, agent_type=swarm, sim=sim, arena_size=arena, seed=seed, render=False,
                     steps=steps or int(600 * arena / 10))


def episode(name: str, text: str, seed: int, train_missing: bool) -> dict[str, Any]:
    config = case_config(name, seed)
    record: dict[str, Any] = {"case": name, "command": text, "seed": seed}
    try:
        result = run_commands(text, parse_sequence(text), config, train_missing=train_missing)
    except (RoomNotReached, ValueError) as failure:
        record.update(reached=False, error=str(failure))
        return record
    record.update(episode_figures(result))
    simulated = result.steps * result.control_dt
    record["wall_s_per_sim_s"] = result.wall_s / simulated if simulated else None
    return record


def where_time_goes(name: str, text: str, seed: int, periods: int) -> dict[str, float]:
    """Shares of one episode's first ``periods`` (under cProfile): the env's step (simulator, lidar,
    gating), the controllers' ``act`` (discretise, planner pieces, CML), and the rest (task
    controller, tracking, records, diagnosis)."""
    profiler = cProfile.Profile()
    config = case_config(name, seed, steps=periods)
    commands = parse_sequence(text)
    profiler.enable()
    try:
        run_commands(text, commands, config)
    except (RoomNotReached, ValueError):
        pass
    profiler.disable()
    stats = pstats.Stats(profiler).stats

    def longest(path_part: str, function: str) -> float:  # nested calls (a controller in a controller) once
        return max((cum for (path, _, f), (_, _, _, cum, _) in stats.items()
                    if path_part in path and f == function), default=0.0)

    total = longest("nlswarm_mj/app/pipeline.py", "run_commands") or 1.0
    parts = {"simulator": longest("nlswarm_mj/sim/env.py", "step"), "controller": longest("nlswarm_mj/control/", "act")}
    parts["rest"] = max(0.0, total - sum(parts.values()))
    return {part: round(t / total, 3) for part, t in parts.items()}


def summary(episodes: list[dict[str, Any]]) -> dict[str, Any]:
    done = [e for e in episodes if "placed" in e]
    placed = sum(sum(e["placed"].values()) for e in done)
    targets = sum(sum(e["targets"].values()) for e in done)
    times = [e["time_to_formation_s"] for e in done if e["reached"]]
    walls = [e["wall_s_per_sim_s"] for e in done if e.get("wall_s_per_sim_s")]
    return {"episodes": len(episodes), "reached": sum(bool(e.get("reached")) for e in episodes),
            "placed": placed, "targets": targets, "placed_rate": placed / targets if targets else None,
            "median_time_to_formation_s": float(np.median(times)) if times else None,
            "wall_s_per_sim_s": float(np.median(walls)) if walls else None}  # fmt: skip


def markdown(result: dict[str, Any]) -> str:
    lines = ["| case | robots | arena | simulator | reached | placed | time to formation (median) | wall s / sim s |",
             "|---|---:|---:|---|---:|---:|---:|---:|"]
    for name, s in result["summary"].items():
        swarm, n, arena, sim = CASES[name]
        rate = "—" if s["placed_rate"] is None else f"{100 * s['placed_rate']:.1f} % ({s['placed']}/{s['targets']})"
        when = "—" if s["median_time_to_formation_s"] is None else f"{s['median_time_to_formation_s']:.1f} s"
        wall = "—" if s["wall_s_per_sim_s"] is None else f"{s['wall_s_per_sim_s']:.2f}"
        lines.append(f"| {swarm} | {n} | {arena:g} m | {sim} | {s['reached']}/{s['episodes']} | {rate} | {when} | {wall} |")
    lines += ["", "| case | simulator (env step, lidar, gating) | controllers (act) | rest (task controller, records) |",
              "|---|---:|---:|---:|"]
    for name, parts in result["profile"].items():
        lines.append(f"| {name} | " + " | ".join(f"{100 * parts[p]:.0f} %" for p in PARTS) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    p.add_argument("--commands", nargs="+", default=list(COMMANDS))
    p.add_argument("--seeds", nargs="+", default=["100"], help="e.g. 100-104")
    p.add_argument("--train-missing", action="store_true", help="train a missing controller for an arena first")
    p.add_argument("--profile-steps", type=int, default=100)
    p.add_argument("--out", default="bench/results/scale")
    args = p.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    seeds = parse_seeds(args.seeds)
    result: dict[str, Any] = {"machine": "2-core CPU, Python 3.11, no GPU", "seeds": list(seeds),
                              "episodes": [], "summary": {}, "profile": {}}
    for name in args.cases:
        for text in args.commands:
            for seed in seeds:
                start = time.perf_counter()
                record = episode(name, text, seed, args.train_missing)
                result["episodes"].append(record)
                placed = sum(record.get("placed", {}).values())
                print(f"{name} | {text} | seed {seed}: reached {record.get('reached')}, placed {placed}, "
                      f"{time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)
                write_json(out.with_suffix(".json"), result)
        result["summary"][name] = summary([e for e in result["episodes"] if e["case"] == name])
        result["profile"][name] = where_time_goes(name, args.commands[0], seeds[0], args.profile_steps)
        write_json(out.with_suffix(".json"), result)
    table = markdown(result)
    out.with_suffix(".md").write_text(table)
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
