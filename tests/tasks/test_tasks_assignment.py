"""Assignment: optimal never worse than the paper's fixed order, and equal to brute force."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from tasks.assignment import assign, travel_costs
from tasks.config import ASSIGNMENTS
from tasks.shapes import shape_points


def _total(cost: np.ndarray, order: np.ndarray) -> float:
    return float(cost[np.arange(len(order)), order].sum())


def _largest(cost: np.ndarray, order: np.ndarray) -> float:
    return float(cost[np.arange(len(order)), order].max())


coordinates = st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False)


@settings(max_examples=80, derandomize=True)
@given(
    st.integers(1, 12).flatmap(
        lambda n: st.tuples(
            arrays(float, (n, 2), elements=coordinates),
            st.sampled_from(["circle", "square", "star"]),
        )
    )
)
def test_optimal_is_never_worse_than_fixed(case: tuple[np.ndarray, str]) -> None:
    positions, shape = case
    points = shape_points(shape, len(positions), 2.0)
    cost = travel_costs(positions, points)
    optimal, bottleneck, fixed = (assign(positions, points, m) for m in ASSIGNMENTS)
    for order in (optimal, bottleneck, fixed):
        assert sorted(order) == list(range(len(positions)))
    assert _total(cost, optimal) <= _total(cost, fixed) + 1e-9
    assert _largest(cost, bottleneck) <= min(_largest(cost, fixed), _largest(cost, optimal)) + 1e-9


@pytest.mark.parametrize("seed", range(12))
def test_optimal_and_bottleneck_equal_brute_force_on_small_swarms(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    positions, points = rng.uniform(-4, 4, (n, 2)), rng.uniform(-4, 4, (n, 2))
    cost = travel_costs(positions, points)
    permutations = [np.array(p) for p in itertools.permutations(range(n))]
    best_total = min(_total(cost, p) for p in permutations)
    best_largest = min(_largest(cost, p) for p in permutations)
    optimal = assign(positions, points, "optimal")
    assert _total(cost, optimal) == pytest.approx(best_total, abs=1e-12)
    bottleneck = assign(positions, points, "bottleneck")
    assert _largest(cost, bottleneck) == pytest.approx(best_largest, abs=1e-12)
    # among the least-largest assignments, the bottleneck one has the least total
    ties = [p for p in permutations if _largest(cost, p) <= best_largest + 1e-12]
    assert _total(cost, bottleneck) == pytest.approx(min(_total(cost, p) for p in ties), abs=1e-12)


def test_fixed_is_agent_i_to_point_i_and_agents_already_in_place_stay() -> None:
    points = shape_points("hexagon", 6, 1.0)
    np.testing.assert_array_equal(assign(points[::-1], points, "fixed"), np.arange(6))
    np.testing.assert_array_equal(assign(points[::-1], points, "optimal"), np.arange(6)[::-1])


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ValueError, match="'nearest'; allowed: optimal, bottleneck, fixed"):
        assign(np.zeros((2, 2)), np.zeros((2, 2)), "nearest")
    with pytest.raises(ValueError, match="3 agents cannot be matched one to one with 2 points"):
        assign(np.zeros((3, 2)), np.zeros((2, 2)))
