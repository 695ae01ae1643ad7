"""Discretiser.nodes on a few rows (row by row in Python) gives the array form's nodes, at bin edges and ties too."""

import numpy as np
import pytest

from nlswarm_mj.control.discretise import _FEW, Discretiser


def _array_form(d: Discretiser, states: np.ndarray) -> np.ndarray:
    """The array form's nodes: the same rows inside a batch too large for the row-by-row path."""
    many = np.concatenate([states] * (_FEW // len(states) + 1))
    assert len(many) > _FEW
    return d.nodes(many)[: len(states)]


@pytest.mark.parametrize("agent_type", ["holonomic", "tank"])
def test_few_rows_equal_the_array_form(agent_type: str) -> None:
    d = Discretiser(agent_type, 10.0, 0.5, n_headings=4)
    rng = np.random.default_rng(1)
    w = 2 * np.pi / 4
    edges = np.array([-5.0, -4.5, -0.5, -0.0, 0.0, 0.5, 4.5, 5.0, 5.25, -7.0, 1e6])  # cell edges, outside the arena
    ties = np.array([0.5 * w, 1.5 * w, 2.5 * w, -0.5 * w, -1.5 * w, 3.5 * w, 0.0, -0.0, 7.0, -7.0])  # half-bin ties
    for _ in range(300):
        n = int(rng.integers(1, 11))
        xy = np.where(rng.random((n, 2)) < 0.4, rng.choice(edges, (n, 2)), rng.uniform(-6, 6, (n, 2)))
        theta = np.where(rng.random(n) < 0.4, rng.choice(ties, n), rng.uniform(-4, 4, n))
        states = np.column_stack([xy, theta, rng.normal(size=(n, 4))])
        got = d.nodes(states)
        np.testing.assert_array_equal(got, _array_form(d, states))
        assert got.dtype == np.int64


def test_few_rows_refuse_non_finite_states_as_the_array_form() -> None:
    d = Discretiser("tank", 10.0, 0.5, n_headings=4)
    bad = np.array([[0.0, 1.0, np.nan], [0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="states must be finite") as few:
        d.nodes(bad)
    with pytest.raises(ValueError, match="states must be finite"):
        d.nodes(np.concatenate([bad] * _FEW))
    assert "nan" in str(few.value)
