"""Why an RL policy's robots miss their targets (BENCHMARKS.md, "Tuning the RL bicycle and tank").

    PYTHONPATH=. .venv/bin/python bench/bench_rl_diagnose.py CHECKPOINT [CHECKPOINT ...] --seeds 90-94 --episodes 2

Runs ``nlswarm evaluate``'s episodes (same targets from the same seeds, 400 periods, gating off)
with each policy twice, with the settle rule (the shipped controller) and without it (the bare
network, as trained), and sorts every robot into what happened to it:

- ``arrived``: within the success radius (0.5 m) at the end;
- ``left again``: was within 0.5 m at some period but ended outside (it drove on: orbiting or
  overshooting; a bicycle's tightest circle is 2 · L / tan 30° = 1.21 m across, wider than the
  success disc, so one that does not stop cannot hover there);
- ``never close``: never within 0.5 m (with its closest distance).

Also reported: in how many periods ``stop`` was applied within 0.5 m, the probability the network
gives ``stop`` there (its sampled policy, as in training; the controller takes the most likely
action), and, for robots that left again,
the spread of their distance over the last 50 periods (an orbit keeps a steady spread).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from nlswarm_mj.agents import SPECS  # noqa: E402
from nlswarm_mj.app.evaluation import random_targets, stack_masks  # noqa: E402
from nlswarm_mj.app.rl_checkpoint import load_rl  # noqa: E402
from nlswarm_mj.app.seeds import parse_seeds  # noqa: E402
from nlswarm_mj.control.rl_policy import RLController, RLOptions  # noqa: E402
from nlswarm_mj.sim.env import parallel_env  # noqa: E402

SUCCESS = 0.5


def episodes(controller: RLController, sim: str, seed: int, count: int, steps: int = 400) -> list[dict]:
    """Per robot of ``count`` episodes from ``seed`` (evaluate's episodes): its distance trace and stop choices."""
    env = parallel_env(agent_types=controller.agent_type, backend=sim, n_agents=10, gating=False,
                       max_cycles=steps, arena_size=controller.arena_size)
    rng = np.random.default_rng(seed)
    stop = len(SPECS[controller.agent_type].actions) - 1
    robots = []
    try:
        for _ in range(count):
            obs, infos = env.reset(seed=int(rng.integers(2**31)))
            targets = random_targets(rng, env.config.n_agents, env.config.arena_size)
            env.set_targets(targets)
            controller.reset()
            states = np.stack(list(obs.values())).astype(np.float64)
            trace = [np.linalg.norm(states[:, :2] - targets, axis=1)]
            stops_near = np.zeros(len(states), dtype=np.int64)
            p_stop = [[] for _ in range(len(states))]
            for _ in range(steps):
                actions = controller.act(states, targets, stack_masks(infos, env.possible_agents))
                near = trace[-1] <= SUCCESS
                stops_near += (actions == stop) & near
                if near.any():
                    logits = controller.logits(states[near], targets[near])
                    probs = np.exp(logits - logits.max(axis=1, keepdims=True))
                    for i, q in zip(np.flatnonzero(near), probs[:, stop] / probs.sum(axis=1)):
                        p_stop[i].append(float(q))
                obs, _, term, trunc, infos = env.step(dict(zip(env.possible_agents, actions.tolist())))
                states = np.stack(list(obs.values())).astype(np.float64)
                trace.append(np.linalg.norm(states[:, :2] - targets, axis=1))
                if any(term.values()) or any(trunc.values()):
                    break
            d = np.stack(trace)
            for i in range(d.shape[1]):
                robots.append({"trace": d[:, i], "stops_near": int(stops_near[i]), "p_stop": p_stop[i]})
    finally:
        env.close()
    return robots


def classify(robots: list[dict]) -> dict:
    final = np.array([r["trace"][-1] for r in robots])
    closest = np.array([r["trace"].min() for r in robots])
    arrived = final <= SUCCESS
    left = ~arrived & (closest <= SUCCESS)
    never = ~arrived & ~left
    spread = [float(np.ptp(r["trace"][-50:])) for r, k in zip(robots, left) if k]
    tail_mean = [float(np.mean(r["trace"][-50:])) for r, k in zip(robots, left) if k]
    return {
        "robots": len(robots), "arrived": int(arrived.sum()), "left_again": int(left.sum()),
        "never_close": int(never.sum()),
        "never_close_closest_m": sorted(round(float(c), 2) for c in closest[never]),
        "left_again_last50_spread_m": float(np.median(spread)) if spread else None,
        "left_again_last50_mean_distance_m": float(np.median(tail_mean)) if tail_mean else None,
        "stop_applied_within_0.5m_periods": int(sum(r["stops_near"] for r in robots)),
        "network_p_stop_within_0.5m_median": float(np.median([q for r in robots for q in r["p_stop"]] or [np.nan])),
        "network_p_stop_first_period_within_0.5m_median": float(np.median([r["p_stop"][0] for r in robots if r["p_stop"]]
                                                                           or [np.nan])),
        "mean_final_distance_m": float(final.mean()),
    }


def main() -> None:
    import torch

    torch.set_num_threads(1)
    p = argparse.ArgumentParser()
    p.add_argument("checkpoints", nargs="+")
    p.add_argument("--seeds", default="90-94")
    p.add_argument("--episodes", type=int, default=2)
    p.add_argument("--sim", default="kinematic")
    p.add_argument("--json", type=Path)
    args = p.parse_args()
    out = {}
    for path in args.checkpoints:
        policy = load_rl(path).controller
        for label, settle in (("settle 0.25 m (shipped)", RLOptions().settle), ("bare network", None)):
            controller = RLController(policy.agent_type, policy.weights(), policy.arena_size,
                                      replace(RLOptions(), settle=settle))
            robots = [r for s in parse_seeds([args.seeds]) for r in episodes(controller, args.sim, s, args.episodes)]
            row = classify(robots)
            out[f"{path} | {label}"] = row
            print(f"{path} | {label}: {json.dumps(row)}", flush=True)
    if args.json:
        args.json.write_text(json.dumps({"seeds": args.seeds, "episodes": args.episodes, "sim": args.sim,
                                         "rows": out}, indent=1))


if __name__ == "__main__":
    main()
