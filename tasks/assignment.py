"""Which agent goes to which target: the paper's fixed order, or least travel.

Travel is the straight-line distance from an agent to its target (m). ``optimal`` minimises the
sum of these (the Hungarian method, ``scipy.optimize.linear_sum_assignment``); ``bottleneck``
minimises the largest one, so the formation is complete soonest, and among those assignments the
sum; ``fixed`` is agent i to point i, as in the source paper.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from tasks.config import ASSIGNMENTS


def travel_costs(
    positions: NDArray[np.float64], points: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``cost[i, j]``: distance from agent position i to target point j (m)."""
    from scipy.spatial.distance import cdist  # scipy on first use: the parser imports tasks for its vocabulary

    return cdist(np.asarray(positions, dtype=float), np.asarray(points, dtype=float))


def _least_total(cost: NDArray[np.float64]) -> NDArray[np.intp]:
    from scipy.optimize import linear_sum_assignment

    rows, cols = linear_sum_assignment(cost)
    order = np.empty(len(rows), dtype=np.intp)
    order[rows] = cols
    return order


def _least_largest(cost: NDArray[np.float64]) -> NDArray[np.intp]:
    # The smallest threshold under which a perfect matching exists, by bisection over the
    # distinct costs; a matching uses only allowed edges iff the 0/1 "forbidden" cost sums to 0.
    from scipy.optimize import linear_sum_assignment

    thresholds = np.unique(cost)
    lo, hi = 0, len(thresholds) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        forbidden = (cost > thresholds[mid]).astype(float)
        rows, cols = linear_sum_assignment(forbidden)
        if forbidden[rows, cols].sum() == 0:
            hi = mid
        else:
            lo = mid + 1
    return _least_total(np.where(cost <= thresholds[lo], cost, np.inf))


def assign(
    positions: NDArray[np.float64], points: NDArray[np.float64], method: str = "optimal"
) -> NDArray[np.intp]:
    """Match ``M`` agents to ``M`` target points.

    Args:
        positions: ``M × 2`` agent positions (m), in agent order.
        points: ``M × 2`` target points (m), in outline order.
        method: one of :data:`tasks.config.ASSIGNMENTS`.

    Returns:
        ``order`` with ``order[i]`` the index of the point agent i goes to (a permutation).

    Raises:
        ValueError: an unknown method, or different numbers of agents and points.
    """
    if method not in ASSIGNMENTS:
        raise ValueError(f"unknown assignment {method!r}; allowed: {', '.join(ASSIGNMENTS)}")
    positions, points = np.asarray(positions, dtype=float), np.asarray(points, dtype=float)
    if len(positions) != len(points):
        raise ValueError(
            f"{len(positions)} agents cannot be matched one to one with {len(points)} points"
        )
    if method == "fixed" or len(points) == 0:
        return np.arange(len(points), dtype=np.intp)
    cost = travel_costs(positions, points)
    return _least_total(cost) if method == "optimal" else _least_largest(cost)
