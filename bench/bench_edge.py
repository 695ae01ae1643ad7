"""The edge controller's figures: agreement, speed, memory (``python -m cml.edge --bench``) and success.

For each robot type's shipped kinematic checkpoint and each precision (float32, float16, int8), for
each seed: ``nlswarm export`` (10 robots, 200 gated kinematic steps recorded from the torch
controller), then ``python -m cml.edge FILE --bench`` in its own process pinned to one core
(``taskset -c 0``) — agreement with the torch actions, median/p99 ms per control step, peak RSS,
whether torch was imported. The torch controller's own ms per step on the same recorded inputs is
timed in this process beside it (one thread) for the ratio. Success: ``Trained.evaluate`` (what
``nlswarm evaluate`` runs, kinematic, its defaults but ``--episodes``) with the edge controller at
each precision, and with the torch one.

    PYTHONPATH=. .venv/bin/python bench/bench_edge.py --seeds 100 101 102 103 104 --episodes 1 --out bench/results/edge

Writes OUT/edge.json (every per-seed figure), OUT/edge.md (the table) and OUT/<type>-<precision>-seed<S>.json
(the raw ``cml.edge`` reports).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

from cml.edge import PRECISIONS, load_edge
from nlswarm_mj.app.export import export_controller
from nlswarm_mj.app.training import default_checkpoint, load

ROOT = Path(__file__).resolve().parents[1]
TYPES = ("holonomic", "tank", "bicycle")


def torch_ms_per_step(trained, episode) -> float:
    """Median ms of the torch controller's ``act`` on the recorded inputs (its memory cleared first)."""
    c = trained.controller
    c.reset()
    times = []
    for s, t, m in zip(episode["states"], episode["targets"], episode["masks"]):
        start = time.perf_counter()
        c.act(s, t, m)
        times.append((time.perf_counter() - start) * 1e3)
    return float(np.median(times))


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--seeds", type=int, nargs="+", default=[100, 101, 102, 103, 104])
    p.add_argument("--episodes", type=int, default=2)
    p.add_argument("--types", nargs="+", default=list(TYPES))
    p.add_argument("--out", type=Path, default=ROOT / "bench/results/edge")
    args = p.parse_args()
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = {}
    for agent_type in args.types:
        checkpoint = default_checkpoint(agent_type, "kinematic")
        trained = load(checkpoint)
        row = {"torch_ms": [], "success": {"torch": []}}
        for precision in PRECISIONS:
            runs = []
            for seed in args.seeds:
                path = args.out / f"{agent_type}-{precision}-seed{seed}.edge"
                export_controller(checkpoint, path, precision=precision, seed=seed)
                report_path = path.with_suffix(".json")
                subprocess.run(["taskset", "-c", "0", sys.executable, "-m", "cml.edge", str(path), "--bench",
                                "--json", str(report_path)], cwd=ROOT, check=True, capture_output=True)
                report = json.loads(report_path.read_text())
                if precision == "float32":
                    row["torch_ms"].append(torch_ms_per_step(trained, load_edge(path).episode))
                edge = replace(trained, controller=load_edge(path).controller)
                report["success_rate"] = edge.evaluate(episodes=args.episodes, seed=seed).success_rate
                report_path.write_text(json.dumps(report, indent=2, sort_keys=True) + "\n")
                path.unlink()  # the raw report stays; the edge file is rebuilt by the command
                runs.append(report)
                print(agent_type, precision, seed, {k: report[k] for k in ("agreement", "median_ms_per_step",
                      "peak_rss_mb", "success_rate")}, flush=True)
            row[precision] = runs
        row["success"]["torch"] = [trained.evaluate(episodes=args.episodes, seed=s).success_rate for s in args.seeds]
        rows[agent_type] = row
    (args.out / "edge.json").write_text(json.dumps({"seeds": args.seeds, "episodes": args.episodes, "types": rows},
                                                   indent=2, sort_keys=True) + "\n")
    (args.out / "edge.md").write_text(table(rows) + "\n")
    print(table(rows))


def table(rows: dict) -> str:
    """One line per type and precision: mean (worst seed) of each figure."""
    def mw(values, worst):
        return f"{np.mean(values):.3g} ({worst(values):.3g})"

    lines = ["| type | precision | matrices KiB | agreement | median ms/step | p99 ms/step | peak RSS MB | torch imported "
             "| success | torch success | torch ms/step |", "|" + "---|" * 11]
    for agent_type, row in rows.items():
        for precision in PRECISIONS:
            runs = row[precision]
            get = lambda k: [r[k] for r in runs]  # noqa: E731
            lines.append(f"| {agent_type} | {precision} | {runs[0]['matrix_bytes'] / 1024:.0f} | {mw(get('agreement'), min)} "
                         f"| {mw(get('median_ms_per_step'), max)} | {mw(get('p99_ms_per_step'), max)} "
                         f"| {mw(get('peak_rss_mb'), max)} | {any(get('torch_imported'))} | {mw(get('success_rate'), min)} "
                         f"| {mw(row['success']['torch'], min)} | {mw(row['torch_ms'], max)} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
