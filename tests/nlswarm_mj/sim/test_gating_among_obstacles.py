"""Gated holonomic robots among obstacles reach their targets with the CML.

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

from nlswarm_mj.app import training
from nlswarm_mj.app.cli import OBSTACLE_LAYOUT
from nlswarm_mj.control.controller import CMLController, PlannerOptions
from nlswarm_mj.control.detour import Detour
from nlswarm_mj.sim.env import parallel_env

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


def test_detour_takes_gated_robots_around_a_wall_that_pins_greedy_planning(
    trained: training.Trained,
) -> None:
    # the same episode planned both ways: with the detour every robot ends in its target's cell,
    # without contact, and at least a cell closer than the paper's greedy plan leaves it
    greedy, _ = _wall_episode(_controller(trained, detour=False))
    detoured, contacts = _wall_episode(_controller(trained, detour=True))
    cell = trained.config.cell_size
    assert (detoured <= cell).all(), detoured
    assert (detoured + cell <= greedy).all(), (detoured, greedy)
    assert contacts == 0


@pytest.mark.slow
def test_gated_swarm_of_ten_reaches_targets_among_obstacles(trained: training.Trained) -> None:
    options = dataclasses.replace(trained.controller.options, detour=True)
    result = trained.evaluate(episodes=4, seed=1, n_agents=10, max_steps=400, gating=True,
                              obstacles=OBSTACLE_LAYOUT, options=options, world=GATE)
    # measured 100 % success, 0 % stuck, 0 contacts on these 4 episodes (10 episodes, seeds 1-3: 99-100 %)
    assert result.success_rate >= 0.95
    assert result.stuck_rate <= 0.05
    assert result.collisions <= 5


def test_detour_refuses_what_it_cannot_steer(trained: training.Trained) -> None:
    with pytest.raises(ValueError, match="min_run"):
        Detour(min_run=0)
    c = trained.controller
    with pytest.raises(ValueError, match="one goal state"):
        CMLController(c.model, c.coding, PlannerOptions(detour=True, goal="nearest"), c.planner_successors)


def _step(detour: Detour, utilities, mask, latent_distance: float = 5.0) -> np.ndarray:
    """One period of one robot 3 m from its target: the moves (up, down, left, right) the detour permits."""
    out = detour.restrict(np.array([0]), np.array([utilities], dtype=float), np.array([latent_distance]),
                          np.array([3.0]), np.array([[0.0, 3.0]]), np.array([mask], dtype=np.int8))
    return out[0, :4]


UP_BEST_LEFT_NEXT = [5.0, -5.0, 0.5, 0.0]
"""Eq. 5 utilities: up is best, left is the better sidestep."""


def test_detour_turns_toward_its_obstacle_when_the_way_ahead_closes() -> None:
    detour = Detour()
    assert _step(detour, UP_BEST_LEFT_NEXT, [0, 1, 1, 1, 1]).tolist() == [0, 0, 1, 0]  # hit: sidestep left
    # ahead (left) and away (down) gated, the obstacle's side (up) free: squeezed between two
    # robots it used to reverse, and reverse back at the other one, for ever
    assert _step(detour, UP_BEST_LEFT_NEXT, [1, 0, 0, 1, 1]).tolist() == [1, 0, 0, 0]


def test_a_repeated_hit_follows_the_obstacle_instead_of_leaving_where_it_seems_gone() -> None:
    detour, free, gated = Detour(min_run=1), [1, 1, 1, 1, 1], [0, 1, 1, 1, 1]

    def after_hit() -> list[list[int]]:
        return [_step(detour, UP_BEST_LEFT_NEXT, m).tolist() for m in (gated, free, free, free)]

    # sidestep left, turn up round the obstacle, a run, the obstacle's side (right) free: lost,
    # eq. 5 decides again (all moves)
    assert after_hit() == [[0, 0, 1, 0], [1, 0, 0, 0], [1, 0, 0, 0], [1, 1, 1, 1]]
    # eq. 5 leads back to the same obstacle, no closer in latent space: this time it goes round it
    assert after_hit() == [[0, 0, 1, 0], [1, 0, 0, 0], [1, 0, 0, 0], [0, 0, 0, 1]]
