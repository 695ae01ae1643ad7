"""The edge planner's prefix-tree lookahead scores every code as the per-sequence cumulative sum does, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from cml.edge.model import EdgeCML
from cml.edge.planner import EdgePlanner


def _per_sequence(planner: EdgePlanner, s: np.ndarray, goal_states: np.ndarray) -> np.ndarray:
    """The lookahead as it was: every sequence's float32 cumulative sum, max over prefixes, members, sequences."""
    if goal_states.ndim == 3:
        r = goal_states - s[:, None, :]
        u, offset = r @ planner.model.W_v, (r * r).sum(axis=2)[:, :, None]
    else:  # one member: the (B, dim) product, as the planner takes it
        u, offset = ((goal_states - s) @ planner.model.W_v)[:, None, :], np.float32(0)
    prefix = np.cumsum(u[:, :, planner._seq], axis=3)  # (B, G, n_seq, k), float32 additions in order
    closeness = (2 * prefix - planner._prefix_norm2 - offset[..., None]).max(axis=(1, 3))
    best = np.full((len(s), planner.model.n_actions), -np.inf, dtype=np.float32)
    for code in np.unique(planner._seq[:, 0]):
        best[:, code] = closeness[:, planner._seq[:, 0] == code].max(axis=1)
    return best


@pytest.mark.parametrize("lookahead", [1, 2, 3])
@pytest.mark.parametrize("goal_set", [False, True])
def test_tree_scores_equal_the_per_sequence_sums(lookahead: int, goal_set: bool) -> None:
    rng = np.random.default_rng(lookahead)
    n_states, n_actions, dim = 40, 6, 32
    model = EdgeCML(rng.normal(0, 0.1, (dim, n_states)).astype(np.float32),
                    rng.normal(0, 1, (dim, n_actions)).astype(np.float32))
    successors = rng.random((n_actions, n_actions)) < 0.6
    successors[:, 0] = True  # every code has a successor
    planner = EdgePlanner(model, lookahead=lookahead, successors=successors)
    nodes = rng.integers(0, n_states, 7)
    goal_nodes = rng.integers(0, n_states, (7, 4)) if goal_set else rng.integers(0, n_states, 7)
    goal_states = model.W_q[:, goal_nodes].T.copy() if not goal_set else np.moveaxis(model.W_q[:, goal_nodes], 0, -1).copy()
    got = planner._scores(nodes, goal_states)
    want = _per_sequence(planner, model.embed(nodes), goal_states)
    if lookahead == 1 and not goal_set:
        want = (goal_states - model.embed(nodes)) @ model.W_v  # eq. 5
    np.testing.assert_array_equal(got, want)


def _small_moves_planner(rng: np.random.Generator) -> tuple[EdgeCML, np.ndarray, EdgePlanner]:
    """A 3-step planner whose moves are small beside the distances between nodes (40 nodes, 6 codes)."""
    n_states, n_actions, dim = 40, 6, 32
    model = EdgeCML(rng.normal(0, 1.0, (dim, n_states)).astype(np.float32),
                    rng.normal(0, 0.3, (dim, n_actions)).astype(np.float32))
    successors = rng.random((n_actions, n_actions)) < 0.6
    successors[:, 0] = True
    return model, successors, EdgePlanner(model, lookahead=3, successors=successors)


@pytest.mark.parametrize("goal_set", [False, True])
def test_tree_scores_equal_the_per_sequence_sums_where_the_last_step_decides(goal_set: bool) -> None:
    """Small moves toward far goals: the best prefix is often a whole 3-code sequence, so a wrong sum or parent
    at the deepest level changes the scores (with unit moves the first code alone wins almost everywhere)."""
    rng = np.random.default_rng(11)
    model, successors, planner = _small_moves_planner(rng)
    n_states = model.n_states
    nodes = rng.integers(0, n_states, 9)
    goal_nodes = rng.integers(0, n_states, (9, 4)) if goal_set else rng.integers(0, n_states, 9)
    goal_states = np.moveaxis(model.W_q[:, goal_nodes], 0, -1).copy()
    want = _per_sequence(planner, model.embed(nodes), goal_states)
    np.testing.assert_array_equal(planner._scores(nodes, goal_states), want)
    shorter = EdgePlanner(model, lookahead=2, successors=successors)  # the same sequences' prefixes, one code less
    assert (_per_sequence(shorter, model.embed(nodes), goal_states) != want).any()  # the third code matters here


def test_kept_scores_equal_the_whole_batch_imagined() -> None:
    """A (node, goal set) scored before in the episode comes from the planner's memo: every call still equals the
    whole batch imagined at once and the per-sequence sums, for nodes met with other goal sets and batches of
    kept and new rows mixed; a reset forgets them."""
    rng = np.random.default_rng(5)
    model, successors, planner = _small_moves_planner(rng)
    n_states = model.n_states
    pool_nodes = rng.integers(0, 6, 10)  # few nodes: each met with several goal sets
    pool_goals = np.moveaxis(model.W_q[:, rng.integers(0, n_states, (10, 4))], 0, -1).copy()
    imagined = []
    planner._imagine = lambda nodes, goals, states=None, run=planner._imagine: imagined.append(len(nodes)) or run(
        nodes, goals, states)
    for _ in range(60):
        pick = rng.integers(0, 10, rng.integers(1, 4))
        nodes, goals = pool_nodes[pick], pool_goals[pick]
        got = planner._scores(nodes, goals)
        np.testing.assert_array_equal(got, _per_sequence(planner, model.embed(nodes), goals))
    assert sum(imagined) <= 10 + 3  # each pair imagined about once
    planner.reset()
    planner._scores(pool_nodes[:1], pool_goals[:1])
    assert imagined[-1] == 1  # forgotten: imagined again
