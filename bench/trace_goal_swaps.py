"""Every goal swap of one formation episode, with the pair's distances to target before and after.

Run:  PYTHONPATH=. .venv/bin/python bench/trace_goal_swaps.py SEED "COMMAND TEXT" [tank|mixed] [kinematic|mujoco]

Per swap (``tasks.goal_swap``): the control period, the stalled robot -> the parked robot, the formation
points they traded, each robot's distance to its target before -> after, and the pair's summed and
larger distance before -> after (whether the swap shortened the pair's longer way). Then per segment
whether it was reached, the missed robots and every robot's final distance to its point. ``nlswarm
run``'s defaults but for the seed and swarm; the swapper is the shipped one, read as it decides.
"""

from __future__ import annotations

import argparse

import numpy as np

import nlswarm_mj.app.pipeline as pipeline
from nlswarm_mj.app.pipeline import RunConfig, run_commands
from nlswarm_mj.app.sequence import parse_sequence
from tasks.goal_swap import GoalSwapper


class TracedSwapper(GoalSwapper):
    """The shipped swapper, printing each swap it makes with the distances it was made on."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.period = 0

    def update(self, positions, targets, assignment):
        self.period += 1
        points = np.asarray(assignment).copy()
        swapped = super().update(positions, targets, assignment)
        if swapped is not None:
            a, b = self.swaps[-1]
            p, t = np.asarray(positions, float), np.asarray(targets, float)
            da, db = np.linalg.norm(p[a] - t[a]), np.linalg.norm(p[b] - t[b])
            na, nb = np.linalg.norm(p[a] - t[b]), np.linalg.norm(p[b] - t[a])
            print(f"  period {self.period:4d}  {a} -> {b}  points {points[a]} <-> {points[b]}  "
                  f"{a}: {da:.2f} -> {na:.2f} m  {b}: {db:.2f} -> {nb:.2f} m  "
                  f"sum {da + db:.2f} -> {na + nb:.2f}  max {max(da, db):.2f} -> {max(na, nb):.2f}")
        return swapped


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("seed", type=int)
    parser.add_argument("command")
    parser.add_argument("swarm", nargs="?", default="tank", choices=("tank", "mixed"))
    parser.add_argument("sim", nargs="?", default="kinematic", choices=("kinematic", "mujoco"))
    args = parser.parse_args()
    pipeline.GoalSwapper = TracedSwapper  # the pipeline builds its swapper by this name
    print(f"seed {args.seed} {args.command!r} {args.swarm} {args.sim}")
    result = run_commands(args.command, parse_sequence(args.command),
                          RunConfig(agent_type=args.swarm, sim=args.sim, seed=args.seed))
    for s in result.segments:
        final = np.linalg.norm(result.paths[:, s.start_step + s.steps] - s.formation.targets, axis=1)
        print(f"  segment at {s.start_step}: reached {s.reached}, {len(s.swaps)} swaps, missed "
              f"{[m.agent for m in result.missed(s)]}, final distances {np.round(final, 2).tolist()}")


if __name__ == "__main__":
    main()
