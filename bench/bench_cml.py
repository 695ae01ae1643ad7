"""CML quality against BFS (with the paper notebook's figures side by side), training and planning speed.

Run:  .venv/bin/python bench/bench_cml.py [--json PATH] [--graphs N] [--seconds S] [--threads T]

Quality (same start/goal pairs for every planner, shortest path by BFS on the same graph):

* random connected 32-node graphs, mean degree 3, one action code per directed edge, trained on
  200 random walks of 31 steps for 10 epochs (the notebook's recipe), 1000 start–goal pairs per
  graph; the paper's notebook reports 100 % success and 3.57 vs 3.34 steps (ratio 1.07).
  Rows: this CML's defaults (d 512, λ 0.1, minibatches of 32), the notebook's settings
  (d 1000, η_q 0.1, η_v 0.01, sequential updates), and the defaults with revisit suppression.
* an 8×8 grid with four moves (holonomic-like).
* an 8×8×4 (x, y, heading) lattice (tank-like: forward, backward, turns), goal = the cell at any
  heading: plain 4 action codes (the paper's setup, expected to fail), heading-conditioned codes
  greedy, with 2-step latent lookahead, and with lookahead plus revisit suppression.

Speed (CPU, ``--threads`` torch threads, default 1: these ops are small, and on a shared 2-core
machine a second intra-op thread mostly adds spin-waits): training transitions/s (sample from the replay
buffer + one update) for two batch sizes on a 32×32 grid at d 512; planning decisions/s for
10 and 1000 agents (greedy on the grid, 2-step lookahead on the lattice), with the BFS
policy's decisions/s beside them; wall time to the early-stopped model on the 8×8 grid.
Absolute speeds depend on the shared machine; compare within one run.

Planning at swarm scale (``--swarm-only`` runs just this): 1000 agents, one batched call, the
planner's old path (``utility_table=False``: the float32 computation every call made before the
utility table) and the new one (``cml.utility_table``) timed alternately in one run, in wall and
CPU seconds, with their actions asserted equal: greedy on the 32×32 grid (holonomic), 2-step
lookahead and the shipped tank planner's 3-step lookahead + revisit memory 8 on the 16×16×4
heading-conditioned lattice (random untrained d-512 models: speed does not depend on training).

JSON keys: ``machine``, ``quality`` (list of {world, planner, success_rate, cml_steps,
bfs_steps, path_length_ratio, paper_success_rate, paper_cml_steps, paper_bfs_steps,
paper_ratio}), ``training`` (list of {batch_size, dim, transitions_per_s}), ``planning`` (list of
{world, planner, n_agents, decisions_per_s, bfs_decisions_per_s}), ``swarm`` (list of {world,
planner, n_agents, old/new decisions_per_s wall and cpu, speedup_wall, speedup_cpu,
equal_actions}), ``early_stopping``
({wall_time_s, best_minibatch, minibatches_run, stopped_early, best_distance_hops}).
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

from cml.graphs import GraphWorld, HeadingLattice, grid_world, random_graph_world, rollout
from cml.model import CognitiveMapLearner
from cml.planner import Planner, action_successors
from cml.reference import ShortestPathPolicy
from cml.replay import ReplayBuffer
from cml.train import TrainConfig, graph_evaluator, random_pairs, random_walks, train

PAPER = {
    "paper_success_rate": 1.0,
    "paper_cml_steps": 3.57,
    "paper_bfs_steps": 3.34,
    "paper_ratio": 1.07,
}
"""The CML paper notebook's result on random 32-node graphs (1000 start–goal pairs)."""


def fitted(world: GraphWorld, config: TrainConfig, walks: int, steps: int, epochs: int, seed: int):
    """A CML trained on random walks of ``world``, and the walks' transitions."""
    data = random_walks(world, walks, steps, seed=seed)
    buffer = ReplayBuffer(len(data[0]), seed=seed)
    buffer.add(*data)
    n = epochs * len(buffer) // config.batch_size
    config = TrainConfig(**{**config.__dict__, "n_minibatches": n, "eval_every": n, "patience": 0})
    model = config.new_model(world.n_states, world.n_actions)
    train(model, buffer, lambda m: {"mean_final_distance": 0.0}, config, progress=False)
    return model, data


