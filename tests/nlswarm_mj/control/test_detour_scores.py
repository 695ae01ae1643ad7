"""The holonomic detour's eq. 5 utilities, left on the decision for the greedy planner, decide as the planner's own."""

from __future__ import annotations

import numpy as np

from cml.edge.model import EdgeCML
from cml.edge.planner import EdgePlanner
from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.control.controller import CMLController, PlannerOptions
from nlswarm_mj.control.detour import DetourPiece
from nlswarm_mj.control.discretise import Discretiser


def test_reused_utilities_take_the_actions_the_planner_computes_itself() -> None:
    d = Discretiser("holonomic", 10.0, 0.5)
    rng = np.random.default_rng(3)
    model = EdgeCML(rng.normal(0, 0.1, (32, d.n_nodes)), rng.normal(0, 1, (32, 4)))
    options = PlannerOptions(readout="interpolated", arrive_radius=0.25, unstick=10, detour=True)
    reused, computed = (CMLController(model, ActionCoding("plain", d), options, planner=EdgePlanner) for _ in range(2))
    (piece,) = [p for p in computed.pieces if isinstance(p, DetourPiece)]
    assert piece.planner_scores
    piece.planner_scores = False
    states, targets = rng.uniform(-4.5, 4.5, (10, 4)), rng.uniform(-4.5, 4.5, (10, 2))
    for _ in range(40):
        masks = (rng.random((10, 5)) < 0.6).astype(np.int8)
        actions = reused.act(states, targets, masks)
        np.testing.assert_array_equal(actions, computed.act(states, targets, masks))
        states[:, :2] += 0.1 * rng.normal(size=(10, 2))
