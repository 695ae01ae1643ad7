"""The deep-RL baseline's tuning grid and report runs (BENCHMARKS.md, "Deep-RL baseline").

    .venv/bin/python bench/bench_rl.py tune                 # holonomic kinematic, dev seeds only
    .venv/bin/python bench/bench_rl.py report --types holonomic tank bicycle --budget-s 120

``tune``: one change at a time from the first-run defaults (``RLConfig()``), trained with seed 0 and
evaluated on development seed 1 (5 episodes of 10 robots, 400 periods, gating off). ``report``:
each type trained with seed 0 under its recipe (``RLConfig.for_type``) and the given settings, evaluated on the unseen seeds 100-104
(10 episodes each, as ``nlswarm evaluate --seeds 100-104``), with ``--mujoco`` also on MuJoCo;
the policies are written to ``bench/results/rl/<type>-kinematic-rl.safetensors``. Raw JSON goes to
``bench/results/rl/``.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from nlswarm_mj.app.evaluation import evaluate_seeds  # noqa: E402
from nlswarm_mj.app.rl_checkpoint import save_rl  # noqa: E402
from nlswarm_mj.app.rl_training import RLConfig, learn_rl  # noqa: E402

OUT = Path(__file__).resolve().parent / "results" / "rl"
GRID: list[tuple[str, dict]] = [
    ("first run (defaults)", {}),
    ("lr 1e-3", {"lr": 1e-3}),
    ("lr 1e-4", {"lr": 1e-4}),
    ("ent 0", {"ent_coef": 0.0}),
    ("ent 0.03", {"ent_coef": 0.03}),
    ("width 128", {"width": 128}),
    ("width 32", {"width": 32}),
]


def run(config: RLConfig, seeds: tuple[int, ...], episodes: int, sims: tuple[str, ...] = ("kinematic",),
        save: Path | None = None) -> dict:
    trained = learn_rl(config, progress=False)
    if save is not None:
        save_rl(trained, save)
    out = {"config": config.to_dict(), "wall_time_s": trained.wall_time_s, "env_samples": trained.env_samples,
           "curve": trained.curve}
    for sim in sims:
        runs = evaluate_seeds(lambda s: trained.evaluate(episodes=episodes, seed=s, world={"backend": sim}), seeds)
        out[sim] = runs.as_dict()
        p = runs.pooled
        worst = runs.as_dict()["worst_seed"]["success_rate"]
        print(f"  {config.agent_type} on {sim}: success {100 * p.success_rate:.1f} % (worst seed {worst['seed']}: "
              f"{100 * worst['value']:.1f} %), final {p.mean_final_distance:.3f} m, ratio {p.path_length_ratio}, "
              f"stuck {100 * p.stuck_rate:.1f} %, collisions {p.collisions}, time {p.mean_time_to_target_s}; "
              f"{trained.env_samples} samples, {trained.wall_time_s:.0f} s", flush=True)
    return out


def main() -> None:
    torch.set_num_threads(1)
    p = argparse.ArgumentParser()
    p.add_argument("mode", choices=("tune", "report"))
    p.add_argument("--budget-s", type=float, default=30.0)
    p.add_argument("--types", nargs="+", default=["holonomic"])
    p.add_argument("--rows", nargs="+", type=int, help="tune: only these grid rows")
    p.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="RLConfig overrides")
    p.add_argument("--mujoco", action="store_true", help="report: each policy evaluated on MuJoCo too")
    p.add_argument("--tag", default="")
    args = p.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    settings = {"budget_s": args.budget_s, **{k: float(v) if "." in v or "e" in v else int(v)
                                              for k, v in (s.split("=") for s in args.set)}}
    base = RLConfig.for_type("holonomic", **settings)
    if args.mode == "tune":
        rows = {}
        for i, (name, change) in enumerate(GRID):
            if args.rows and i not in args.rows:
                continue
            print(f"[{i}] {name}", flush=True)
            rows[name] = run(replace(base, **change), (1,), 5)
        (OUT / f"tune-{args.budget_s:g}s{args.tag}.json").write_text(json.dumps(rows, indent=1))
        return
    for agent_type in args.types:  # each type with its recipe (rl_training.RECIPES)
        sims = ("kinematic", "mujoco") if args.mujoco else ("kinematic",)
        result = run(RLConfig.for_type(agent_type, **settings), tuple(range(100, 105)), 10, sims,
                     save=OUT / f"{agent_type}-kinematic-rl{args.tag}.safetensors")
        (OUT / f"report-{agent_type}{args.tag}.json").write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