def measure(world: GraphWorld, act: Callable, starts, goals, max_steps: int) -> dict:
    """Success rate and steps of ``act`` against BFS on the same pairs."""
    result = rollout(world, act, starts, goals, max_steps)
    shortest = ShortestPathPolicy(world.table).distances(starts, goals)
    ok = result.reached
    return {
        "success": int(ok.sum()),
        "pairs": len(ok),
        "cml_steps_sum": int(result.steps[ok].sum()),
        "bfs_steps_sum": float(shortest[ok].sum()),
    }


def summarise(world: str, planner: str, parts: list[dict], paper: dict | None = None) -> dict:
    success = sum(p["success"] for p in parts)
    cml, bfs = sum(p["cml_steps_sum"] for p in parts), sum(p["bfs_steps_sum"] for p in parts)
    row = {
        "world": world,
        "planner": planner,
        "success_rate": success / sum(p["pairs"] for p in parts),
        "cml_steps": cml / max(success, 1),
        "bfs_steps": bfs / max(success, 1),
        "path_length_ratio": cml / bfs if bfs else float("nan"),
    }
    return {**row, **(paper or {k: None for k in PAPER})}


def quality(n_graphs: int) -> list[dict]:
    rows = []
    defaults = TrainConfig(batch_size=32)
    notebook = TrainConfig(batch_size=1, dim=1000, lr_q=0.1, lr_v=0.01)
    parts: dict[str, list[dict]] = {"defaults": [], "notebook": [], "memory": []}
    for g in range(n_graphs):
        world = random_graph_world(32, 3.0, seed=g)
        starts, goals = random_pairs(world, 1000, seed=1000 + g)
        model, _ = fitted(world, defaults, 200, 31, 10, seed=g)
        parts["defaults"].append(
            measure(world, lambda n, gs, m, mo=model: mo.act(n, gs[:, 0], m), starts, goals, 60)
        )
        memory = Planner(model, revisit_memory=8)
        parts["memory"].append(
            measure(world, lambda n, gs, m, p=memory: p.act(n, gs[:, 0], m), starts, goals, 60)
        )
        nb_model, _ = fitted(world, notebook, 200, 31, 10, seed=g)
        parts["notebook"].append(
            measure(world, lambda n, gs, m, mo=nb_model: mo.act(n, gs[:, 0], m), starts, goals, 60)
        )
    name = f"random 32-node graphs (x{n_graphs})"
    rows.append(summarise(name, "CML defaults (d 512, λ 0.1, batch 32)", parts["defaults"], PAPER))
    rows.append(
        summarise(name, "CML notebook (d 1000, η_v 0.01, sequential)", parts["notebook"], PAPER)
    )
    rows.append(summarise(name, "CML defaults + revisit memory 8", parts["memory"], PAPER))

    grid = grid_world(8, 8)
    starts, goals = random_pairs(grid, 1000, seed=7)
    model, _ = fitted(grid, defaults, 200, 31, 10, seed=0)
    rows.append(
        summarise(
            "8x8 grid",
            "CML defaults",
            [measure(grid, lambda n, gs, m: model.act(n, gs[:, 0], m), starts, goals, 60)],
        )
    )

    rng = np.random.default_rng(11)
    for conditioned in (False, True):
        lattice = HeadingLattice(8, 8, 4, heading_conditioned=conditioned)
        world = lattice.world
        starts = rng.integers(world.n_states, size=1200)
        goals = lattice.cell_nodes(rng.integers(64, size=1200))
        keep = ~(goals == starts[:, None]).any(axis=1)
        starts, goals = starts[keep][:1000], goals[keep][:1000]
        model, data = fitted(world, defaults, 400, 50, 10, seed=0)
        successors = action_successors(*data, world.n_actions)
        codes = "heading-conditioned codes" if conditioned else "plain 4 codes"
        options = [(1, 0), (2, 0), (2, 8)] if conditioned else [(1, 0), (2, 8)]
        for k, memory in options:
            planner = Planner(model, lookahead=k, revisit_memory=memory, successors=successors)
            act = lambda n, gs, m, p=planner, mo=model: p.act(n, mo.goal_embedding(gs), m)
            label = (
                f"{codes}, "
                + ("greedy" if k == 1 else f"lookahead {k}")
                + (f" + memory {memory}" if memory else "")
            )
            rows.append(
                summarise("8x8x4 heading lattice", label, [measure(world, act, starts, goals, 150)])
            )
    return rows


