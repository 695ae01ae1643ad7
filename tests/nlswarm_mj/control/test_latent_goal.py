"""LatentGoal's fast gathers give bitwise the s and s* of the column gather W_q[:, nodes] it replaced."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from cml import CognitiveMapLearner
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.control.latent_goal import GOALS, READOUTS, LatentGoal


class ColumnGather(LatentGoal):
    """The reference: W_q's columns gathered by advanced indexing, as before."""

    def _embeddings(self, nodes):
        return self.model.W_q[:, torch.as_tensor(nodes.reshape(-1))].T.reshape(*nodes.shape, -1)


@pytest.mark.parametrize("agent_type", ["holonomic", "tank"])
@pytest.mark.parametrize("readout", READOUTS)
@pytest.mark.parametrize("goal", GOALS)
def test_states_and_goals_equal_the_column_gather_bitwise(agent_type, readout, goal):
    d = Discretiser(agent_type, 10.0, 0.5, n_headings=4)
    model = CognitiveMapLearner(d.n_nodes, 16, 64, seed=1)
    rng = np.random.default_rng(0)
    states = np.zeros((300, 5 if agent_type == "tank" else 4))
    states[:, :2] = rng.uniform(-5, 5, (300, 2))
    if agent_type == "tank":
        states[:, 2] = rng.uniform(-np.pi, np.pi, 300)
    targets = rng.uniform(-4.5, 4.5, (300, 2))
    fast, reference = LatentGoal(model, d, goal, readout), ColumnGather(model, d, goal, readout)
    assert torch.equal(fast.latent_states(states), reference.latent_states(states))
    assert torch.equal(fast.goal_states(states, targets), reference.goal_states(states, targets))


@pytest.mark.parametrize("goal", ["cell", "nearest"])
def test_goal_states_kept_for_read_only_matrices_equal_fresh_ones_and_follow_the_targets(goal):
    from cml.edge.model import EdgeCML

    d = Discretiser("tank", 10.0, 0.5, n_headings=4)
    torch_model = CognitiveMapLearner(d.n_nodes, 16, 64, seed=1)
    edge = EdgeCML(torch_model.W_q.numpy(), torch_model.W_v.numpy())
    rng = np.random.default_rng(0)
    states, targets = np.zeros((5, 3)), rng.uniform(-4.5, 4.5, (5, 2))
    kept, fresh = LatentGoal(edge, d, goal, "interpolated"), LatentGoal(edge, d, goal, "interpolated")
    first = kept.goal_states(states, targets)
    assert kept.goal_states(states, targets.copy()) is first  # the same targets: the same s*, not recomputed
    with pytest.raises(ValueError, match="read-only"):
        first[0] = 0.0  # handed out again, so nobody may write it
    moved = targets.copy()
    moved[2] += 0.01
    for t in (moved, targets[:3]):
        fresh._kept = None
        np.testing.assert_array_equal(kept.goal_states(states[: len(t)], t), fresh.goal_states(states[: len(t)], t))
    torch_goal = LatentGoal(torch_model, d, goal, "interpolated")  # torch weights learn: computed every call
    assert torch_goal.goal_states(states, targets) is not torch_goal.goal_states(states, targets)
    np.testing.assert_array_equal(torch_goal.goal_states(states, targets).numpy(), first)
