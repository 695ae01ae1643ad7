"""Flat vs hierarchical CML controllers on 10, 20 and 30 m arenas (kinematic simulator, gating off).

Run:  .venv/bin/python bench/bench_hierarchical.py [--types holonomic tank] [--arenas 10 20 30]
      [--controllers flat hierarchical] [--seeds 100 101 102 103 104] [--episodes 2]
      [--out bench/results/hierarchical]

Each row trains one controller from scratch (training seed 0) with the budget of the shipped 10 m
controller of its robot type, the same in every arena (``RECIPES``): the flat CML
(``training.learn``) and the hierarchical one (``hierarchical_training.learn_hierarchical``) explore
the same number of graph edges. Then it is evaluated on the evaluation seeds (default 100-104, not
used while developing), ``--episodes`` episodes of 10 robots per seed toward random targets, with
40 control periods per metre of arena side (400 at 10 m), as ``nlswarm evaluate``.

Figures per row: exploration samples (graph edges) and control periods, training wall time
(exploration and every training loop, evaluations included), success and path-length ratio pooled
over the seeds with the worst seed beside them, and decisions/s (robot decisions per second of
time spent in the controller's ``act`` during the evaluation episodes; 10 robots per call).
Writes ``<out>.json`` and ``<out>.md``; rows of ``<out>.json`` this run does not redo are kept.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

import torch

from nlswarm_mj.app.evaluation import evaluate_seeds
from nlswarm_mj.app.hierarchical_training import HierarchyConfig, learn_hierarchical, save_hierarchical
from nlswarm_mj.app.training import LearnConfig, learn, save
from nlswarm_mj.control.controller import PlannerOptions

RECIPES: dict[str, dict] = {
    "holonomic": {"planner": PlannerOptions(readout="interpolated", arrive_radius=0.25, unstick=10, detour=True)},
    "tank": {"n_headings": 4, "coding": "heading", "observation": "factored", "dim": 256, "explore_align": True,
             "n_transitions": 80000, "n_minibatches": 12000, "eval_every": 2000,
             "planner": PlannerOptions(lookahead=3, revisit_memory=8, goal="nearest", settle=0.4, hold=True,
                                       align=True, approach=True, commit=True, detour=True)},
}
"""The shipped 10 m kinematic controllers' training settings (``nlswarm_mj/checkpoints/*-kinematic``)."""

STEPS_PER_METRE = 40
"""Evaluation periods per metre of arena side (400 at 10 m, as ``nlswarm evaluate``)."""


def train_row(agent_type: str, arena: float, kind: str) -> tuple:
    """Train one controller from scratch: (trained, wall s, CPU s of this process)."""
    config = LearnConfig(agent_type=agent_type, arena_size=arena, seed=0, **RECIPES[agent_type])
    start, cpu = time.perf_counter(), time.process_time()
    trained = learn(config, progress=False) if kind == "flat" else learn_hierarchical(
        HierarchyConfig(learn=config), progress=False)
    return trained, time.perf_counter() - start, time.process_time() - cpu


def run_row(agent_type: str, arena: float, kind: str, seeds: list[int], episodes: int) -> dict:
    """Train one controller and evaluate it; the row's figures."""
    trained, train_s, train_cpu_s = train_row(agent_type, arena, kind)
    act, spent = trained.controller.act, {"s": 0.0, "decisions": 0}

    def timed_act(states, targets, masks):
        t0 = time.perf_counter()
        out = act(states, targets, masks)
        spent["s"] += time.perf_counter() - t0
        spent["decisions"] += len(out)
        return out

    trained.controller.act = timed_act  # the evaluation calls controller.act
    steps = int(STEPS_PER_METRE * arena)
    result = evaluate_seeds(lambda s: trained.evaluate(episodes=episodes, seed=s, max_steps=steps), seeds).as_dict()
    with tempfile.TemporaryDirectory() as folder:  # the checkpoint's size on disk
        path = Path(folder) / "c.safetensors"
        (save if kind == "flat" else save_hierarchical)(trained, path)
        size = path.stat().st_size
    logs = {"fine": trained.log} if kind == "flat" else {"coarse": trained.coarse_log, "fine": trained.log}
    return {
        "agent_type": agent_type, "arena_m": arena, "controller": kind,
        "exploration_samples": trained.transitions, "exploration_periods": trained.explore_steps,
        "train_wall_s": train_s, "train_cpu_s": train_cpu_s,
        "train_loop_s": {k: v.wall_time_s for k, v in logs.items()},
        "minibatches": {k: len(v.prediction_error) for k, v in logs.items()},
        "success_rate": result["success_rate"], "path_length_ratio": result["path_length_ratio"],
        "worst_seed": {k: result["worst_seed"][k] for k in ("success_rate", "path_length_ratio")},
        "per_seed": [{k: r[k] for k in ("seed", "success_rate", "path_length_ratio", "arrived", "robots")}
                     for r in result["per_seed"]],
        "stuck_rate": result["stuck_rate"], "robots": result["robots"], "max_steps": steps,
        "decisions_per_s": spent["decisions"] / spent["s"],
        "checkpoint_bytes": size,
    }


