"""The shipped robot controllers (CMLController) at swarm scale: decisions/s at 1000 robots, old vs new.

Run:  .venv/bin/python bench/bench_swarm_control.py [--robots 1000] [--periods 20] [--seconds 4]
      [--json bench/results/swarm-control.json]

For the holonomic and tank controllers of the shipped kinematic checkpoints with their shipped
planner options, one call plans every robot. The periods are synthetic but the same for both
paths: random poses in the 10 m arena (tanks: random headings), random targets, a gate mask
permitting each motion with probability 0.85; poses drift ~8 cm (and 0.3 rad) per period so nodes
change and the pieces' memories work. "old" is the controller as it was before the swarm-scale
work: the planner's float32 path (``utility_table=False``) and W_q's columns gathered by
``W_q[:, nodes]`` (what ``LatentGoal._embeddings`` did); "new" is the shipped code. Both run the
same period sequence from a reset, alternately, and their actions are asserted equal on every
period. Figures: robot decisions per wall and per CPU second (median of the rounds), and where the
new path's time goes (cProfile, top functions by own time).
"""

from __future__ import annotations

import argparse
import cProfile
import json
import platform
import pstats
import time
from pathlib import Path

import numpy as np
import torch

from nlswarm_mj.app import training
from nlswarm_mj.control.latent_goal import LatentGoal


def periods(agent_type: str, n: int, count: int, seed: int, arena: float = 10.0) -> list[tuple]:
    """(states, targets, mask) per period for ``n`` robots (module docstring)."""
    rng = np.random.default_rng(seed)
    k = 4 if agent_type == "holonomic" else 5
    s = np.zeros((n, k))
    s[:, :2] = rng.uniform(-arena / 2, arena / 2, (n, 2))
    if k == 5:
        s[:, 2] = rng.uniform(-np.pi, np.pi, n)
    t = rng.uniform(-arena / 2 + 0.5, arena / 2 - 0.5, (n, 2))
    out = []
    for _ in range(count):
        mask = (rng.random((n, 5)) < 0.85).astype(np.int8)
        mask[:, 4] = 1
        out.append((s.copy(), t.copy(), mask))
        s[:, :2] = np.clip(s[:, :2] + rng.normal(0, 0.08, (n, 2)), -arena / 2, arena / 2)
        if k == 5:
            s[:, 2] += rng.normal(0, 0.3, n)
    return out


class ColumnGather(LatentGoal):
    """LatentGoal with the column gather it used before (the old path's reference)."""

    def _embeddings(self, nodes):
        return self.model.W_q[:, torch.as_tensor(nodes.reshape(-1))].T.reshape(*nodes.shape, -1)


def old_controller(agent_type: str):
    c = training.load_default(agent_type, "kinematic").controller
    c.planner.utility_table = False
    old = ColumnGather(c.model, c.discretiser, c.options.goal, c.options.readout)
    c.latent = old
    for piece in c.pieces:  # pieces that hold the controller's LatentGoal
        for name, value in vars(piece).items():
            if isinstance(value, LatentGoal):
                setattr(piece, name, old)
    return c


def episode(controller, seq) -> list[np.ndarray]:
    controller.reset()
    return [controller.act(*p) for p in seq]


def measure(agent_type: str, robots: int, count: int, seconds: float, rounds: int = 3) -> dict:
    seq = periods(agent_type, robots, count, seed=0)
    old, new = old_controller(agent_type), training.load_default(agent_type, "kinematic").controller
    equal = all(bool((a == b).all()) for a, b in zip(episode(old, seq), episode(new, seq)))
    rates: dict[str, list[float]] = {k: [] for k in ("old_wall", "new_wall", "old_cpu", "new_cpu")}
    for _ in range(rounds):
        for name, c in (("old", old), ("new", new)):
            calls, wall, cpu = 0, time.perf_counter(), time.process_time()
            while calls < count or time.perf_counter() - wall < seconds / rounds:
                episode(c, seq)
                calls += count
            rates[f"{name}_wall"].append(calls * robots / (time.perf_counter() - wall))
            rates[f"{name}_cpu"].append(calls * robots / (time.process_time() - cpu))
    med = {f"{k}_decisions_per_s": float(np.median(v)) for k, v in rates.items()}
    profile = cProfile.Profile()
    profile.enable()
    episode(new, seq)
    profile.disable()
    stats = pstats.Stats(profile).sort_stats("tottime")
    total = sum(v[2] for v in stats.stats.values())
    top = sorted(stats.stats.items(), key=lambda kv: -kv[1][2])[:8]
    return {
        "agent_type": agent_type, "robots": robots, "periods": count, "options": str(new.options),
        **med,
        "speedup_wall": med["new_wall_decisions_per_s"] / med["old_wall_decisions_per_s"],
        "speedup_cpu": med["new_cpu_decisions_per_s"] / med["old_cpu_decisions_per_s"],
        "equal_actions": equal,
        "new_profile_share": [
            {"function": f"{Path(f).name}:{line}({fn})", "share": v[2] / total} for (f, line, fn), v in top
        ],
    }


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--robots", type=int, default=1000)
    parser.add_argument("--periods", type=int, default=20)
    parser.add_argument("--seconds", type=float, default=4.0, help="timing per path and robot type (s)")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    rows = [measure(kind, args.robots, args.periods, args.seconds) for kind in ("holonomic", "tank")]
    result = {"machine": {"platform": platform.platform(), "python": platform.python_version(),
                          "torch": torch.__version__, "torch_threads": 1}, "controllers": rows}
    for r in rows:
        print(f"{r['agent_type']:<10} {r['robots']} robots: old {r['old_wall_decisions_per_s']:,.0f}/s wall "
              f"({r['old_cpu_decisions_per_s']:,.0f} cpu), new {r['new_wall_decisions_per_s']:,.0f}/s wall "
              f"({r['new_cpu_decisions_per_s']:,.0f} cpu): x{r['speedup_wall']:.2f} wall, x{r['speedup_cpu']:.2f} cpu, "
              f"equal actions {r['equal_actions']}")
        for p in r["new_profile_share"]:
            print(f"    {p['share']:6.1%}  {p['function']}")
    if args.json:
        args.json.write_text(json.dumps(result, indent=1))
    return result


if __name__ == "__main__":
    main()
