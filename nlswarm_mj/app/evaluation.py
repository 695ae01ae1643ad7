"""Episodes toward random targets, and the figures that say how well a controller does.

Figures (all over every robot of every episode):

- ``success_rate``: fraction of robots whose final distance to the target is within one grid cell
  (``cell_size``);
- ``mean_final_distance``: mean distance (m) to the target when the episode ends;
- ``path_length_ratio``: for successful robots, the node-to-node steps they took until they first
  entered their goal cell, divided by the shortest-path steps on the graph the training data revealed, from the same start
  node to the same goal cell (1.0 = as short as BFS);
- ``path_length_ratio_standing`` (gated runs): the same steps divided by the shortest path on that
  graph that sees the other robots as they stood at the start (:mod:`nlswarm_mj.app.standing_robots`:
  cells within ``blocked_radius_m`` of another robot's start removed), the fairer reference for gated
  robots, which may not drive through each other; ``standing_unreachable`` counts the robots whose
  goal those cells cut off (their empty-arena steps stand in);
- ``collisions``: control periods in which some robot touched a wall, obstacle or robot, summed;
- ``stuck_rate``: fraction of robots that ended outside the success radius having gained less than
  ``stuck_progress`` metres on their best distance in their last ``stuck_steps`` periods;
- ``mean_time_to_target_s``: mean time (s) until a robot first entered its goal cell (successful ones).

Over several seeds (:func:`evaluate_seeds`, ``nlswarm evaluate --seeds``): each seed's figures,
the pooled ones (every robot of every seed), the worst seed per figure and a 95 % interval per
figure — Wilson for the rates, a t interval over the per-seed means for the means (one seed: a
bootstrap over its episodes with a fixed rng seed); :mod:`nlswarm_mj.app.seeds` says why.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
from numpy.typing import NDArray

from cml.reference import shortest_path_lengths
from nlswarm_mj.app import seeds as seed_stats
from nlswarm_mj.app.standing_robots import standing_robot_steps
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
    arrived: int = 0
    """Robots that ended within one cell (success_rate = arrived / robots)."""
    stuck: int = 0
    """Robots counted stuck (stuck_rate = stuck / robots)."""
    path_length_ratio_standing: float | None = None
    """The path-length ratio against the standing-robots reference (None: not gated, or no ratio)."""
    standing_unreachable: int = 0
    """Successful robots whose goal the standing robots' cells cut off (empty-arena steps used)."""
    blocked_radius_m: float | None = None
    """Centre distance (m) from another robot's start within which the reference removes a cell."""
    samples: dict[str, list[list[float]]] = field(default_factory=dict, repr=False, compare=False)
    """Per episode, per robot: ``final_distance``, ``ratio`` (successful robots with a measured
    ratio), ``ratio_standing`` (the same robots against the standing-robots reference),
    ``time_to_target_s``; what pooling and the intervals are computed from. Not in the JSON."""

    def as_dict(self) -> dict:
        """JSON-ready figures (the samples left out)."""
        out = asdict(self)
        out.pop("samples")
        return out


FIGURES: dict[str, bool] = {
    "success_rate": True, "stuck_rate": False, "path_length_ratio": False,
    "path_length_ratio_standing": False, "mean_final_distance": False, "mean_time_to_target_s": False, "collisions": False,
}  # fmt: skip
"""The figures reported per seed, and whether higher is better (picks the worst seed)."""

_MEAN_SAMPLES = {"path_length_ratio": "ratio", "path_length_ratio_standing": "ratio_standing",
                 "mean_final_distance": "final_distance",
                 "mean_time_to_target_s": "time_to_target_s"}  # fmt: skip


def pool(results: Sequence[EvalResult]) -> EvalResult:
    """One result over every robot of every result (rates of the pooled robots, means of the
    pooled samples), as if they had been one run."""
    def flat(name: str) -> list[float]:
        return [v for r in results for episode in r.samples.get(name, []) for v in episode]

    def mean(name: str) -> float | None:
        values = flat(name)
        return float(np.mean(values)) if values else None

    robots = sum(r.robots for r in results)
    arrived, stuck = sum(r.arrived for r in results), sum(r.stuck for r in results)
    return EvalResult(
        success_rate=arrived / robots if robots else 0.0,
        mean_final_distance=mean("final_distance") if flat("final_distance") else float("nan"),
        path_length_ratio=mean("ratio"), collisions=sum(r.collisions for r in results),
        stuck_rate=stuck / robots if robots else 0.0, mean_time_to_target_s=mean("time_to_target_s"),
        episodes=sum(r.episodes for r in results), robots=robots,
        max_steps=max(r.max_steps for r in results), arrived=arrived, stuck=stuck,
        path_length_ratio_standing=mean("ratio_standing"),
        standing_unreachable=sum(r.standing_unreachable for r in results),
        blocked_radius_m=results[0].blocked_radius_m if results else None,
        samples={k: [e for r in results for e in r.samples.get(k, [])] for k in _MEAN_SAMPLES.values()},
    )  # fmt: skip


