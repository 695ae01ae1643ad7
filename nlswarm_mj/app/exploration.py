"""Random exploration for CML training: many robots act at once, all into one replay buffer.

As in the source paper, gating is off and actions are random. One difference, and why: a control
period (0.1 s) moves a robot a fraction of a cell, so most periods end in the node they began in,
and a self-transition teaches eq. 3 that the action does nothing. Each robot therefore *holds* a
random motion action until its node changes, and records one transition
(node where the hold began, action, node reached): an edge of the graph the CML is to learn.
A hold that reaches no new node within ``max_hold`` periods (a robot pressed against a wall or a
neighbour) is dropped and a new action drawn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from tqdm.auto import tqdm

from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.agents import SPECS
from nlswarm_mj.sim.env import SwarmParallelEnv
from nlswarm_mj.control.node_hold import NodeHold


@dataclass
class Transitions:
    """Edges seen during exploration, in env-action terms."""

    nodes: NDArray[np.int64]
    actions: NDArray[np.int64]
    next_nodes: NDArray[np.int64]
    control_steps: int
    """Control periods simulated to collect them."""

    def __len__(self) -> int:
        return len(self.nodes)


def explore(
    env: SwarmParallelEnv,
    coding: ActionCoding,
    n_transitions: int,
    *,
    seed: int,
    episode_steps: int = 300,
    max_hold: int = 30,
    progress: bool = False,
    align: bool = False,
) -> Transitions:
    """Collect at least ``n_transitions`` edges with random held actions (gating ignored).

    Args:
        env: a parallel env whose robots are all of ``coding``'s agent type.
        coding: gives the discretiser and the number of motion actions.
        n_transitions: edges to collect.
        seed: seeds the action choices and every episode's reset.
        episode_steps: control periods before the swarm is reset to fresh random poses.
        max_hold: periods a hold may last without reaching a new node.
        progress: show a progress bar.
        align: robots that turn in place (tank) explore with the controller's aligned primitives
            (``nlswarm_mj.control.node_hold``): a turn is held on to the next bin centre and a drive starts
            from a bin centre, so the edges learned are the ones an aligned controller will meet.

    Raises:
        ValueError: the env has robots of another type than the coding's.
    """
    agent_type = coding.discretiser.agent_type
    if set(env.config.agent_types) != {agent_type}:
        raise ValueError(f"exploration for {agent_type} needs a swarm of {agent_type} robots only, "
                         f"got {sorted(set(env.config.agent_types))}")
    rng = np.random.default_rng(seed)
    disc = coding.discretiser
    n = env.config.n_agents
    names = SPECS[agent_type].actions
    rotations = tuple(i for i, a in enumerate(names) if a.startswith("rotate"))
    hold = None
    if align and rotations:
        hold = NodeHold(disc.n_headings, rotations, align=True, max_hold=max_hold,
                        drives=(names.index("forward"), names.index("backward")))
    no_target = np.zeros((n, 2))
    found: list[NDArray[np.int64]] = []
    total, steps = 0, 0
    bar = tqdm(total=n_transitions, desc=f"explore {agent_type}", disable=not progress, unit="edge")
    while total < n_transitions:
        obs, _ = env.reset(seed=int(rng.integers(2**31)))
        node = disc.nodes(np.stack(list(obs.values())))
        start, held = node.copy(), np.zeros(n, dtype=np.int64)
        action = rng.integers(coding.n_motion, size=n)
        if hold is not None:
            hold.reset()
            states = np.stack(list(obs.values())).astype(np.float64)
            hold.due(node, states, no_target, None)
            intent, action = action, hold.record(np.arange(n), node, action, no_target, states)
        for _ in range(episode_steps):
            obs, _, terminated, truncated, _ = env.step(dict(zip(env.agents, action.tolist())))
            steps += 1
            if any(terminated.values()):
                break
            node = disc.nodes(np.stack(list(obs.values())))
            if hold is not None:
                states = np.stack(list(obs.values())).astype(np.float64)
                due = hold.due(node, states, no_target, None)
                moved = node != start
                if moved.any():
                    found.append(np.stack([start[moved], intent[moved], node[moved]], axis=1))
                    total += int(moved.sum())
                    bar.update(int(moved.sum()))
                start[moved] = node[moved]
                rows = np.flatnonzero(due)
                intent[rows] = rng.integers(coding.n_motion, size=len(rows))
                hold.record(rows, node[rows], intent[rows], no_target[rows], states[rows])
                action = hold.held()
                if total >= n_transitions or any(truncated.values()):
                    break
                continue
            held += 1
            moved = node != start
            if moved.any():
                found.append(np.stack([start[moved], action[moved], node[moved]], axis=1))
                total += int(moved.sum())
                bar.update(int(moved.sum()))
            redraw = moved | (held >= max_hold)
            action[redraw] = rng.integers(coding.n_motion, size=int(redraw.sum()))
            start[redraw], held[redraw] = node[redraw], 0
            if total >= n_transitions or any(truncated.values()):
                break
    bar.close()
    edges = np.concatenate(found)[:n_transitions]
    return Transitions(edges[:, 0], edges[:, 1], edges[:, 2], steps)
