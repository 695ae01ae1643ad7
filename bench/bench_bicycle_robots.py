"""Per-robot records of bicycle evaluate episodes: where each robot started relative to its target,
its hops and the BFS hops, its final distance, its first actions.

The hops (node changes until the robot entered its goal cell, what the ratio counts) are also split:
``cell_hops`` changed the position cell (the rest changed only the heading bin), ``flicker_hops`` returned
to the node of two hops before (a pose jiggling on a bin edge), and ``reverse_periods`` counts the
periods it was sent ``backward`` before entering its goal cell. The out-and-back hops (two per flicker)
are split by the motions that made them (``out_and_back``): the same motion both ways (the pose jiggled
across the edge), ``backward`` one way and a forward motion the other (a reverse that crossed an edge and
was undone at once), a steer one way and then the other, or any other change.

The path-length ratio of ``nlswarm evaluate`` is a mean over robots and a few long loops dominate it;
this says which start poses cost them. Same episodes as ``nlswarm evaluate --seed S`` (the same rng
sequence of ``nlswarm_mj.app.evaluation.evaluate``, gating off, 10 robots, 400 periods).

    .venv/bin/python bench/bench_bicycle_robots.py --seeds 30 31 [--options '{"lookahead": 3}'] --out FILE.json

``--options``: JSON of ``PlannerOptions`` fields laid over the shipped checkpoint's.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.bench_formations import write_json  # noqa: E402
from cml.reference import shortest_path_lengths  # noqa: E402
from nlswarm_mj.agents import SPECS  # noqa: E402
from nlswarm_mj.app import training  # noqa: E402
from nlswarm_mj.app.evaluation import random_targets, stack_masks  # noqa: E402
from nlswarm_mj.sim.env import parallel_env  # noqa: E402

N_AGENTS, MAX_STEPS = 10, 400
BACKWARD = SPECS["bicycle"].actions.index("backward")


def evaluate_episodes(trained, seed: int, episodes: int):
    """Yield (episode, env, obs, infos, targets) for the episodes ``nlswarm evaluate --seed S`` runs
    (the same rng sequence, gating off), the controller reset for each; the env is closed after."""
    cfg = trained.config
    env = parallel_env(**cfg.env_kwargs(), n_agents=N_AGENTS, gating=False, max_cycles=MAX_STEPS)
    rng = np.random.default_rng(seed)
    try:
        for episode in range(episodes):
            obs, infos = env.reset(seed=int(rng.integers(2**31)))
            targets = random_targets(rng, N_AGENTS, cfg.arena_size, obstacles=env.config.obstacles)
            env.set_targets(targets)
            trained.controller.reset()
            yield episode, env, obs, infos, targets
    finally:
        env.close()


def robot_records(trained, seed: int, episodes: int) -> list[dict]:
    """One record per robot of ``episodes`` episodes from ``seed``."""
    c, cfg = trained.controller, trained.config
    records = []
    for episode, env, obs, infos, targets in evaluate_episodes(trained, seed, episodes):
        states = np.stack(list(obs.values())).astype(np.float64)
        start_states, node = states.copy(), c.discretiser.nodes(states)
        start, goals = node.copy(), c.goal_nodes(targets)
        in_goal = np.where((goals == node[:, None]).any(axis=1), 0, -1)
        hops, actions = np.zeros(N_AGENTS, dtype=np.int64), [[] for _ in range(N_AGENTS)]
        visited, motions = [[int(n)] for n in node], [[] for _ in range(N_AGENTS)]
        for step in range(1, MAX_STEPS + 1):
            a = c.act(states, targets, stack_masks(infos, env.possible_agents))
            for i in np.flatnonzero(in_goal < 0):
                actions[i].append(int(a[i]))
            obs, _, _, _, infos = env.step(dict(zip(env.possible_agents, a.tolist())))
            states = np.stack(list(obs.values())).astype(np.float64)
            new = c.discretiser.nodes(states)
            for i in np.flatnonzero((new != node) & (in_goal < 0)):
                visited[i].append(int(new[i]))
                motions[i].append(int(a[i]))
            hops += (new != node) & (in_goal < 0)
            node = new
            in_goal[(in_goal < 0) & (goals == node[:, None]).any(axis=1)] = step
        final = np.linalg.norm(states[:, :2] - targets, axis=1)
        shortest = np.take_along_axis(shortest_path_lengths(trained.graph, start), goals, axis=1).min(axis=1)
        for i in range(N_AGENTS):
            d = targets[i] - start_states[i, :2]
            bearing = (np.arctan2(d[1], d[0]) - start_states[i, 2] + np.pi) % (2 * np.pi) - np.pi
            measured = in_goal[i] > 0 and final[i] <= cfg.cell_size and np.isfinite(shortest[i]) and shortest[i] > 0
            records.append({
                "seed": seed, "episode": episode, "robot": i, "start_distance_m": float(np.hypot(*d)),
                "target_bearing_deg": float(np.degrees(bearing)), "hops": int(hops[i]), "bfs_hops": float(shortest[i]),
                "success": bool(final[i] <= cfg.cell_size), "final_distance_m": float(final[i]),
                "ratio": float(hops[i] / shortest[i]) if measured else None, "entered_goal_cell_at": int(in_goal[i]),
                "actions": "".join(map(str, actions[i][:80])),
                **hop_split(visited[i], c.discretiser.n_headings * c.discretiser.n_steer, actions[i]),
                "out_and_back": out_and_back(visited[i], motions[i]),
            })
    return records


def hop_split(visited: list[int], per_cell: int, actions: list[int]) -> dict[str, int]:
    """Of one robot's hops (``visited``: its nodes, one per change): those that changed its cell, those back to
    the node of two hops before; and its ``backward`` periods (``actions``, until it entered its goal cell)."""
    cells = [n // per_cell for n in visited]
    return {"cell_hops": sum(a != b for a, b in zip(cells, cells[1:])),
            "flicker_hops": sum(visited[k] == visited[k - 2] for k in range(2, len(visited))),
            "reverse_periods": actions.count(BACKWARD)}


LEFT, RIGHT = {2, 3}, {4, 5}  # steer_hard_left, steer_left; steer_right, steer_hard_right


def out_and_back(visited: list[int], motions: list[int]) -> dict[str, int]:
    """One robot's out-and-back hops (node A -> B -> A, two hops each) by the motions that made them
    (``motions[k]``: the action sent the period of the hop into ``visited[k + 1]``)."""
    kinds = {"same_motion": 0, "reverse_then_forward": 0, "steer_back": 0, "other": 0}
    for k in range(2, len(visited)):
        if visited[k] != visited[k - 2]:
            continue
        out, back = motions[k - 2], motions[k - 1]
        if out == back:
            kinds["same_motion"] += 2
        elif BACKWARD in (out, back):
            kinds["reverse_then_forward"] += 2
        elif {out, back} & LEFT and {out, back} & RIGHT:
            kinds["steer_back"] += 2
        else:
            kinds["other"] += 2
    return kinds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim", default="kinematic", choices=("kinematic", "mujoco"))
    parser.add_argument("--seeds", type=int, nargs="+", required=True)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--options", default="{}", help="JSON of PlannerOptions fields over the checkpoint's")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    trained = training.load_default("bicycle", args.sim)
    try:
        options = dataclasses.replace(trained.controller.options, **json.loads(args.options))
    except (json.JSONDecodeError, TypeError, ValueError) as err:
        raise SystemExit(f"--options: {err}") from None
    trained = trained.with_options(options)
    records = [r for seed in args.seeds for r in robot_records(trained, seed, args.episodes)]
    ratios = [r["ratio"] for r in records if r["ratio"] is not None]
    print(f"success {np.mean([r['success'] for r in records]):.3f}, ratio {np.mean(ratios):.3f} "
          f"({len(ratios)} of {len(records)} robots measured)")
    rated = [r for r in records if r["ratio"] is not None]
    print("measured robots: " + ", ".join(f"{k} {sum(r[k] for r in rated):g}" for k in
                                          ("hops", "bfs_hops", "cell_hops", "flicker_hops", "reverse_periods")))
    kinds = {k: sum(r["out_and_back"][k] for r in rated) for k in rated[0]["out_and_back"]} if rated else {}
    print("out-and-back hops by motion: " + ", ".join(f"{k} {v}" for k, v in kinds.items()))
    write_json(Path(args.out), {"sim": args.sim, "options": dataclasses.asdict(options), "robots": records})


if __name__ == "__main__":
    main()
