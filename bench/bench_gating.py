"""gated holonomic robots among obstacles, from the paper's planner to the detour, seeds side by side.

Run:  MUJOCO_GL=egl .venv/bin/python bench/bench_gating.py [--sims kinematic mujoco] [--seeds 1 2 3]
      [--rows N ...] [--out bench/results/gating-table]

Every cell is ``nlswarm evaluate --agent-type holonomic --sim SIM --episodes 10 --seed S --gating
--obstacles FLAGS`` (run in-process through the CLI, so the figures are the CLI's): a swarm of 10
among the four 0.6 m boxes of ``OBSTACLE_LAYOUT``, 100 random start/target pairs per seed, 400
periods. Writes ``<out>.json`` (every run's figures) and ``<out>.md`` (the table); runs already in
``<out>.json`` that this run does not redo are kept, so rows and simulators can be run one at a time.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from nlswarm_mj.app import cli

ROWS: list[tuple[str, list[str]]] = [
    ("plain CML as the paper built it (greedy, one-hot cells, no unsticking)", ["--paper-planner"]),
    ("CML planner (interpolated, arrive 0.25 m, unstick 10), no detour", ["--no-detour"]),
    ("+ H5 revisit memory (per-period nodes)", ["--no-detour", "--revisit-memory", "8"]),
    ("+ wider gate only (60° cone, 0.35 m clearance)", ["--no-detour", "--gate-cone", "60", "--clearance", "0.35"]),
    ("+ detour only (45° cone, 0.5 m)", ["--detour"]),
    ("**+ detour + wider gate** (what `nlswarm run` uses)", ["--detour", "--gate-cone", "60", "--clearance", "0.35"]),
]
"""(label, evaluate flags) per row; the shipped checkpoint's own planner has the detour on."""


def evaluate(sim: str, seed: int, flags: list[str]) -> dict:
    """One ``nlswarm evaluate`` run's figures."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "figures.json"
        argv = ["evaluate", "--agent-type", "holonomic", "--sim", sim, "--episodes", "10", "--seed", str(seed),
                "--gating", "--obstacles", *flags, "--json", str(out)]
        if cli.main(argv) != 0:
            raise SystemExit(f"nlswarm {' '.join(argv)} failed")
        return json.loads(out.read_text())


def markdown(runs: list[dict], seeds: list[int]) -> str:
    """The table: one row per step, seeds side by side, each simulator's success, stuck and collisions."""
    by = {(r["row"], r["sim"], r["seed"]): r for r in runs}
    head = " / ".join(str(s) for s in seeds)
    lines = [f"| row | FLAGS | kinematic success % (seeds {head}) | stuck % | collisions "
             f"| MuJoCo success % | stuck % | collisions |", "|---|---|---|---|---|---|---|---|",
             "| paper's outcome | — | \"gated agents sometimes got stuck\" | | | | | |"]
    for number, (label, flags) in enumerate(ROWS):
        cells = []
        for sim in ("kinematic", "mujoco"):
            got = [by.get((number, sim, s)) for s in seeds]
            for key, scale in (("success_rate", 100), ("stuck_rate", 100), ("collisions", 1)):
                cells.append(" / ".join("–" if g is None else f"{scale * g[key]:.0f}" for g in got))
        lines.append(f"| {label} | `{' '.join(flags)}` | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sims", nargs="+", default=["kinematic", "mujoco"], choices=["kinematic", "mujoco"])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--rows", type=int, nargs="+", help="row numbers to run (default all; 0 = the paper's)")
    parser.add_argument("--out", default="bench/results/gating-table", help="path prefix of the .json and .md written")
    args = parser.parse_args()
    out = Path(args.out)
    runs = json.loads(out.with_suffix(".json").read_text())["runs"] if out.with_suffix(".json").is_file() else []
    for number, (label, flags) in enumerate(ROWS):
        if args.rows is not None and number not in args.rows:
            continue
        for sim in args.sims:
            for seed in args.seeds:
                figures = evaluate(sim, seed, flags)
                runs = [r for r in runs if (r["row"], r["sim"], r["seed"]) != (number, sim, seed)]
                runs.append({"row": number, "label": label, "flags": flags, "sim": sim, "seed": seed, **figures})
                out.with_suffix(".json").write_text(json.dumps({"runs": runs}, indent=2) + "\n")
    table = markdown(runs, args.seeds)
    out.with_suffix(".md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
