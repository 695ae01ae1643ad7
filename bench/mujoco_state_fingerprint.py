"""A fingerprint of MuJoCo physics per swarm type: the hash of every joint position after 300 control
periods of seeded random actions, and the collisions counted on the way.

Run on two commits, equal fingerprints say a model change left those swarms' physics bit for bit as it was
(e.g. a contact change meant for one robot type).

    PYTHONPATH=. .venv/bin/python bench/mujoco_state_fingerprint.py [--swarms tank holonomic tank+holonomic] [--robots 1]
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from nlswarm_mj.agents import SPECS  # noqa: E402
from nlswarm_mj.sim.backends.mujoco_backend import MujocoBackend  # noqa: E402
from nlswarm_mj.sim.world import WorldConfig  # noqa: E402

PERIODS = 300


def fingerprint(types: tuple[str, ...], seed: int = 1) -> tuple[str, int]:
    """(sha1 of qpos after PERIODS random periods, collisions counted) for a swarm of ``types``."""
    backend = MujocoBackend(WorldConfig(types))
    rng = np.random.default_rng(seed)
    backend.reset(rng)
    n_actions = np.array([len(SPECS[t].actions) for t in types])
    collisions = 0
    for _ in range(PERIODS):
        collisions += int(backend.step(rng.integers(0, n_actions)).collisions.sum())
    return hashlib.sha1(backend.data.qpos.tobytes()).hexdigest(), collisions


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--swarms", nargs="+", default=["tank", "holonomic", "tank+holonomic", "bicycle"],
                        help="robot types joined by '+', repeated over the swarm's robots")
    parser.add_argument("--robots", type=int, default=6, help="robots per swarm (1: a lone robot, no robot contacts)")
    args = parser.parse_args()
    for swarm in args.swarms:
        kinds = swarm.split("+")
        types = tuple(kinds[i % len(kinds)] for i in range(args.robots))
        digest, collisions = fingerprint(types)
        print(f"{swarm:16s} qpos sha1 {digest[:16]}  collisions {collisions}")


if __name__ == "__main__":
    main()
