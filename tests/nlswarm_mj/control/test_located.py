"""Located: the per-period discretisation the pieces share equals the discretiser's, row by row."""

import numpy as np
import pytest

from nlswarm_mj.control.arrays import one_of
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.control.located import Located


@pytest.mark.parametrize("agent_type,kw", [("holonomic", {}), ("tank", {"n_headings": 4}),
                                           ("bicycle", {"n_headings": 8, "n_steer": 3})])
def test_every_figure_is_the_discretisers_for_each_row_and_for_a_subset(agent_type, kw) -> None:
    d = Discretiser(agent_type, 10.0, 0.5, **kw)
    rng = np.random.default_rng(0)
    states = np.column_stack([rng.uniform(-6, 6, (12, 2)), rng.uniform(-4, 4, 12), rng.uniform(-0.6, 0.6, 12)])
    targets = rng.uniform(-6, 6, (12, 2))
    where = Located(d, states, targets)
    per_cell = d.n_headings * d.n_steer
    padded = np.column_stack([targets, np.zeros((12, 2))])
    np.testing.assert_array_equal(where.nodes, d.nodes(states))
    np.testing.assert_array_equal(where.cells, d.nodes(np.column_stack([states[:, :2], np.zeros((12, 2))])) // per_cell)
    np.testing.assert_array_equal(where.target_cells, d.nodes(padded) // per_cell)
    for got, want in zip(where.soft, d.soft_nodes(states)):
        np.testing.assert_array_equal(got, want)
    nodes, weights = d.soft_nodes(padded)
    np.testing.assert_array_equal(where.target_soft[0], nodes // per_cell)
    np.testing.assert_array_equal(where.target_soft[1], weights)
    rows = np.array([7, 2, 11])
    part, alone = where.take(rows), Located(d, states[rows], targets[rows])
    for name in ("nodes", "cells", "target_cells"):
        np.testing.assert_array_equal(getattr(part, name), getattr(alone, name))


def test_rows_without_a_target_are_left_out_only_when_asked() -> None:
    d = Discretiser("tank", 10.0, 0.5, n_headings=4)
    states, targets = np.zeros((2, 3)), np.array([[1.0, 1.0], [np.nan, np.nan]])
    assert Located(d, states, targets, partial_targets=True).target_cells.tolist() == [d.position_cells([1.0, 1.0])[0], -1]
    with pytest.raises(ValueError, match="finite"):
        Located(d, states, targets).target_cells


def test_one_of_is_isin() -> None:
    a = np.array([0, 1, 2, 3, 4, 1, 3])
    np.testing.assert_array_equal(one_of(a, (1, 3)), np.isin(a, (1, 3)))
    np.testing.assert_array_equal(one_of(a, np.array([], dtype=np.int64)), np.isin(a, []))


def test_taking_every_row_in_order_is_the_batch_itself_and_distances_are_per_row() -> None:
    d = Discretiser("holonomic", 10.0, 0.5)
    states = np.array([[0.0, 0.0, 0, 0], [1.0, 1.0, 0, 0], [2.0, 0.0, 0, 0]])
    targets = np.array([[3.0, 4.0], [np.nan, np.nan], [2.0, 1.0]])
    where = Located(d, states, targets, partial_targets=True)
    assert where.take(np.arange(3)) is where
    np.testing.assert_array_equal(where.distances, [5.0, np.nan, 1.0])
    np.testing.assert_array_equal(where.take(np.array([2, 0])).distances, [1.0, 5.0])
