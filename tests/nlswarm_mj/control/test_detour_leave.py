"""The holonomic detour's shortcuts: leave once the sidestep has cleared the way, give up when it leads away."""

from __future__ import annotations

import numpy as np
import pytest

from nlswarm_mj.control.detour import Detour

UP_BEST_LEFT_NEXT = [5.0, -5.0, 0.5, 0.0]
"""Eq. 5 utilities: up is best, left is the better sidestep."""
GATED_AHEAD, FREE = [0, 1, 1, 1, 1], [1, 1, 1, 1, 1]


def _step(detour: Detour, mask, distance: float, latent_distance: float = 5.0) -> list[int]:
    """One period of one robot ``distance`` m from its target: the moves (up, down, left, right) permitted."""
    out = detour.restrict(np.array([0]), np.array([UP_BEST_LEFT_NEXT]), np.array([latent_distance]),
                          np.array([distance]), np.array([[0.0, 3.0]]), np.array([mask], dtype=np.int8))
    return out[0, :4].tolist()


def test_a_free_straight_move_after_the_sidestep_ends_the_detour_where_bug2_would_go_round() -> None:
    detour = Detour(leave_after=3)
    assert _step(detour, GATED_AHEAD, 3.0) == [0, 0, 1, 0]  # hit: sidestep left
    # the gate frees "up" at once, but the sidestep goes on for leave_after periods
    assert [_step(detour, FREE, 3.02) for _ in range(2)] == [[0, 0, 1, 0], [0, 0, 1, 0]]
    # no closer in latent space (Bug2 would keep following), but the robot has not backed away: straight on
    assert _step(detour, FREE, 3.05) == [1, 1, 1, 1] and not detour.active[0]


def test_a_robot_that_backed_away_keeps_following_instead_of_ping_ponging() -> None:
    detour = Detour(leave_after=1, min_run=10)
    assert _step(detour, GATED_AHEAD, 3.0) == [0, 0, 1, 0]
    # 0.4 m farther than at the hit (more than the 0.15 m a sidestep costs): no shortcut
    assert _step(detour, FREE, 3.4) == [0, 0, 1, 0] and detour.active[0]


def test_a_detour_that_leads_a_metre_away_gives_up_and_the_next_takes_the_other_side() -> None:
    detour = Detour(leave_after=50)
    assert _step(detour, GATED_AHEAD, 3.0) == [0, 0, 1, 0]
    assert _step(detour, [0, 1, 0, 1, 1], 3.9) == [0, 1, 0, 0]  # left gated too: away (down), still on
    assert _step(detour, GATED_AHEAD, 4.1) == [0, 0, 0, 1]  # 1.1 m farther: given up; hit again, right this time
    assert detour.active[0]


def test_the_detour_refuses_meaningless_settings() -> None:
    for bad in ({"leave_after": 0}, {"retreat": -0.1}, {"give_up": 0.0}):
        with pytest.raises(ValueError, match="leave_after >= 1"):
            Detour(**bad)
