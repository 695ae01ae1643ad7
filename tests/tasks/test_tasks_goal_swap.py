"""Goal swapping: a stalled robot trades targets with the parked robot in its way, only then."""

import numpy as np
import pytest

from tasks.goal_swap import GoalSwapper, SwapRule

RULE = SwapRule(stall_periods=5, progress=0.1, reach=1.5)
# Robot 0 stands outside a fence, its point (0, 0) beyond robot 1, which is parked at (1, 0).
POSITIONS = np.array([[2.0, 0.0], [1.0, 0.0]])
POINTS = np.array([[0.0, 0.0], [1.0, 0.0]])


def _targets(assignment, points=POINTS):
    """Each robot's target under ``assignment``; NaN for a robot without one (-1)."""
    targets = np.full((len(assignment), 2), np.nan)
    targets[assignment >= 0] = points[assignment[assignment >= 0]]
    return targets


class _Held:
    """The assignment the pipeline's tracker holds: a swap is adopted, as ``tracker.reassign`` does."""

    def __init__(self, assignment, points=POINTS) -> None:
        self.assignment, self.points = np.array(assignment), points

    def period(self, swapper, positions):
        """One period with the robots at ``positions``: the swap made (or None)."""
        new = swapper.update(positions, _targets(self.assignment, self.points), self.assignment)
        if new is not None:
            self.assignment = new
        return new


def _periods(swapper, held, positions, n):
    """``n`` periods with the robots standing still; the first swap made (or None)."""
    for _ in range(n):
        new = held.period(swapper, positions)
        if new is not None:
            return new
    return None


def test_a_stalled_robot_swaps_with_the_parked_robot_nearer_its_target_after_the_stall() -> None:
    swapper, held = GoalSwapper(arrive_radius=0.5, rule=RULE), _Held([0, 1])
    assert _periods(swapper, held, POSITIONS, RULE.stall_periods) is None  # the first period only sets its best
    assert _periods(swapper, held, POSITIONS, 1).tolist() == [1, 0]
    assert swapper.swaps == [(0, 1)]


def test_a_robot_still_closing_in_never_swaps() -> None:
    swapper, held = GoalSwapper(arrive_radius=0.5, rule=RULE), _Held([0, 1])
    for k in range(40):
        positions = np.array([[5.0 - 0.12 * k, 0.0], [1.0, 0.0]])
        assert held.period(swapper, positions) is None


@pytest.mark.parametrize("parked_at, why", [
    ([3.0, 0.0], "behind the stalled robot: not nearer its target"),
    ([0.0, 2.5], "nearer its target but out of reach"),
])
def test_no_swap_with_a_parked_robot_that_is_not_in_the_way(parked_at, why) -> None:
    points = np.array([[0.0, 0.0], parked_at])
    positions = np.array([[2.0, 0.0], parked_at])
    swapper, held = GoalSwapper(arrive_radius=0.5, rule=RULE), _Held([0, 1], points)
    for _ in range(3 * RULE.stall_periods):
        assert held.period(swapper, positions) is None, why


@pytest.mark.parametrize("stalled_at, parked_at, why", [
    ([1.0, 0.0], [0.3, -0.9], "the stalled robot, 1 m from its point, would be sent 1.14 m off: 2.2 m² against 1 m²"),
    ([2.0, 0.0], [1.494, 1.253], "the parked robot, 1.95 m from the stalled one's point, 1.35 m from it: 5.6 m² against 4"),
])
def test_no_swap_that_does_not_lower_the_pairs_sum_of_squared_distances(stalled_at, parked_at, why) -> None:
    # Both parked robots stand nearer the stalled robot's point (0, 0) than it does and within reach:
    # the swap would only hand the stall on (the chains by a wall, BENCHMARKS.md "Goal swaps that
    # lower the pair's squared distances").
    points = np.array([[0.0, 0.0], parked_at])
    positions = np.array([stalled_at, parked_at])
    swapper, held = GoalSwapper(arrive_radius=0.5, rule=RULE), _Held([0, 1], points)
    for _ in range(3 * RULE.stall_periods):
        assert held.period(swapper, positions) is None, why
    assert swapper.swaps == []


def test_a_swap_that_lowers_the_sum_of_squared_distances_is_made_off_the_line() -> None:
    # The parked robot stands beside the straight way, 1.12 m from both: 2.5 m² against 4 m².
    parked_at = [1.0, 0.5]
    points = np.array([[0.0, 0.0], parked_at])
    swapper, held = GoalSwapper(arrive_radius=0.5, rule=RULE), _Held([0, 1], points)
    assert _periods(swapper, held, np.array([[2.0, 0.0], parked_at]), 3 * RULE.stall_periods).tolist() == [1, 0]


def test_no_swap_with_a_robot_that_has_not_arrived() -> None:
    points = np.array([[0.0, 0.0], [0.5, 3.0]])  # robot 1's own point is far off: it is not parked
    swapper, held = GoalSwapper(arrive_radius=0.5, rule=RULE), _Held([0, 1], points)
    for _ in range(3 * RULE.stall_periods):
        assert held.period(swapper, POSITIONS) is None


def test_a_pair_swaps_once_and_never_back() -> None:
    swapper, held = GoalSwapper(arrive_radius=0.5, rule=RULE), _Held([0, 1])
    assert _periods(swapper, held, POSITIONS, 3 * RULE.stall_periods) is not None
    # Robot 0 has taken robot 1's point; robot 1 stalls on its way to (0, 0) with robot 0,
    # parked, nearer that point and beside it: the pair must not swap back.
    swapped = np.array([[1.0, 0.0], [1.6, 0.0]])
    assert _periods(swapper, held, swapped, 3 * RULE.stall_periods) is None
    assert swapper.swaps == [(0, 1)]


def test_robots_without_a_target_take_no_part() -> None:
    # Robot 1, the object agent, stands between the two, nearer robot 0's target, never parked.
    swapper, held = GoalSwapper(arrive_radius=0.5, rule=RULE), _Held([0, -1, 1])
    positions = np.array([[2.0, 0.0], [1.5, 0.0], [1.0, 0.0]])
    assert _periods(swapper, held, positions, 3 * RULE.stall_periods).tolist() == [1, -1, 0]


def test_a_fresh_matching_from_the_tracker_restarts_the_stall_count() -> None:
    swapper, held = GoalSwapper(arrive_radius=0.5, rule=RULE), _Held([0, 1])
    assert _periods(swapper, held, POSITIONS, RULE.stall_periods - 1) is None
    assert _periods(swapper, _Held([1, 0]), POSITIONS, 1) is None  # the tracker matched afresh, then back
    assert _periods(swapper, held, POSITIONS, RULE.stall_periods) is None
    assert _periods(swapper, held, POSITIONS, 1) is not None


@pytest.mark.parametrize("field, value", [("stall_periods", 0), ("progress", -0.1), ("reach", float("inf"))])
def test_bad_thresholds_are_refused(field, value) -> None:
    with pytest.raises(ValueError, match=field):
        SwapRule(**{field: value})