def rate(fn: Callable[[], object], seconds: float) -> float:
    """Calls per second of ``fn`` over about ``seconds`` (after one warm-up call)."""
    fn()
    calls, start = 0, time.perf_counter()
    while calls < 3 or time.perf_counter() - start < seconds:
        fn()
        calls += 1
    return calls / (time.perf_counter() - start)


def training_speed(seconds: float) -> list[dict]:
    world = grid_world(32, 32)
    buffer = ReplayBuffer(200_000, seed=0)
    buffer.add(*random_walks(world, 1000, 100, seed=0))
    rows = []
    for batch_size in (64, 1024):
        model = CognitiveMapLearner(world.n_states, world.n_actions, 512, seed=0)
        per_s = rate(lambda b=batch_size, m=model: m.update(*buffer.sample(b)), seconds)
        rows.append({"batch_size": batch_size, "dim": 512, "transitions_per_s": per_s * batch_size})
    return rows


def planning_speed(seconds: float) -> list[dict]:
    rows = []
    grid = grid_world(32, 32)
    grid_model = CognitiveMapLearner(grid.n_states, grid.n_actions, 512, seed=0)
    lattice = HeadingLattice(16, 16, 4)
    lat_model = CognitiveMapLearner(lattice.world.n_states, lattice.world.n_actions, 512, seed=0)
    successors = action_successors(
        *random_walks(lattice.world, 300, 40, seed=0), lattice.world.n_actions
    )
    rng = np.random.default_rng(0)
    cases = [
        ("32x32 grid", "greedy (eq. 5)", grid, Planner(grid_model)),
        (
            "16x16x4 lattice",
            "lookahead 2",
            lattice.world,
            Planner(lat_model, lookahead=2, successors=successors),
        ),
    ]
    for world_name, planner_name, world, planner in cases:
        bfs = ShortestPathPolicy(world.table)
        for n_agents in (10, 1000):
            nodes = rng.integers(world.n_states, size=n_agents)
            goals = rng.integers(world.n_states, size=n_agents)
            mask = world.mask(nodes)
            bfs.act(
                nodes, goals, mask
            )  # fills the distance cache: time decisions, not BFS searches
            per_s = rate(lambda p=planner, n=nodes, g=goals, m=mask: p.act(n, g, m), seconds)
            bfs_per_s = rate(lambda n=nodes, g=goals, m=mask, b=bfs: b.act(n, g, m), seconds)
            rows.append(
                {
                    "world": world_name,
                    "planner": planner_name,
                    "n_agents": n_agents,
                    "decisions_per_s": per_s * n_agents,
                    "bfs_decisions_per_s": bfs_per_s * n_agents,
                }
            )
    return rows