def markdown(rows: list[dict]) -> str:
    """The rows as a markdown table, with the hierarchical 30 m : 10 m training time ratio per type."""
    head = ("| robot | arena | controller | exploration samples | training wall time | success (worst seed) "
            "| path-length ratio (worst seed) | decisions/s |\n|---|---|---|---:|---:|---|---|---:|")
    lines = [head]
    for r in rows:
        ws, wr = r["worst_seed"]["success_rate"], r["worst_seed"]["path_length_ratio"]
        ratio = "n/a" if r["path_length_ratio"] is None else f"{r['path_length_ratio']:.3f}"
        worst_ratio = "n/a" if wr is None else f"{wr['value']:.3f} (seed {wr['seed']})"
        lines.append(f"| {r['agent_type']} | {r['arena_m']:g} m | {r['controller']} | {r['exploration_samples']} "
                     f"| {r['train_wall_s']:.0f} s | {100 * r['success_rate']:.1f} % ({100 * ws['value']:.0f} %, "
                     f"seed {ws['seed']}) | {ratio} ({worst_ratio}) | {r['decisions_per_s']:.0f} |")
    for t in sorted({r["agent_type"] for r in rows}):
        for kind in ("flat", "hierarchical"):
            by = {r["arena_m"]: r for r in rows if r["agent_type"] == t and r["controller"] == kind}
            if 10.0 in by and 30.0 in by:
                lines.append(f"\n{t}, {kind}: training wall time 30 m / 10 m = "
                             f"{by[30.0]['train_wall_s'] / by[10.0]['train_wall_s']:.2f}")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--types", nargs="+", default=["holonomic", "tank"], choices=sorted(RECIPES))
    parser.add_argument("--arenas", nargs="+", type=float, default=[10.0, 20.0, 30.0])
    parser.add_argument("--controllers", nargs="+", default=["flat", "hierarchical"], choices=["flat", "hierarchical"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[100, 101, 102, 103, 104])
    parser.add_argument("--episodes", type=int, default=2)
    parser.add_argument("--out", default="bench/results/hierarchical")
    parser.add_argument("--timing-only", action="store_true",
                        help="train each row back to back, no evaluation; wall and CPU time to <out>-timing.json")
    args = parser.parse_args()
    torch.set_num_threads(1)
    if args.timing_only:
        timing = []
        for t in args.types:
            for a in args.arenas:
                for k in args.controllers:
                    _, wall, cpu = train_row(t, a, k)
                    timing.append({"agent_type": t, "arena_m": a, "controller": k, "train_wall_s": wall,
                                   "train_cpu_s": cpu})
                    print(json.dumps(timing[-1]), flush=True)
        path = Path(f"{args.out}-timing.json")
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps({"command": "bench/bench_hierarchical.py --timing-only", "rows": timing}, indent=1))
        os.replace(tmp, path)
        return
    out = Path(args.out)
    old = json.loads(out.with_suffix(".json").read_text()) if out.with_suffix(".json").is_file() else {"rows": []}
    done = {(t, a, k) for t in args.types for a in args.arenas for k in args.controllers}
    rows = [r for r in old["rows"] if (r["agent_type"], r["arena_m"], r["controller"]) not in done]
    for t in args.types:
        for a in args.arenas:
            for k in args.controllers:
                row = run_row(t, a, k, args.seeds, args.episodes)
                print(json.dumps({x: row[x] for x in ("agent_type", "arena_m", "controller", "train_wall_s",
                                                      "success_rate", "path_length_ratio", "decisions_per_s")}),
                      flush=True)
                rows.append(row)
                order = {"holonomic": 0, "tank": 1}
                rows.sort(key=lambda r: (order.get(r["agent_type"], 9), r["arena_m"], r["controller"]))
                data = {"machine": f"{os.cpu_count()}-core CPU, Python {platform.python_version()}, no GPU, "
                                   "shared with other jobs", "command": "bench/bench_hierarchical.py", "rows": rows}
                tmp = out.with_suffix(".json.tmp")
                tmp.write_text(json.dumps(data, indent=1))
                os.replace(tmp, out.with_suffix(".json"))
                tmp = out.with_suffix(".md.tmp")
                tmp.write_text(markdown(rows))
                os.replace(tmp, out.with_suffix(".md"))


if __name__ == "__main__":
    main()
