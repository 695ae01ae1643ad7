"""Backing up to a target behind: goal 'bearing' with the heading pointing away from a target far behind.

Why. Goal 'bearing' asks the CML for "the target's cell, facing the way there". A bicycle cannot
turn in place, so for a target that starts behind it that goal means a U-turn of arcs, and its
drive straight back (which the map knows is the shortest way there, hop for hop) closes in on the
cell but not on the heading: eq. 5 alternated a reverse with a hard arc, over and over (the
MuJoCo bicycle, dev seed 78: of 6 robots over a path-length ratio of 2.5, 5 started with the
target 131-165 deg off their heading; BENCHMARKS.md, "MuJoCo bicycles: hysteresis at bin edges").
With ``reverse_beyond`` a target more than that angle off the robot's heading gets the opposite
goal heading, "be there, facing away from where you came from": backing straight up to it is then
what closes in on s*, and a target on the robot's side still gets the turn of the smaller angle
(180 deg minus the bearing, towards backing up). Every move is still eq. 5's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def goal_headings(states: NDArray[np.float64], targets: NDArray[np.float64], reverse_beyond: float | None,
                  reverse_within: float | None = None) -> NDArray[np.float64]:
    """The heading (rad) of goal 'bearing' for each robot (B,): towards its target, or away from it where the
    target lies more than ``reverse_beyond`` (rad, None = never) off the robot's heading ``states[:, 2]`` and,
    with ``reverse_within`` (m), no farther than that."""
    dx, dy = (targets[:, :2] - states[:, :2]).T
    bearing = np.arctan2(dy, dx)
    if reverse_beyond is None:
        return bearing
    behind = np.abs((bearing - states[:, 2] + np.pi) % (2.0 * np.pi) - np.pi) > reverse_beyond
    if reverse_within is not None:
        behind &= np.hypot(dx, dy) <= reverse_within
    away = (bearing + 2.0 * np.pi) % (2.0 * np.pi) - np.pi  # bearing + pi, in [-pi, pi)
    return np.where(behind, away, bearing)