@dataclass
class SeedsResult:
    """``evaluate`` on several seeds: each seed's result and what they say together."""

    seeds: tuple[int, ...]
    per_seed: list[EvalResult]
    """One result per seed, in the order of ``seeds``."""

    @property
    def pooled(self) -> EvalResult:
        """Every robot of every seed as one run (:func:`pool`)."""
        return pool(self.per_seed)

    def ci95(self) -> dict:
        """95 % interval per figure ([low, high]; None where not measured) and ``methods``: the
        rates' Wilson interval over the pooled robots, the means' t interval over the per-seed
        means (one seed: a bootstrap over its episodes, fixed rng seed)."""
        pooled = self.pooled
        out: dict = {
            "success_rate": seed_stats.interval_json(seed_stats.wilson(pooled.arrived, pooled.robots)),
            "stuck_rate": seed_stats.interval_json(seed_stats.wilson(pooled.stuck, pooled.robots)),
        }
        methods = {"success_rate": seed_stats.RATE_CI, "stuck_rate": seed_stats.RATE_CI}
        for figure, sample in _MEAN_SAMPLES.items():
            groups = self.per_seed[0].samples.get(sample) if len(self.per_seed) == 1 else None
            interval, methods[figure] = seed_stats.mean_interval(
                [getattr(r, figure) for r in self.per_seed], groups)
            out[figure] = seed_stats.interval_json(interval)
        out["methods"] = methods
        return out

    def as_dict(self) -> dict:
        """The JSON of ``nlswarm evaluate``: ``seeds``, ``per_seed`` (each seed's figures and its
        ``seed``), ``pooled``, ``worst_seed`` (per figure: the seed and its value), ``ci95``; the
        pooled figures also at the top level, as one seed's were before."""
        per_seed = [{"seed": s, **r.as_dict()} for s, r in zip(self.seeds, self.per_seed)]
        pooled = self.pooled.as_dict()
        return {
            **pooled, "seeds": list(self.seeds), "per_seed": per_seed, "pooled": pooled,
            "worst_seed": {k: seed_stats.worst(per_seed, k, better) for k, better in FIGURES.items()},
            "ci95": self.ci95(),
            "seen_seeds": seed_stats.seen_seeds(self.seeds),
        }  # fmt: skip