def side_by_side(old: Callable[[], object], new: Callable[[], object], seconds: float, rounds: int = 5) -> dict:
    """Calls/s of ``old`` and ``new``, timed in alternating slices (so load hits both alike).

    Returns {old_wall, new_wall, old_cpu, new_cpu}: calls per wall and per CPU second, each the
    median over ``rounds`` slices of about ``seconds / rounds`` per path.
    """
    old(), new()
    rates: dict[str, list[float]] = {k: [] for k in ("old_wall", "new_wall", "old_cpu", "new_cpu")}
    for _ in range(rounds):
        for name, fn in (("old", old), ("new", new)):
            calls, wall, cpu = 0, time.perf_counter(), time.process_time()
            while calls < 3 or time.perf_counter() - wall < seconds / rounds:
                fn()
                calls += 1
            rates[f"{name}_wall"].append(calls / (time.perf_counter() - wall))
            rates[f"{name}_cpu"].append(calls / max(time.process_time() - cpu, 1e-9))
    return {k: float(np.median(v)) for k, v in rates.items()}


def swarm_row(world: str, planner: str, n_agents: int, timing: dict, equal: bool) -> dict:
    """One "planning at swarm scale" row: decisions/s of both paths and the speed-ups."""
    per = {k: v * n_agents for k, v in timing.items()}
    return {
        "world": world,
        "planner": planner,
        "n_agents": n_agents,
        **{f"{k}_decisions_per_s": v for k, v in per.items()},
        "speedup_wall": per["new_wall"] / per["old_wall"],
        "speedup_cpu": per["new_cpu"] / per["old_cpu"],
        "equal_actions": equal,
    }


def swarm_planning(seconds: float, n_agents: int = 1000) -> list[dict]:
    grid = grid_world(32, 32)
    lattice = HeadingLattice(16, 16, 4)
    successors = action_successors(
        *random_walks(lattice.world, 300, 40, seed=0), lattice.world.n_actions
    )
    cases = [
        ("32x32 grid (holonomic)", "greedy (eq. 5)", grid.n_states, grid.n_actions, grid.mask, {}),
        ("16x16x4 lattice (tank codes)", "lookahead 2", lattice.world.n_states, lattice.world.n_actions,
         lattice.world.mask, {"lookahead": 2, "successors": successors}),
        ("16x16x4 lattice (tank codes)", "lookahead 3 + memory 8 (shipped tank)", lattice.world.n_states,
         lattice.world.n_actions, lattice.world.mask, {"lookahead": 3, "revisit_memory": 8, "successors": successors}),
    ]
    rng = np.random.default_rng(0)
    rows = []
    for world_name, planner_name, n_states, n_actions, mask_of, options in cases:
        model = CognitiveMapLearner(n_states, n_actions, 512, seed=0)
        nodes = rng.integers(n_states, size=n_agents)
        goals = rng.integers(n_states, size=n_agents)
        mask = mask_of(nodes)
        old = Planner(model, utility_table=False, **options)
        new = Planner(model, **options)
        equal = all(bool((old.act(nodes, goals, mask) == new.act(nodes, goals, mask)).all()) for _ in range(3))
        timing = side_by_side(lambda: old.act(nodes, goals, mask), lambda: new.act(nodes, goals, mask), seconds)
        rows.append(swarm_row(world_name, planner_name, n_agents, timing, equal))
    return rows


def print_swarm(rows: list[dict]) -> None:
    print(f"\n{'world':<30} {'planner':<40} {'agents':>6} {'old/s wall':>11} {'new/s wall':>11} "
          f"{'x':>5} {'old/s cpu':>11} {'new/s cpu':>11} {'x':>5}  equal")
    for r in rows:
        print(f"{r['world']:<30} {r['planner']:<40} {r['n_agents']:>6} {r['old_wall_decisions_per_s']:>11,.0f} "
              f"{r['new_wall_decisions_per_s']:>11,.0f} {r['speedup_wall']:>5.1f} {r['old_cpu_decisions_per_s']:>11,.0f} "
              f"{r['new_cpu_decisions_per_s']:>11,.0f} {r['speedup_cpu']:>5.1f}  {r['equal_actions']}")


