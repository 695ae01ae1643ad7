"""Gated holonomic robots among obstacles reach their targets with the CML (issue 6, third bullet).

The source paper's gated agents "sometimes got stuck": the CML's best move is vetoed by the lidar
and its next-best moves flip sideways for ever. These tests drive the shipped kinematic holonomic
CML with detours (``PlannerOptions.detour``) and a wider gate (60° cone, 0.35 m clearance; the
default 45° cone of 8 rays leaves gaps in which box corners and robots slip through).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from nlswarm_mj import training
from nlswarm_mj.cli import OBSTACLE_LAYOUT
from nlswarm_mj.controller import CMLController, PlannerOptions
from nlswarm_mj.detour import Detour
from nlswarm_mj.env import parallel_env

GATE = {"gate_cone": np.radians(60.0), "clearance": 0.35}
"""The gate the detouring controller is measured with (bench/results/gating.md)."""


@pytest.fixture(scope="module")
def trained() -> training.Trained:
    torch.set_num_threads(1)
    return training.load_default("holonomic", "kinematic")


def _controller(trained: training.Trained, detour: bool) -> CMLController:
    c = trained.controller
    return CMLController(c.model, c.coding, dataclasses.replace(c.options, detour=detour), c.planner_successors)


def _wall_episode(controller: CMLController) -> tuple[np.ndarray, int]:
    """Two robots either side of a 2.4 m wall, each with its target behind it: final distances, contacts."""
    env = parallel_env(agent_types="holonomic", backend="kinematic", n_agents=2, obstacles=((0.0, 0.0, 1.2, 0.3),),
                       gating=True, max_cycles=300, **GATE)
    obs, infos = env.reset(seed=0, options={"poses": np.array([[0.1, -2.0, 0.3], [-0.1, 2.0, -0.5]])})
    targets = np.array([[0.0, 2.5], [0.0, -2.5]])
    env.set_targets(targets)
    controller.reset()
    states, contacts = np.stack(list(obs.values())), 0
    for _ in range(300):
        masks = np.stack([infos[a]["action_mask"] for a in env.possible_agents])
        actions = controller.act(states, targets, masks)
        obs, _, _, _, infos = env.step(dict(zip(env.possible_agents, actions.tolist())))
        states = np.stack(list(obs.values()))
        contacts += sum(int(i["collisions"]) for i in infos.values())
    env.close()
    return np.hypot(*(states[:, :2] - targets).T), contacts


def test_detour_takes_gated_robots_around_a_wall(trained: training.Trained) -> None:
    greedy, _ = _wall_episode(_controller(trained, detour=False))
    assert (greedy > 1.0).all()  # the paper's failure: pinned in front of the wall
    detoured, contacts = _wall_episode(_controller(trained, detour=True))
    assert (detoured <= trained.config.cell_size).all()
    assert contacts == 0


def test_gated_swarm_of_ten_reaches_targets_among_obstacles(trained: training.Trained) -> None:
    options = dataclasses.replace(trained.controller.options, detour=True)
    result = trained.evaluate(episodes=4, seed=1, n_agents=10, max_steps=400, gating=True,
                              obstacles=OBSTACLE_LAYOUT, options=options, world=GATE)
    # measured 97.5 % success, 2.5 % stuck, 0 contacts on these 4 episodes (10 episodes, seeds 1-3: 97-99 %)
    assert result.success_rate >= 0.9
    assert result.stuck_rate <= 0.1
    assert result.collisions <= 5


def test_detour_refuses_what_it_cannot_steer(trained: training.Trained) -> None:
    with pytest.raises(ValueError, match="min_run"):
        Detour(min_run=0)
    c = trained.controller
    with pytest.raises(ValueError, match="one goal state"):
        CMLController(c.model, c.coding, PlannerOptions(detour=True, goal="nearest"), c.planner_successors)