def evaluate_seeds(run: Callable[[int], EvalResult], seeds: Sequence[int]) -> SeedsResult:
    """``run(seed)`` (e.g. a controller's ``evaluate`` with that seed) for every seed, in order."""
    seeds = tuple(int(s) for s in seeds)
    if not seeds:
        raise ValueError("evaluate needs at least one seed")
    return SeedsResult(seeds, [run(s) for s in seeds])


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
    node_xy: NDArray[np.float64] | None = None,
    blocked_radius: float | None = None,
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
        node_xy: (n_nodes, 2) cell centre of each node; with ``blocked_radius`` (m, gated runs:
            ``standing_robots.blocked_radius``) it enables the standing-robots ratio.
    """
    rng = np.random.default_rng(seed)
    cfg = env.config
    n = cfg.n_agents
    final, stuck, reach_time, ratios = [], [], [], []
    samples: dict[str, list[list[float]]] = {"final_distance": [], "ratio": [], "ratio_standing": [],
                                             "time_to_target_s": []}
    collisions, standing_unreachable = 0, 0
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
        starts = states[:, :2].copy()
        if measure_path:
            node = node_of(states)
            start_node = node.copy()
            goal_sets = goal_nodes_of(targets)
            in_goal_at = np.where((goal_sets == node[:, None]).any(axis=1), 0, -1)
        for step in range(1, max_steps + 1):
            masks = stack_masks(infos, env.possible_agents)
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
        samples["final_distance"].append(dist.tolist())
        samples["time_to_target_s"].append((first_reach[first_reach > 0] * cfg.control_dt).tolist())
        episode_ratios: list[float] = []
        standing_ratios: list[float] = []
        if measure_path:
            ok = (in_goal_at > 0) & (dist <= cell_size)
            if ok.any():
                bfs = shortest_path_lengths(graph, start_node[ok])
                shortest = np.take_along_axis(bfs, goal_sets[ok], axis=1).min(axis=1)
                valid = np.isfinite(shortest) & (shortest > 0)
                episode_ratios = (hops[ok][valid] / shortest[valid]).tolist()
                ratios.extend(episode_ratios)
                if node_xy is not None and blocked_radius is not None:
                    robots = np.flatnonzero(ok)[valid]
                    around, cut_off = standing_robot_steps(graph, node_xy, starts, robots, start_node[robots],
                                                           goal_sets[robots], blocked_radius)
                    standing_ratios = (hops[robots] / around).tolist()
                    standing_unreachable += int(cut_off.sum())
        samples["ratio"].append(episode_ratios)
        samples["ratio_standing"].append(standing_ratios)
    final_d = np.concatenate(final)
    stuck_all = np.concatenate(stuck)
    return EvalResult(
        success_rate=float(np.mean(final_d <= cell_size)),
        mean_final_distance=float(final_d.mean()),
        path_length_ratio=float(np.mean(ratios)) if ratios else None,
        collisions=int(collisions),
        stuck_rate=float(np.mean(stuck_all)),
        mean_time_to_target_s=float(np.mean(reach_time)) if reach_time else None,
        episodes=episodes,
        robots=int(len(final_d)),
        max_steps=max_steps,
        arrived=int(np.sum(final_d <= cell_size)),
        stuck=int(stuck_all.sum()),
        path_length_ratio_standing=(float(np.mean([v for e in samples["ratio_standing"] for v in e]))
                                    if any(samples["ratio_standing"]) else None),
        standing_unreachable=standing_unreachable,
        blocked_radius_m=blocked_radius if node_xy is not None else None,
        samples=samples,
    )


def stack_masks(infos: dict, agents: Sequence[str]) -> NDArray[np.int8]:
    """Stack the per-robot action masks, padded with 0 to the longest (mixed swarms)."""
    width = max(len(infos[a]["action_mask"]) for a in agents)
    out = np.zeros((len(agents), width), dtype=np.int8)
    for i, a in enumerate(agents):
        m = infos[a]["action_mask"]
        out[i, : len(m)] = m
    return out


def seeds_table(result: SeedsResult) -> list[str]:
    """The lines ``nlswarm evaluate`` prints: one row per seed, the pooled row, the 95 % interval
    and the worst seed of each figure."""
    def cells(r: EvalResult) -> list[str]:
        ratio = "n/a" if r.path_length_ratio is None else f"{r.path_length_ratio:.3f}"
        standing = "n/a" if r.path_length_ratio_standing is None else f"{r.path_length_ratio_standing:.3f}"
        time = "n/a" if r.mean_time_to_target_s is None else f"{r.mean_time_to_target_s:.1f} s"
        return [f"{100 * r.success_rate:.1f} % ({r.arrived}/{r.robots})", ratio, standing,
                f"{r.mean_final_distance:.3f} m", f"{100 * r.stuck_rate:.1f} %", str(r.collisions), time]

    def interval(key: str, scale: float = 1.0, unit: str = "", digits: int = 3) -> str:
        lo_hi = ci.get(key)
        return "n/a" if lo_hi is None else f"{scale * lo_hi[0]:.{digits}f}–{scale * lo_hi[1]:.{digits}f}{unit}"

    def worst(key: str, fmt: str, scale: float = 1.0) -> str:
        entry = seed_stats.worst(per_seed, key, FIGURES[key])
        return "n/a" if entry is None else f"{entry['seed']}: {fmt.format(scale * entry['value'])}"

    ci = result.ci95()
    per_seed = [{"seed": s, **r.as_dict()} for s, r in zip(result.seeds, result.per_seed)]
    head = ["seed", "success", "path-length ratio", "ratio, standing robots", "final distance", "stuck",
            "collisions", "time to target"]
    rows = [[str(s), *cells(r)] for s, r in zip(result.seeds, result.per_seed)]
    rows.append(["pooled", *cells(result.pooled)])
    rows.append(["95 % CI", interval("success_rate", 100, " %", 1), interval("path_length_ratio"),
                 interval("path_length_ratio_standing"),
                 interval("mean_final_distance", unit=" m"), interval("stuck_rate", 100, " %", 1), "",
                 interval("mean_time_to_target_s", unit=" s", digits=1)])
    rows.append(["worst seed", worst("success_rate", "{:.1f} %", 100), worst("path_length_ratio", "{:.3f}"),
                 worst("path_length_ratio_standing", "{:.3f}"),
                 worst("mean_final_distance", "{:.3f} m"), worst("stuck_rate", "{:.1f} %", 100),
                 worst("collisions", "{}"), worst("mean_time_to_target_s", "{:.1f} s")])
    widths = [max(len(row[c]) for row in [head, *rows]) for c in range(len(head))]
    return ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in [head, *rows]]
