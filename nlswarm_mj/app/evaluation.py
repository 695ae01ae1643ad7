"""Episodes toward random targets, and the figures that say how well a controller does.

Figures (all over every robot of every episode):

- ``success_rate``: fraction of robots whose final distance to the target is within one grid cell
  (``cell_size``);
- ``mean_final_distance``: mean distance (m) to the target when the episode ends;
- ``path_length_ratio``: for successful robots, the node-to-node steps they took until they first
  entered their goal cell, divided by the shortest-path steps on the graph the training data revealed, from the same start
  node to the same goal cell (1.0 = as short as BFS);
- ``collisions``: control periods in which some robot touched a wall, obstacle or robot, summed;
- ``stuck_rate``: fraction of robots that ended outside the success radius having gained less than
  ``stuck_progress`` metres on their best distance in their last ``stuck_steps`` periods;
- ``mean_time_to_target_s``: mean time (s) until a robot first entered its goal cell (successful ones).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from cml.reference import shortest_path_lengths
from nlswarm_mj.sim.env import SwarmParallelEnv

Act = Callable[[NDArray[np.float64], NDArray[np.float64], NDArray[np.int8]], NDArray[np.int64]]
"""(states B×k, targets B×2, action masks B×A) -> env actions (B,)."""


@dataclass
class EvalResult:
    """What ``evaluate`` measured; ``as_dict`` is the JSON of ``nlswarm evaluate``."""

    success_rate: float
    mean_final_distance: float
    path_length_ratio: float | None
    collisions: int
    stuck_rate: float
    mean_time_to_target_s: float | None
    episodes: int
    robots: int
    max_steps: int

    def as_dict(self) -> dict:
        """JSON-ready figures."""
        return asdict(self)


def random_targets(
    rng: np.random.Generator, n: int, arena_size: float, margin: float = 0.75, min_gap: float = 1.0,
    obstacles: tuple = (),
) -> NDArray[np.float64]:
    """``n`` target points inside the arena, ``margin`` from the walls, ``min_gap`` apart, off obstacles."""
    half = arena_size / 2.0 - margin
    points: list[NDArray[np.float64]] = []
    for _ in range(10000 * n):
        p = rng.uniform(-half, half, size=2)
        if any(abs(p[0] - o.x) < o.half_x + margin and abs(p[1] - o.y) < o.half_y + margin for o in obstacles):
            continue
        if all(np.hypot(*(p - q)) >= min_gap for q in points):
            points.append(p)
            if len(points) == n:
                return np.array(points)
    raise ValueError(f"cannot place {n} targets {min_gap} m apart in a {arena_size} m arena")


def evaluate(
    env: SwarmParallelEnv,
    act: Act,
    *,
    episodes: int,
    seed: int,
    max_steps: int,
    cell_size: float,
    node_of: Callable[[NDArray[np.float64]], NDArray[np.int64]] | None = None,
    goal_nodes_of: Callable[[NDArray[np.float64]], NDArray[np.int64]] | None = None,
    graph: NDArray[np.int64] | None = None,
    reset: Callable[[], None] | None = None,
    stuck_steps: int = 50,
    stuck_progress: float = 0.1,
) -> EvalResult:
    """Run ``episodes`` episodes of the whole swarm toward random targets and measure them.

    Args:
        env: the parallel env (any agent types).
        act: the controller.
        episodes: episodes to run; each has fresh random poses and targets from ``seed``.
        seed: seeds poses and targets.
        max_steps: control periods per episode.
        cell_size: success radius (m), one grid cell.
        node_of: states -> node per robot; with ``goal_nodes_of`` and ``graph`` it enables the
            path-length ratio (None: ratio not measured).
        goal_nodes_of: targets -> (B, k) acceptable goal nodes per robot.
        graph: (n_nodes, n_actions) transition table the data revealed (−1 = no edge).
        reset: called at the start of every episode (e.g. to clear a planner's memory).
        stuck_steps, stuck_progress: the stuck criterion (periods, metres).
    """
    rng = np.random.default_rng(seed)
    cfg = env.config
    n = cfg.n_agents
    final, stuck, reach_time, ratios = [], [], [], []
    collisions = 0
    env.max_cycles = max_steps
    for _ in range(episodes):
        obs, infos = env.reset(seed=int(rng.integers(2**31)))
        targets = random_targets(rng, n, cfg.arena_size, obstacles=cfg.obstacles)
        env.set_targets(targets)
        if reset is not None:
            reset()
        states = np.stack(list(obs.values())).astype(np.float64)
        best = np.linalg.norm(states[:, :2] - targets, axis=1)
        best_at = np.zeros(n, dtype=np.int64)
        first_reach = np.full(n, -1)
        hops = np.zeros(n, dtype=np.int64)
        measure_path = graph is not None and node_of is not None and goal_nodes_of is not None
        if measure_path:
            node = node_of(states)
            start_node = node.copy()
            goal_sets = goal_nodes_of(targets)
            in_goal_at = np.where((goal_sets == node[:, None]).any(axis=1), 0, -1)
        for step in range(1, max_steps + 1):
            masks = _masks(infos, env.possible_agents)
            actions = act(states, targets, masks)
            obs, _, terminated, truncated, infos = env.step(dict(zip(env.possible_agents, actions.tolist())))
            if not obs:
                break
            states = np.stack(list(obs.values())).astype(np.float64)
            collisions += sum(int(i["collisions"]) for i in infos.values())
            dist = np.linalg.norm(states[:, :2] - targets, axis=1)
            improved = dist < best - stuck_progress
            best = np.where(improved, dist, np.minimum(best, dist))
            best_at[improved] = step
            if measure_path:
                new_node = node_of(states)
                hops += (new_node != node) & (in_goal_at < 0)
                node = new_node
                in_goal_at[(in_goal_at < 0) & (goal_sets == node[:, None]).any(axis=1)] = step
            newly = (dist <= cell_size) & (first_reach < 0)
            first_reach[newly] = step
            if any(terminated.values()) or any(truncated.values()):
                break
        dist = np.linalg.norm(states[:, :2] - targets, axis=1)
        final.append(dist)
        stuck.append((dist > cell_size) & (step - best_at >= stuck_steps))
        reach_time.extend((first_reach[first_reach > 0] * cfg.control_dt).tolist())
        if measure_path:
            ok = (in_goal_at > 0) & (dist <= cell_size)
            if ok.any():
                bfs = shortest_path_lengths(graph, start_node[ok])
                shortest = np.take_along_axis(bfs, goal_sets[ok], axis=1).min(axis=1)
                valid = np.isfinite(shortest) & (shortest > 0)
                ratios.extend((hops[ok][valid] / shortest[valid]).tolist())
    final_d = np.concatenate(final)
    return EvalResult(
        success_rate=float(np.mean(final_d <= cell_size)),
        mean_final_distance=float(final_d.mean()),
        path_length_ratio=float(np.mean(ratios)) if ratios else None,
        collisions=int(collisions),
        stuck_rate=float(np.mean(np.concatenate(stuck))),
        mean_time_to_target_s=float(np.mean(reach_time)) if reach_time else None,
        episodes=episodes,
        robots=int(len(final_d)),
        max_steps=max_steps,
    )


def _masks(infos: dict, agents: list[str]) -> NDArray[np.int8]:
    """Stack the per-robot action masks, padded with 0 to the longest (mixed swarms)."""
    width = max(len(infos[a]["action_mask"]) for a in agents)
    out = np.zeros((len(agents), width), dtype=np.int8)
    for i, a in enumerate(agents):
        m = infos[a]["action_mask"]
        out[i, : len(m)] = m
    return out
