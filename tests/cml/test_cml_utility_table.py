"""The utility-table fast path of cml.Planner decides exactly as the float32 reference computation.

The reference is ``CognitiveMapLearner.act`` (greedy) and ``Planner(..., utility_table=False)``
(the computation the planner used before the table, for lookahead and revisit memory). Models,
nodes, goals and masks are random; some models are built to tie (duplicate action columns, goal =
node) or to nearly tie (two action columns 1e-7 apart), where only the rounding of float32
decides and the table must hand the agent to the reference.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from cml.model import CognitiveMapLearner
from cml.planner import Planner
from cml.train import TrainConfig, random_walks, train
from cml.graphs import grid_world
from cml.replay import ReplayBuffer
from cml.utility_table import UtilityTable, certain_winners


def random_case(seed: int, n_states: int = 300, n_actions: int = 6, dim: int = 64, agents: int = 500,
                tie: str | None = None):
    """A random model (optionally with tied or nearly tied action columns), nodes, goals and a mask."""
    rng = np.random.default_rng(seed)
    model = CognitiveMapLearner(n_states, n_actions, dim, seed=seed)
    if tie == "exact":
        model.W_v[:, 1] = model.W_v[:, 0]
    elif tie == "near":
        model.W_v[:, 1] = model.W_v[:, 0] + 1e-7 * torch.randn(dim, generator=torch.Generator().manual_seed(seed))
    nodes = rng.integers(n_states, size=agents)
    goals = rng.integers(n_states, size=agents)
    goals[: agents // 10] = nodes[: agents // 10]  # goal = node: every utility 0, all tied
    mask = (rng.random((agents, n_actions)) < 0.7).astype(np.int8)
    mask[np.arange(agents), rng.integers(n_actions, size=agents)] = 1
    return model, nodes, goals, mask


@pytest.mark.parametrize("tie", [None, "exact", "near"])
@pytest.mark.parametrize("seed", range(4))
def test_greedy_table_equals_model_act(seed, tie):
    model, nodes, goals, mask = random_case(seed, tie=tie)
    planner = Planner(model)
    assert planner._table_applies(goals, None)
    np.testing.assert_array_equal(planner.act(nodes, goals, mask), model.act(nodes, goals, mask))
    np.testing.assert_array_equal(planner.act(nodes, goals), model.act(nodes, goals))


@pytest.mark.parametrize("tie", [None, "exact", "near"])
@pytest.mark.parametrize("lookahead", [2, 3])
def test_lookahead_table_equals_reference(lookahead, tie):
    model, nodes, goals, mask = random_case(10 + lookahead, n_actions=5, tie=tie)
    follows = np.random.default_rng(lookahead).random((5, 5)) < 0.6
    follows[3] = False  # action 3 starts no sequence: −inf, as in the reference
    fast = Planner(model, lookahead=lookahead, successors=follows)
    reference = Planner(model, lookahead=lookahead, successors=follows, utility_table=False)
    np.testing.assert_array_equal(fast.act(nodes, goals, mask), reference.act(nodes, goals, mask))


def test_revisit_memory_table_equals_reference_over_steps():
    model, nodes, goals, mask = random_case(3, agents=200)
    fast, reference = Planner(model, revisit_memory=4), Planner(model, revisit_memory=4, utility_table=False)
    rng = np.random.default_rng(0)
    for _ in range(12):  # revisit the same few nodes so the memory restricts the mask
        here = rng.integers(5, size=200)
        a, b = fast.act(here, goals, mask), reference.act(here, goals, mask)
        np.testing.assert_array_equal(a, b)


def test_one_agent_and_single_fallback_row_match():
    """B = 1 and a batch with exactly one uncertain row keep the reference's kernel (gemv vs gemm)."""
    model, nodes, goals, mask = random_case(5, tie="near", agents=40)
    planner = Planner(model)
    for i in range(40):
        assert planner.act(nodes[i : i + 1], goals[i : i + 1], mask[i : i + 1])[0] == model.act(
            nodes[i : i + 1], goals[i : i + 1], mask[i : i + 1])[0]
    goals2 = goals.copy()
    goals2[1:] = (nodes[1:] + 7) % model.n_states
    model.W_v[:, 1] = model.W_v[:, 0] + 3.0 * torch.arange(model.dim) / model.dim  # ties only at goal = node
    np.testing.assert_array_equal(planner.act(nodes, goals2, mask), model.act(nodes, goals2, mask))


def test_near_ties_go_to_the_reference_and_far_ones_do_not():
    model, nodes, goals, mask = random_case(7, tie="exact")
    table = UtilityTable(model)
    scores, bound = table.scores(nodes, goals, None)
    _, certain = certain_winners(scores, bound, mask != 0)
    reached_goal = goals == nodes
    assert not certain[reached_goal].any()  # every utility 0: a tie, the reference decides
    assert certain[~reached_goal].mean() > 0.5  # most others certain, or the table would not pay
    # the bound covers the reference's actual float32 error
    ref = model.utilities(nodes, goals).numpy().astype(np.float64).T
    assert (np.abs(ref - scores) <= bound[None, :]).all()


def test_errors_are_the_reference_errors():
    model, nodes, goals, mask = random_case(1)
    planner = Planner(model)
    blocked = mask.copy()
    blocked[[3, 8]] = 0
    with pytest.raises(ValueError, match=r"agents \[3, 8\] have no permitted action"):
        planner.act(nodes, goals, blocked)
    with pytest.raises(ValueError, match="goal nodes for"):
        planner.act(nodes, goals[:-1], mask)
    with pytest.raises(ValueError, match="node indices must be in"):
        planner.act(nodes, goals + model.n_states, mask)


def test_table_follows_a_training_update():
    """After update() (in place) and load_state_dict() (new tensors) the planner uses the new weights."""
    world = grid_world(6, 6)
    model = CognitiveMapLearner(world.n_states, world.n_actions, 64, seed=0)
    rng = np.random.default_rng(0)
    nodes, goals = rng.integers(36, size=300), rng.integers(36, size=300)
    planner = Planner(model)
    before = planner.act(nodes, goals)
    builds = planner._table.cache.builds
    buffer = ReplayBuffer(10_000, seed=0)
    buffer.add(*random_walks(world, 50, 30, seed=0))
    config = TrainConfig(batch_size=32, n_minibatches=300, eval_every=300, patience=0, dim=64)
    train(model, buffer, lambda m: {"mean_final_distance": 0.0}, config, progress=False)
    after = planner.act(nodes, goals)
    assert planner._table.cache.builds == builds + 1
    assert (after != before).any()  # training changed decisions: a stale table would repeat them
    np.testing.assert_array_equal(after, model.act(nodes, goals))
    fresh = CognitiveMapLearner(world.n_states, world.n_actions, 64, seed=0)
    model.load_state_dict(fresh.state_dict())
    np.testing.assert_array_equal(planner.act(nodes, goals), before)
