"""Closing in inside the goal cell (tanks): face the target, then drive up to it.

Why. The CML plans between cells (0.5 m): a tank has arrived, for its map, when it is in its
target's cell, and the approach piece lets it drive on only while its held drive still closes in.
A tank that enters the cell on a line passing the target 0.5 m off stops at that line's closest
point — 0.50-0.53 m away, just outside the success radius, for good ("stuck": most of the tanks'
misses in formations once orbiting was fixed). Within the cell the map has nothing left to say
(every move keeps it at its goal node), so arriving by distance alone only makes it creep.

What. An arrived tank, not coasting, farther than ``radius`` from its target: if the bearing to the
target lies within ``tolerance`` of its heading it drives forward (backward when the target lies
behind it), otherwise it turns toward the target in place; a vetoed drive waits (stop) rather than
pushing into a neighbour. It ends within ``radius`` and stops there (the approach piece's held
drive, from before, is not resumed); the settle piece holds it. The tank stays arrived throughout,
so the CML is not asked to plan inside its goal cell.
"""

from __future__ import annotations

import numpy as np

from nlswarm_mj.agents import SPECS
from nlswarm_mj.control.piece import Period, Piece, grow_rows

TOLERANCE = 0.3
"""Radians between heading and bearing within which the tank drives (its turn step is 0.2 rad)."""

_ACTIONS = SPECS["tank"].actions
FORWARD, BACKWARD = _ACTIONS.index("forward"), _ACTIONS.index("backward")
LEFT, RIGHT, STOP = _ACTIONS.index("rotate_left"), _ACTIONS.index("rotate_right"), _ACTIONS.index("stop")


class CloseIn(Piece):
    """Arrived tanks farther than ``radius`` (m) from their target face it and drive up to it
    (``PlannerOptions.close_in``).

    Raises:
        ValueError: radius <= 0 or a tolerance outside (0, pi/2).
    """

    def __init__(self, radius: float, tolerance: float = TOLERANCE) -> None:
        if not radius > 0 or not 0 < tolerance < np.pi / 2:
            raise ValueError(f"close_in needs a radius > 0 m and a tolerance in (0, pi/2) rad, got {radius!r}, {tolerance!r}")
        self.radius, self.tolerance = float(radius), float(tolerance)
        self.reset()

    def reset(self) -> None:
        self.closing = np.zeros(0, dtype=bool)
        """Per robot, whether this piece moved it last period (the approach piece's held drive is stale then)."""

    def start(self, period: Period) -> None:
        n = len(period.arrived)
        grow_rows(self, n, {"closing": False})
        # row by row in Python: a few robots, a dozen numpy calls fewer than the array form, the same tests
        radius, rows = self.radius, []
        closing = self.closing.tolist()
        for i, (arrived, coasting, distance) in enumerate(zip(period.arrived.tolist(), period.coasting.tolist(),
                                                              period.distances.tolist())):
            if not arrived:
                continue
            mine, far = closing[i], distance > radius  # NaN (no target) compares False
            if mine and not far:  # brought within the radius: it stops there, whatever the approach held
                period.actions[i], period.coasting[i] = STOP, False
            elif far and (not coasting or mine):
                rows.append(i)
        if any(closing):
            self.closing[:] = False
        if not rows:
            return
        rows = np.array(rows, dtype=np.int64)
        self.closing[rows] = True
        offset = period.targets[rows] - period.states[rows, :2]
        error = np.arctan2(offset[:, 1], offset[:, 0]) - period.states[rows, 2]
        error = (error + np.pi) % (2 * np.pi) - np.pi  # bearing of the target seen from the heading, in [-pi, pi)
        behind = error % (2 * np.pi) - np.pi  # the same seen from the tank's back
        action = np.where(error > 0, LEFT, RIGHT)
        action = np.where(np.abs(behind) <= self.tolerance, BACKWARD, action)
        action = np.where(np.abs(error) <= self.tolerance, FORWARD, action)
        if period.action_mask is not None:
            drive = (action == FORWARD) | (action == BACKWARD)
            vetoed = drive & (period.action_mask[rows, action] == 0)
            action = np.where(vetoed, STOP, action)
        period.actions[rows] = action
        period.coasting[rows] = action != STOP
