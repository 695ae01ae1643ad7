"""Closing in inside the goal cell: an arrived tank 0.5 m off faces its target, drives up to it, stops."""

import numpy as np
import pytest

from nlswarm_mj.control.close_in import BACKWARD, FORWARD, LEFT, RIGHT, STOP, CloseIn
from nlswarm_mj.control.piece import Period


def _period(x: float, y: float, theta: float, mask=None, coasting=False, action=STOP) -> Period:
    """One arrived tank at (x, y) facing ``theta``, its target at the origin."""
    return Period(states=np.array([[x, y, theta]]), targets=np.zeros((1, 2)), nodes=np.zeros(1, dtype=np.int64),
                  action_mask=None if mask is None else np.array([mask]), has_target=np.array([True]),
                  arrived=np.array([True]), actions=np.array([action]), coasting=np.array([coasting]))


def _act(piece, *args, **kwargs):
    p = _period(*args, **kwargs)
    piece.start(p)
    return int(p.actions[0]), bool(p.coasting[0])


@pytest.mark.parametrize(("theta", "expected"), [
    (np.pi, FORWARD),           # at (0.51, 0) facing the target
    (0.0, BACKWARD),            # facing away: it backs up to it
    (np.pi / 2, LEFT),          # the target on its left
    (-np.pi / 2, RIGHT),        # on its right
])
def test_an_arrived_tank_half_a_metre_off_faces_its_target_and_drives(theta, expected) -> None:
    assert _act(CloseIn(0.4), 0.51, 0.0, theta) == (expected, True)


def test_a_vetoed_drive_waits_instead_of_pushing() -> None:
    gated = [0, 1, 1, 1, 1]  # forward vetoed
    assert _act(CloseIn(0.4), 0.51, 0.0, np.pi, mask=gated) == (STOP, False)


def test_within_the_radius_or_still_coasting_it_leaves_the_tank_alone() -> None:
    assert _act(CloseIn(0.4), 0.3, 0.0, np.pi) == (STOP, False)
    assert _act(CloseIn(0.4), 0.51, 0.0, 0.0, coasting=True, action=FORWARD) == (FORWARD, True)  # the approach's


def test_brought_within_the_radius_it_stops_even_where_the_approach_would_resume_its_old_drive() -> None:
    piece = CloseIn(0.4)
    assert _act(piece, 0.45, 0.0, np.pi) == (FORWARD, True)
    # next period 0.35 m off: the approach piece resumed a stale held drive (backward); close-in stops it
    assert _act(piece, 0.35, 0.0, np.pi, coasting=True, action=BACKWARD) == (STOP, False)


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ValueError, match="close_in"):
        CloseIn(0.0)


def test_close_in_on_a_robot_without_a_heading_is_refused() -> None:
    from dataclasses import replace

    from nlswarm_mj.app import training

    holonomic = training.load_default("holonomic", "kinematic")
    with pytest.raises(ValueError, match="tanks and bicycles only"):
        holonomic.with_options(replace(holonomic.controller.options, close_in=0.4))
