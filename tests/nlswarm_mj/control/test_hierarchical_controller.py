"""The hierarchical controller: one window map for every place (translation invariance), subgoals."""

from __future__ import annotations

import numpy as np

from nlswarm_mj.control.controller import PlannerOptions
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.control.hierarchical_controller import HierarchicalController

OFFSETS = np.array([(3.1, -1.4), (-2.6, 0.3), (0.2, 3.4), (-1.3, -2.4), (1.7, 1.1), (-0.4, 0.6)])
"""Relative goals (m) inside the window, in every direction."""


def controller(hcml) -> HierarchicalController:
    return HierarchicalController(hcml, Discretiser("holonomic", 20.0), "plain", PlannerOptions())


def test_the_same_relative_goal_gets_the_same_action_at_two_places(grid_hierarchy) -> None:
    c = controller(grid_hierarchy)
    a_place, b_place = np.array([-6.93, -7.12]), np.array([5.57, 2.88])  # same spot of two regions' centre cells
    for place in (a_place, b_place):
        assert np.isclose(((place + 10.0) / 0.5) % 5, (a_place + 10.0) / 0.5 % 5).all()
    states = np.zeros((len(OFFSETS), 4))
    states[:, :2] = a_place
    here = c.act(states, a_place + OFFSETS)
    states[:, :2] = b_place
    there = c.act(states, b_place + OFFSETS)
    assert here.tolist() == there.tolist()
    # and each is a move toward its goal (up, down, left, right: the sign of dy, dy, dx, dx)
    toward = {0: OFFSETS[:, 1] > 0, 1: OFFSETS[:, 1] < 0, 2: OFFSETS[:, 0] < 0, 3: OFFSETS[:, 0] > 0}
    assert all(toward[int(a)][i] for i, a in enumerate(here))


def test_a_far_target_gets_a_subgoal_in_the_next_region_toward_it(grid_hierarchy) -> None:
    c = controller(grid_hierarchy)
    states = np.array([[-8.6, -8.6, 0.0, 0.0], [8.6, 8.6, 0.0, 0.0], [-8.6, 0.4, 0.0, 0.0]])
    targets = np.array([[8.6, -8.4], [-8.0, 8.2], [7.9, 0.3]])
    centre, subgoal = c.subgoals(states, targets)
    cells_here = np.floor((states[:, :2] + 10.0) / 0.5) // 5
    cells_sub = np.floor((subgoal + 10.0) / 0.5) // 5
    assert (np.abs(cells_sub - cells_here).sum(axis=1) == 1).all()  # a 4-neighbour region
    assert (np.linalg.norm(subgoal - targets, axis=1) < np.linalg.norm(states[:, :2] - targets, axis=1) - 1.0).all()
    # a target within the window is the subgoal itself
    _, near = c.subgoals(states, states[:, :2] + 1.0)
    assert np.allclose(near, states[:, :2] + 1.0)
    assert np.allclose(centre, (cells_here * 5 + 2 + 0.5) * 0.5 - 10.0)
