"""Ways out for a boxed-in tank (kinematic simulator, the run's gate ±60°, 0.35 m): the tank
detour forgets a way it saw blocked, so a tank boxed in by four robots, one of which then drives
off, takes the way that opened (remembering every way as blocked for as long as it stood in its
cell, it waited there to the end: formation bench, development seeds 67 and 70); and a follower
at a dead end takes the obstacle's side, the only way out (an object agent in an arena corner
beside a parked line waited there until its walk to room timed out: development seed 64)."""

from __future__ import annotations

import numpy as np
import pytest

from nlswarm_mj.control import tank_detour

BACKWARD, STOP = 1, 4  # the tank's env actions (forward, backward, rotate_left, rotate_right, stop)

# robot 0 in a cell's centre, its target 2.1 m north-east; robots 1-4 parked 0.6 m north, east, west
# and south of it (each vetoes one of its four world moves); robot 3, the west one, backs off after 6 s
BOX = np.array([[0.25, 0.25, 0.0], [0.25, 0.85, 0.0], [0.85, 0.25, 0.0], [-0.35, 0.25, 0.0], [0.25, -0.35, 0.0]])
BOX_TARGET = (1.75, 1.75)
LEAVES, LEAVING = 60, 20  # the west robot drives backward (west) 2 m from period 60

# formation bench, seed 64, "form a line at the top, then a circle around agent 3": the swarm when the
# line was reached; agent 3 (in the top right corner, walls 0.4 m east and 0.5 m north, agent 0 parked
# 0.7 m west) walks to (2.64, 2.58), where the circle fits, the others stopped
LINE = np.array([[3.9, 4.48, 1.67], [-4.61, 4.5, 3.13], [2.66, 4.56, 1.65], [4.59, 4.48, -0.07], [-3.62, 4.13, 3.1],
                 [-2.64, 4.59, 3.08], [-1.54, 4.64, 1.59], [-0.54, 4.39, -3.03], [1.75, 4.61, 1.57], [0.37, 4.48, 0.02]])
ROOM = (2.64, 2.58)


def _west_robot_backs_off(k: int) -> dict[str, int]:
    return {"agent_3": BACKWARD} if LEAVES <= k < LEAVES + LEAVING else {}


def test_a_boxed_in_tank_takes_the_way_that_opened_and_reaches_its_target(drive_tank) -> None:
    path, actions = drive_tank(BOX, 0, BOX_TARGET, 400, _west_robot_backs_off)
    assert np.hypot(*(path[-1] - BOX_TARGET)) <= 0.5
    assert (actions[-20:] == STOP).all()  # and it stopped there


def test_remembering_a_blocked_way_for_ever_leaves_the_tank_waiting_in_its_cell(monkeypatch: pytest.MonkeyPatch,
                                                                               drive_tank) -> None:
    monkeypatch.setattr(tank_detour, "FORGET", 10**9)  # the follower's memory as it was: until the cell changes
    # and no way out between the bins (its diagonals are free: ``tank_gap`` would drive out), so that this
    # measures the follower's memory alone
    monkeypatch.setattr(tank_detour.GapMemory, "can_escape", lambda self, i: False)
    path, actions = drive_tank(BOX, 0, BOX_TARGET, 400, _west_robot_backs_off)
    assert np.hypot(*(path[-1] - BOX[0, :2])) < 0.1 and (actions[-100:] == STOP).all()


def test_an_object_agent_in_a_corner_beside_a_parked_line_walks_out_to_its_room(drive_tank) -> None:
    path, _ = drive_tank(LINE, 3, ROOM, 300)  # the pipeline's walk to room has half a command's 600 periods
    assert np.hypot(*(path - ROOM).T).min() <= 0.5
