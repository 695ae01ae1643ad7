"""Tuning the RL recipe for tank and bicycle robots (BENCHMARKS.md, "Tuning the RL bicycle and tank").

    PYTHONPATH=. .venv/bin/python bench/bench_rl_types.py --type bicycle [--rows 0 3] [--budget-s 60]

One change at a time from the recipe (``RLConfig.for_type(type)``), each policy trained once with
training seed 0 within the wall-time budget (one torch thread), then evaluated on development
seeds 90-99 only (3 episodes of 10 robots per seed, 400 periods, gating off: ``nlswarm evaluate``'s
episodes) twice: as shipped (the settle rule stops arrived robots) and as the bare network (the
policy alone decides when to stop, how it was trained), the latter on seeds 90-94. Rows append
to ``bench/results/rl-tune/tune-<type>.json`` as they finish, with the load average around each.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import replace
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from nlswarm_mj.app.evaluation import evaluate_seeds  # noqa: E402
from nlswarm_mj.app.rl_checkpoint import save_rl  # noqa: E402
from nlswarm_mj.app.rl_training import RLConfig, RLTrained, learn_rl  # noqa: E402
from nlswarm_mj.control.rl_policy import RLController, RLOptions  # noqa: E402

OUT = Path(__file__).resolve().parent / "results" / "rl-tune"
GRID: list[tuple[str, dict]] = [
    ("recipe", {}),
    ("lr 1e-3", {"lr": 1e-3}),
    ("ent_coef 0", {"ent_coef": 0.0}),
    ("ent_coef 0.03", {"ent_coef": 0.03}),
    ("width 128", {"width": 128}),
    ("gamma 0.995", {"gamma": 0.995}),
    ("n_epochs 10", {"n_epochs": 10}),
    ("max_cycles 400", {"max_cycles": 400}),
    ("arrival_bonus 3", {"arrival_bonus": 3.0}),
    ("collision_penalty 0", {"collision_penalty": 0.0}),
    ("n_steps 64", {"n_steps": 64}),
    ("batch_size 4096", {"batch_size": 4096}),
]
SHIPPED_SEEDS, BARE_SEEDS, EPISODES = tuple(range(90, 100)), tuple(range(90, 95)), 3


def figures(trained: RLTrained, seeds: tuple[int, ...], sim: str = "kinematic") -> dict:
    runs = evaluate_seeds(lambda s: trained.evaluate(episodes=EPISODES, seed=s, world={"backend": sim}), seeds)
    out = runs.as_dict()
    p = runs.pooled
    out["summary"] = {"success": p.success_rate, "worst_seed": out["worst_seed"]["success_rate"],
                      "final_distance": p.mean_final_distance, "ratio": p.path_length_ratio, "stuck": p.stuck_rate,
                      "collisions": p.collisions, "time_to_target_s": p.mean_time_to_target_s}
    return out


def bare(trained: RLTrained) -> RLTrained:
    """The same policy without the settle rule (the network decides when to stop)."""
    c = trained.controller
    return replace(trained, controller=RLController(c.agent_type, c.weights(), c.arena_size,
                                                    replace(RLOptions(), settle=None)))


def table(rows: dict) -> str:
    """The markdown table of finished rows (BENCHMARKS.md's)."""
    head = ("| change (60 s budget) | env samples | load | success (shipped) | worst seed | path-length ratio | stuck "
            "| collisions | time to target | bare network: success | bare: final distance |\n"
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    lines = [head]
    for name, r in rows.items():
        s, b = r["shipped"]["summary"], r["bare"]["summary"]
        ratio = "n/a" if s["ratio"] is None else f"{s['ratio']:.3f}"
        lines.append(f"| {name} | {r['env_samples']:,} | {r['load_before']:.1f} | {100 * s['success']:.1f} % | "
                     f"{s['worst_seed']['seed']}: {100 * s['worst_seed']['value']:.1f} % | {ratio} | "
                     f"{100 * s['stuck']:.1f} % | {s['collisions']} | {s['time_to_target_s']:.2f} s | "
                     f"{100 * b['success']:.1f} % | {b['final_distance']:.3f} m |")
    return "\n".join(lines).replace(",", " ")


def main() -> None:
    torch.set_num_threads(1)
    p = argparse.ArgumentParser()
    p.add_argument("--type", required=True, choices=("holonomic", "tank", "bicycle"))
    p.add_argument("--rows", nargs="+", type=int, help="only these grid rows")
    p.add_argument("--budget-s", type=float, default=60.0)
    p.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="changes to the recipe for every row")
    p.add_argument("--tag", default="")
    p.add_argument("--table", action="store_true", help="print the finished rows as markdown; train nothing")
    args = p.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / f"tune-{args.type}{args.tag}.json"
    rows = json.loads(path.read_text()) if path.is_file() else {}
    if args.table:
        print(table(rows))
        return
    base = RLConfig.for_type(args.type, budget_s=args.budget_s,
                             **{k: float(v) if "." in v or "e" in v else int(v) for k, v in (s.split("=") for s in args.set)})
    for i, (name, change) in enumerate(GRID):
        if args.rows and i not in args.rows:
            continue
        load_before = os.getloadavg()[0]
        trained = learn_rl(replace(base, **change), progress=False)
        save_rl(trained, OUT / f"{args.type}-row{i}{args.tag}.safetensors")
        row = {"change": change, "config": trained.config.to_dict(), "wall_time_s": trained.wall_time_s,
               "env_samples": trained.env_samples, "load_before": load_before, "load_after_training": os.getloadavg()[0],
               "curve": trained.curve, "shipped": figures(trained, SHIPPED_SEEDS), "bare": figures(bare(trained), BARE_SEEDS)}
        rows[name] = row
        s, b = row["shipped"]["summary"], row["bare"]["summary"]
        print(f"[{i}] {name}: {trained.env_samples} samples in {trained.wall_time_s:.0f} s (load {load_before:.1f}); "
              f"shipped success {100 * s['success']:.1f} % (worst {s['worst_seed']}), ratio {s['ratio']}, "
              f"stuck {100 * s['stuck']:.1f} %, collisions {s['collisions']}, time {s['time_to_target_s']}; "
              f"bare success {100 * b['success']:.1f} %, final {b['final_distance']:.3f} m", flush=True)
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(rows, indent=1))
        tmp.replace(path)


if __name__ == "__main__":
    main()
