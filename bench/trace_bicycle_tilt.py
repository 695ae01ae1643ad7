"""The body state of MuJoCo bicycles over ``nlswarm evaluate`` episodes: tilt, height, contacts.

Re-runs the episodes of ``nlswarm evaluate --agent-type bicycle --sim mujoco --seeds S`` (the same
rng sequence, gating off, 10 robots, 400 periods, the shipped checkpoint) and, per period, reads each
chassis' free joint: its tilt (angle of the body z axis from the vertical), roll and pitch, its
height, its wheel-floor contact points and whether its hull touches another robot. Each record is one
robot; misses (final distance over one cell) carry their per-period trace, so an overturn, a robot
lifted onto a neighbour or a flipped heading shows.

    PYTHONPATH=. .venv/bin/python bench/trace_bicycle_tilt.py --seeds 80 82 --out FILE.json
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.bench_formations import write_json  # noqa: E402
from nlswarm_mj.app import training  # noqa: E402
from bench.bench_bicycle_robots import MAX_STEPS, N_AGENTS, evaluate_episodes  # noqa: E402
from nlswarm_mj.app.evaluation import stack_masks  # noqa: E402
from nlswarm_mj.sim import model_paths as mp  # noqa: E402

OVERTURNED_DEG = 45.0


def body_state(model: mujoco.MjModel, data: mujoco.MjData, n: int) -> dict[str, np.ndarray]:
    """Per robot: tilt, roll, pitch (deg), chassis z (m), wheels on the floor, hull-to-robot contact."""
    tilt, roll, pitch, z = (np.zeros(n) for _ in range(4))
    for i in range(n):
        body = model.body(mp.agent_prefix(i) + mp.ROOT_BODY).id
        r = data.xmat[body].reshape(3, 3)
        tilt[i] = np.degrees(np.arccos(np.clip(r[2, 2], -1, 1)))
        roll[i] = np.degrees(np.arctan2(r[2, 1], r[2, 2]))
        pitch[i] = np.degrees(-np.arcsin(np.clip(r[2, 0], -1, 1)))
        z[i] = data.xpos[body][2]
    wheels, touch = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=bool)
    floor = model.geom(mp.FLOOR_GEOM).id
    owner = {}
    for i in range(n):
        pre = mp.agent_prefix(i)
        for g in ("rear_wheel", "front_wheel", mp.HULL_GEOM):
            owner[model.geom(pre + g).id] = (i, g)
    for c in data.contact[: data.ncon]:
        a, b = owner.get(c.geom1), owner.get(c.geom2)
        for mine, other, og in ((a, b, c.geom2), (b, a, c.geom1)):
            if mine is None:
                continue
            if mine[1] != mp.HULL_GEOM and og == floor:
                wheels[mine[0]] += 1
            if mine[1] == mp.HULL_GEOM and other is not None and other[0] != mine[0]:
                touch[mine[0]] = True
    return {"tilt": tilt, "roll": roll, "pitch": pitch, "z": z, "wheel_contacts": wheels, "touch": touch}


def robot_records(trained, seed: int, episodes: int) -> list[dict]:
    """One record per robot of ``episodes`` episodes from ``seed`` (misses with their per-period trace)."""
    c, cfg = trained.controller, trained.config
    records = []
    for episode, env, obs, infos, targets in evaluate_episodes(trained, seed, episodes):
        backend = env.backend
        states = np.stack(list(obs.values())).astype(np.float64)
        trace = []
        for _ in range(MAX_STEPS):
            a = c.act(states, targets, stack_masks(infos, env.possible_agents))
            obs, _, _, _, infos = env.step(dict(zip(env.possible_agents, a.tolist())))
            states = np.stack(list(obs.values())).astype(np.float64)
            s = body_state(backend.model, backend.data, N_AGENTS)
            s["dist"] = np.linalg.norm(states[:, :2] - targets, axis=1)
            s["v"], s["theta"], s["action"] = states[:, 3], np.degrees(states[:, 2]), a
            trace.append(s)
        for i in range(N_AGENTS):
            tilt = np.array([t["tilt"][i] for t in trace])
            over = np.flatnonzero(tilt > OVERTURNED_DEG)
            rec = {"seed": seed, "episode": episode, "robot": i,
                   "final_distance_m": float(trace[-1]["dist"][i]),
                   "success": bool(trace[-1]["dist"][i] <= cfg.cell_size),
                   "max_tilt_deg": float(tilt.max()), "first_overturned_period": int(over[0] + 1) if len(over) else None,
                   "max_z_m": float(max(t["z"][i] for t in trace)),
                   "periods_hull_touching": int(sum(t["touch"][i] for t in trace))}
            if not rec["success"]:
                rec["trace"] = [{k: (round(float(t[k][i]), 3) if k != "action" else int(t[k][i]))
                                 for k in ("dist", "tilt", "roll", "pitch", "z", "wheel_contacts", "touch", "v", "theta", "action")}
                                for t in trace]
            records.append(rec)
    return records


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", required=True)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    trained = training.load_default("bicycle", "mujoco")
    records = [r for seed in args.seeds for r in robot_records(trained, seed, args.episodes)]
    misses = [r for r in records if not r["success"]]
    print(f"{len(records)} robots, {len(misses)} misses, {sum(r['first_overturned_period'] is not None for r in misses)} "
          f"of them overturned (tilt > {OVERTURNED_DEG:g} deg); robots overturned in all: "
          f"{sum(r['first_overturned_period'] is not None for r in records)}")
    for r in misses:
        print(f"  seed {r['seed']} ep {r['episode']} robot {r['robot']}: final {r['final_distance_m']:.2f} m, "
              f"max tilt {r['max_tilt_deg']:.0f} deg (over at {r['first_overturned_period']}), max z {r['max_z_m']:.3f} m")
    write_json(Path(args.out), {"seeds": args.seeds, "episodes": args.episodes, "robots": records})


if __name__ == "__main__":
    main()
