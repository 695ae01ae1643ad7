"""Arrival where the gate holds a robot: within the radius and no closer for PERIODS periods, only then."""

import numpy as np
import pytest

from nlswarm_mj.control.arrive_stalled import PERIODS, ArriveStalled
from nlswarm_mj.control.piece import Period


def _period(xs, target=(0.0, 0.0)) -> Period:
    n = len(xs)
    return Period(states=np.array([[x, 0.0] for x in xs]), targets=np.tile(np.asarray(target, float), (n, 1)),
                  nodes=np.zeros(n, dtype=np.int64), action_mask=None, has_target=np.ones(n, dtype=bool),
                  arrived=np.zeros(n, dtype=bool), actions=np.zeros(n, dtype=np.int64),
                  coasting=np.zeros(n, dtype=bool))


def _arrivals(piece, paths, target=(0.0, 0.0)):
    """Per period, which robots the piece says have arrived (paths: periods × robots of x, m)."""
    out = []
    for xs in paths:
        p = _period(xs, target)
        piece.start(p)
        out.append(p.arrived.copy())
    return np.array(out)


def test_a_robot_jiggling_within_the_radius_arrives_after_the_stall_and_not_before() -> None:
    piece = ArriveStalled(radius=0.45)
    jiggle = [[0.44 - 0.01 * (k % 2)] for k in range(PERIODS + 3)]  # 0.43-0.44 m, never 2 cm closer
    arrived = _arrivals(piece, jiggle)[:, 0]
    assert not arrived[:PERIODS].any() and arrived[PERIODS:].all()


def test_a_robot_still_closing_in_or_outside_the_radius_never_arrives_by_it() -> None:
    piece = ArriveStalled(radius=0.45)
    closing = [[0.45 - 0.003 * k, 0.8] for k in range(3 * PERIODS)]  # 3 mm a period closer; 0.8 m: outside
    assert not _arrivals(piece, closing).any()


def test_a_target_that_moves_starts_the_count_again() -> None:
    piece = ArriveStalled(radius=0.45)
    _arrivals(piece, [[0.4]] * (PERIODS - 1))
    moved = _arrivals(piece, [[0.4]] * (PERIODS + 1), target=(0.0, 0.1))[:, 0]  # 0.41 m off the new target
    assert not moved[:-1].any() and moved[-1]


@pytest.mark.parametrize("args", [(0.0,), (0.4, 0), (0.4, 5, 0.0)])
def test_bad_arguments_are_refused(args) -> None:
    with pytest.raises(ValueError, match="arrive_stalled"):
        ArriveStalled(*args)
