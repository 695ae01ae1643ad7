"""Why the tanks of one formation-bench episode missed: re-run it and trace each missed tank.

Run:  PYTHONPATH=. .venv/bin/python bench/trace_tank_misses.py SEED "COMMAND TEXT" [kinematic|mujoco]

Per segment: whether it was reached and its goal swaps (``Segment.swaps``); per missed tank
(``EpisodeResult.missed``): its final pose, target and the target's bearing, how often its target
changed (goal swaps), its closest approach and when, metres moved in the last 10 s, the headings at
which the run's gate (±60°, 0.35 m) lets it drive forward where it ended (every 15°, the four bin
centres apart; from the kinematic lidar, the other robots where they stood) and its neighbours within
1.2 m (robot@distance/bearing). Tank-only swarms, ``nlswarm run``'s defaults but for the seed.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from nlswarm_mj.app.pipeline import RunConfig, run_commands
from nlswarm_mj.app.sequence import parse_sequence
from nlswarm_mj.sim.env import parallel_env


def free_headings(poses, i):
    """heading (deg, every 15) -> (forward, backward) permitted for robot ``i`` where it stands, the others as they stand."""
    out = {}
    env = parallel_env(agent_types="tank", backend="kinematic", n_agents=len(poses), clearance=0.35,
                       gate_cone=math.radians(60), max_cycles=10**6)
    try:
        for deg in range(0, 360, 15):
            p = poses.copy()
            p[i, 2] = math.radians(deg)
            _, infos = env.reset(seed=0, options={"poses": p})
            out[deg] = (int(infos[f"agent_{i}"]["action_mask"][0]), int(infos[f"agent_{i}"]["action_mask"][1]))
    finally:
        env.close()
    return out

def trace(seed, text, sim="kinematic"):
    """Re-run the episode and print the trace (module docstring)."""
    cfg = RunConfig(agent_type="tank", sim=sim, seed=seed)
    r = run_commands(text, parse_sequence(text), cfg)
    for s in r.segments:
        miss = r.missed(s)
        end = s.start_step + s.steps
        print(f"seed {seed} {text!r} seg start {s.start_step} steps {s.steps} reached {s.reached} swaps {len(s.swaps)} {s.swaps}")
        if not miss:
            continue
        poses = np.concatenate([r.paths[:, end], r.headings[:, end, None]], axis=1)
        for m in miss:
            i = m.agent
            tgt = r.targets[i, s.start_step:end + 1]
            changes = int((np.abs(np.diff(tgt, axis=0)) > 1e-9).any(axis=1).sum())
            d = np.linalg.norm(r.paths[i, s.start_step:end + 1] - s.formation.targets[i], axis=1)
            best = int(np.nanargmin(d))
            fh = free_headings(poses, i)
            fwd = [k for k, v in fh.items() if v[0]]
            bins = [k for k in (0, 90, 180, 270) if fh[k][0]]
            t = s.formation.targets[i]
            bearing = math.degrees(math.atan2(t[1] - poses[i, 1], t[0] - poses[i, 0])) % 360
            near = []
            for j in range(len(poses)):
                if j == i: continue
                dd = np.hypot(*(poses[j, :2] - poses[i, :2]))
                if dd < 1.2:
                    near.append(f"{j}@{dd:.2f}m/{math.degrees(math.atan2(poses[j,1]-poses[i,1], poses[j,0]-poses[i,0]))%360:.0f}")
            moved_last = float(np.linalg.norm(np.diff(r.paths[i, end-100:end+1], axis=0), axis=1).sum())
            print(f"  agent {i} {m.reason} {m.distance_m:.2f} m | pos ({poses[i,0]:.2f},{poses[i,1]:.2f}) hd {math.degrees(poses[i,2])%360:.0f} tgt ({t[0]:.2f},{t[1]:.2f}) bearing {bearing:.0f}"
                  f" | target changes {changes} | best {d[best]:.2f} at {best} | moved last10s {moved_last:.2f}"
                  f" | bins free {bins} | fwd free {fwd} | near {near}")
            print(f"     {m.detail}")
    return r


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("seed", type=int)
    parser.add_argument("text", help="the command, as bench_formations.py runs it")
    parser.add_argument("sim", nargs="?", default="kinematic", choices=("kinematic", "mujoco"))
    args = parser.parse_args()
    try:
        trace(args.seed, args.text, args.sim)
    except ValueError as error:  # a text that is not a command, an object agent the swarm lacks
        parser.exit(2, f"trace_tank_misses: {error}\n")


if __name__ == "__main__":
    main()