def early_stopping() -> dict:
    world = grid_world(8, 8)
    buffer = ReplayBuffer(10_000, seed=0)
    buffer.add(*random_walks(world, 200, 31, seed=0))
    config = TrainConfig(batch_size=32, n_minibatches=20_000, eval_every=100, patience=5, seed=0)
    model = config.new_model(world.n_states, world.n_actions)
    log = train(model, buffer, graph_evaluator(world, 200, 40, seed=1), config, progress=False)
    return {
        "wall_time_s": log.wall_time_s,
        "best_minibatch": log.best_minibatch,
        "minibatches_run": len(log.prediction_error),
        "stopped_early": log.stopped_early,
        "best_distance_hops": log.best_distance,
    }


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", type=Path, help="write the figures here as JSON")
    parser.add_argument(
        "--graphs", type=int, default=3, help="random 32-node graphs to average over"
    )
    parser.add_argument(
        "--threads",
        type=int,
        default=1,
        help="torch intra-op threads (1: no spin-waits on a shared CPU)",
    )
    parser.add_argument(
        "--seconds", type=float, default=1.0, help="timing per speed measurement (s)"
    )
    parser.add_argument(
        "--swarm-only", action="store_true", help="only the planning-at-swarm-scale rows (old vs new)"
    )
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    machine = {
        "platform": platform.platform(),
        "python": platform.python_version(),
        "torch": torch.__version__,
        "torch_threads": torch.get_num_threads(),
        "cpu": platform.processor() or platform.machine(),
    }
    if args.swarm_only:
        result = {"machine": machine, "swarm": swarm_planning(args.seconds)}
        print(f"machine: {machine}")
        print_swarm(result["swarm"])
        if args.json:
            args.json.write_text(json.dumps(result, indent=1))
        return result
    result = {
        "machine": machine,
        "quality": quality(args.graphs),
        "training": training_speed(args.seconds),
        "planning": planning_speed(args.seconds),
        "swarm": swarm_planning(args.seconds),
        "early_stopping": early_stopping(),
    }
    print_tables(result)
    if args.json:
        args.json.write_text(json.dumps(result, indent=1))
    return result


def print_tables(result: dict) -> None:
    print(f"machine: {result['machine']}")
    print(
        f"\n{'world':<30} {'planner':<48} {'success':>8} {'CML':>6} {'BFS':>6} {'ratio':>6}   paper"
    )
    for r in result["quality"]:
        paper = (
            f"{r['paper_success_rate']:.0%} {r['paper_cml_steps']:.2f}/{r['paper_bfs_steps']:.2f} = {r['paper_ratio']:.2f}"
            if r["paper_ratio"]
            else "-"
        )
        print(
            f"{r['world']:<30} {r['planner']:<48} {r['success_rate']:>8.1%} {r['cml_steps']:>6.2f} "
            f"{r['bfs_steps']:>6.2f} {r['path_length_ratio']:>6.3f}   {paper}"
        )
    print(f"\n{'training batch':>14} {'dim':>5} {'transitions/s':>14}")
    for r in result["training"]:
        print(f"{r['batch_size']:>14} {r['dim']:>5} {r['transitions_per_s']:>14,.0f}")
    print(
        f"\n{'world':<18} {'planner':<16} {'agents':>6} {'CML decisions/s':>16} {'BFS decisions/s':>16}"
    )
    for r in result["planning"]:
        print(
            f"{r['world']:<18} {r['planner']:<16} {r['n_agents']:>6} {r['decisions_per_s']:>16,.0f} "
            f"{r['bfs_decisions_per_s']:>16,.0f}"
        )
    print_swarm(result["swarm"])
    e = result["early_stopping"]
    print(
        f"\nearly stopping (8x8 grid, eval every 100): best at minibatch {e['best_minibatch']} "
        f"(distance {e['best_distance_hops']:.3f} hops), stopped after {e['minibatches_run']} "
        f"({'early' if e['stopped_early'] else 'cap'}), {e['wall_time_s']:.1f} s"
    )


if __name__ == "__main__":
    main()
