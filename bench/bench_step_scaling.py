"""CPU time of one env step against the swarm's size: where a per-step cost grows faster than N.

Run:  .venv/bin/python bench/bench_step_scaling.py [--backends kinematic mujoco] [--sizes 25 50 100 200]

Holonomic robots in a 30 m arena, gating on, random actions from a seeded generator, 50 steps
after a seeded reset; CPU time (``time.process_time``) per step and per robot.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import nlswarm_mj


def step_cpu_ms(backend: str, n: int, steps: int = 50) -> float:
    env = nlswarm_mj.parallel_env(agent_types="holonomic", n_agents=n, backend=backend, arena_size=30.0,
                                  gating=True, max_cycles=10**6)
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    actions = [{a: int(rng.integers(4)) for a in env.agents} for _ in range(steps)]
    start = time.process_time()
    for a in actions:
        env.step(a)
    env.close()
    return 1000.0 * (time.process_time() - start) / steps


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--backends", nargs="+", default=["kinematic"], choices=["kinematic", "mujoco"])
    p.add_argument("--sizes", nargs="+", type=int, default=[25, 50, 100, 200])
    args = p.parse_args()
    for backend in args.backends:
        for n in args.sizes:
            ms = step_cpu_ms(backend, n)
            print(f"{backend:9s} N={n:4d}: {ms:7.2f} ms CPU per step, {1000 * ms / n:6.1f} us per robot")


if __name__ == "__main__":
    main()
