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
