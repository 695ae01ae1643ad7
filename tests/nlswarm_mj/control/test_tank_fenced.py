"""A tank fenced in at all four heading bins, with a way out between them (kinematic simulator, the
run's gate ±60°, 0.35 m): the gate vetoes the drives of its four world moves, forward and backward,
but a heading between two bins points through a gap between its neighbours (formation bench,
development seed 42, "surround agent 4": agent 9 waited there, 0.71 m from its point, for the last
50 s of the command; the gate's forward was free at headings 105-150°, the target's bearing 131°)."""

from __future__ import annotations

import numpy as np
import pytest

from nlswarm_mj.control import tank_fenced

STOP = 4  # the tank's env action ``stop``

# seed 42, "surround agent 4", when the command ended: agent 9 (last row) and its point; the others stand
FENCE = np.array([[-2.724, -0.689, 0.022], [-2.25, 0.019, -0.114], [-4.168, -1.123, 1.557], [-2.651, 0.237, -1.613],
                  [-3.496, -0.466, 1.749], [-4.44, -0.376, 1.681], [-3.802, 0.515, -2.409], [-3.883, -1.404, -0.066],
                  [-3.297, -1.309, -1.455], [-3.03, -0.001, -0.65]])
POINT = (-3.496, 0.538)


def test_a_tank_fenced_at_its_four_heading_bins_takes_the_heading_between_them_to_its_point(drive_tank) -> None:
    path, actions = drive_tank(FENCE, 9, POINT, 300)
    assert np.hypot(*(path[-1] - POINT)) <= 0.5
    assert (actions[-20:] == STOP).all()  # and it stopped there


def _escape_from(free, bearing: float, periods: int = 60):
    """A FencedEscape driven on a constructed world: the tank at the origin facing east turns 0.2 rad a period
    and drives 0.1 m a period; ``free(direction)`` says whether the gate lets it drive that way (world, rad).
    Returns the actions it sent, up to the end of its escape."""
    escape = tank_fenced.FencedEscape(leg=0.5)
    pose, target = np.array([0.0, 0.0, 0.0]), np.array([2 * np.cos(bearing), 2 * np.sin(bearing)])
    escape.begin(0, pose, target)
    actions, turned = [], 0.0
    for _ in range(periods):
        mask = np.array([free(pose[2]), free(pose[2] + np.pi), 1, 1, 1])
        action = escape.step(0, pose, target, mask, turned)
        if action is None:
            break
        actions.append(action)
        turned = {tank_fenced.LEFT: 0.2, tank_fenced.RIGHT: -0.2}.get(action, 0.0)
        pose[2] += turned
        step = {tank_fenced.FORWARD: 0.1, tank_fenced.BACKWARD: -0.1}.get(action, 0.0)
        pose[:2] += step * np.array([np.cos(pose[2]), np.sin(pose[2])])
    return actions, pose


def test_the_escape_drives_one_leg_along_the_free_direction_nearest_the_target() -> None:
    gap = np.radians(120)  # free only within 25 degrees of 120 degrees; the target's bearing 100 degrees
    actions, pose = _escape_from(lambda d: int(abs((d - gap + np.pi) % (2 * np.pi) - np.pi) < np.radians(25)),
                                 np.radians(100))
    drives = [a for a in actions if a in (tank_fenced.FORWARD, tank_fenced.BACKWARD)]
    assert len(drives) == 5 and actions[-5:] == drives  # turned, then drove the 0.5 m leg in one go
    assert abs(np.degrees(np.arctan2(pose[1], pose[0])) - 120) < 15  # inside the gap, off its edges
    assert abs(np.hypot(pose[0], pose[1]) - 0.5) < 0.05


@pytest.mark.parametrize("free", [
    lambda d: 0,  # fenced at every heading
    lambda d: int(abs((d - np.radians(280) + np.pi) % (2 * np.pi) - np.pi) < np.radians(40)),  # free only away from the target
    lambda d: int(abs((d - np.radians(100) + np.pi) % (2 * np.pi) - np.pi) < np.radians(6)),  # a sliver: no room beside it
])
def test_the_escape_ends_without_driving_where_no_way_toward_the_target_has_room(free) -> None:
    actions, pose = _escape_from(free, np.radians(100))
    assert set(actions) <= {tank_fenced.LEFT, tank_fenced.RIGHT} and 14 <= len(actions) <= 17  # half a turn
    assert np.hypot(pose[0], pose[1]) == 0


def test_an_escape_leg_must_be_positive() -> None:
    with pytest.raises(ValueError, match="leg"):
        tank_fenced.FencedEscape(leg=0.0)


def test_after_a_scan_that_found_no_way_out_the_tank_waits_before_it_scans_again() -> None:
    escape = tank_fenced.FencedEscape(leg=0.5)
    pose, target, fenced = np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0]), np.array([0, 0, 1, 1, 1])
    escape.begin(0, pose, target)
    while escape.step(0, pose, target, fenced, 0.2) is not None:
        pose[2] += 0.2
    for _ in range(tank_fenced.REST - 1):
        escape.tick()
        escape.begin(0, pose, target)
        assert not escape.busy[0]  # resting: the follower's "every way blocked" means waiting
    escape.tick()
    escape.begin(0, pose, target)
    assert escape.busy[0]
