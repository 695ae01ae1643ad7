"""A way out between the heading bins for a tank fenced at all four: the gate's free drives seen while turning.

Why. The tank detour probes the four world moves (heading bins) with the gate and waits where it has seen
all four blocked. Two walls do that to a tank within about 0.39 m of an arena corner (the rays at ±45° of
each bin's drive read a wall nearer than radius + clearance = 0.55 m): it waited there for every command
of an episode, 5-10 m from its targets, for any heading and target (a lone tank in a corner, development
scenes). Parked neighbours do it too (formation bench, development seed 42, "surround agent 4"). In both
the gate lets it drive at a heading *between* the bins (away from the corner's diagonal; through the
gap between two neighbours), and the tank turns through such headings while it probes the bins: the gate
says so in those periods, but the follower reads it only at bin centres.

What. :meth:`GapMemory.see` keeps, per robot and cell, the free drive the gate showed at any heading
(forward or backward) that points nearest the target's bearing, for ``FORGET`` periods. Where the follower
would wait (every world move seen blocked), :meth:`GapMemory.step` takes that way out: it turns on the
spot to the heading where the drive was free and drives it, while the gate permits, until the tank has
left its cell and driven ``min_leg`` metres; then the follower (and eq. 5) decide again. It ends without
getting out where the gate vetoes the drive at that heading now (the gap closed) or after
``MAX_PERIODS``. Turning in place and driving straight are the tank's own motions under the gate; the
hold's alignment, which would square a drive up to a bin centre (back into the fence), is bypassed for
these periods only.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.piece import grow_rows

FORWARD, BACKWARD, LEFT, RIGHT = 0, 1, 2, 3
"""The tank's motion actions (``agents.SPECS['tank']``)."""
FORGET = 30
"""Periods (3 s) after which a free drive the gate showed, and not seen since, is forgotten."""
MAX_PERIODS = 40
"""Periods an escape may take (a half turn is 16, a cell's drive about 10) before it is given up."""
AIM = 0.12
"""Heading error (rad) within which the tank drives the escape (it turns 0.2 rad a period: never skipped)."""
DONE = -1
""":meth:`GapMemory.step`'s answer where the escape ended (the caller decides as without it)."""


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


class GapMemory:
    """Per-robot free drives seen between the bins, and the escape through one.

    Args:
        min_leg: metres an escape drives (and it leaves its cell) before it ends.
    """

    def __init__(self, min_leg: float) -> None:
        self.min_leg = float(min_leg)
        self.reset()

    def reset(self) -> None:
        self.heading = np.zeros(0)
        """Heading (rad) at which the gate last permitted the kept drive in the current cell; NaN = none."""
        self.drive = np.zeros(0, dtype=np.int64)
        """That drive: FORWARD or BACKWARD."""
        self.off = np.zeros(0)
        """Angle (rad) between that drive's direction and the target's bearing when it was seen."""
        self.age = np.zeros(0, dtype=np.int64)
        self.escaping = np.zeros(0, dtype=np.int64)
        """Periods the robot has been escaping; −1 = not escaping."""
        self.start_xy = np.zeros((0, 2))
        self.start_cell = np.zeros(0, dtype=np.int64)
        self.action = np.full(0, -1, dtype=np.int64)
        """The escape's action this period (−1: none), sent as is, past the hold's alignment."""

    def see(self, states: NDArray[np.float64], targets: NDArray[np.float64], mask: NDArray[np.integer] | None,
            active: NDArray[np.bool_], forget: list[int]) -> None:
        """Age the kept drives, forget those of the ``forget`` rows (a new cell, a new target), keep what the gate
        permits now where it points nearer the target than the kept one.

        Row by row in Python: a few robots, some twenty numpy calls fewer than the array form (a tenth of a tank's
        control step on the edge board), the same operations (``%`` is ``np.remainder`` for floats)."""
        n = len(states)
        self.grow(n)
        self.action[:n] = -1
        heading, drive, off = self.heading[:n].tolist(), self.drive[:n].tolist(), self.off[:n].tolist()
        age, escaping = (self.age[:n] + 1).tolist(), self.escaping[:n].tolist()
        gone = set(forget)
        permitted = None if mask is None else np.asarray(mask)[:, :2].tolist()
        pose, goal, pi = states[:, :3].tolist(), targets[:, :2].tolist(), math.pi
        for i, on in enumerate(active.tolist()):
            if not on:
                escaping[i] = -1
            if escaping[i] >= 0:  # an escape keeps its heading until it ends
                continue
            if i in gone or age[i] >= FORGET:
                heading[i], off[i] = math.nan, math.inf
            if permitted is None or not on:
                continue
            x, y, theta = pose[i]
            bearing = math.atan2(goal[i][1] - y, goal[i][0] - x)
            for way, turn in ((FORWARD, 0.0), (BACKWARD, pi)):
                if permitted[i][way]:
                    gap = abs(_wrap(theta + turn - bearing))
                    if gap < off[i]:  # NaN (no target): never
                        heading[i], drive[i], off[i], age[i] = theta, way, gap, 0
        self.heading[:n], self.drive[:n], self.off[:n], self.age[:n], self.escaping[:n] = heading, drive, off, age, escaping

    def any_escaping(self) -> bool:
        """Some robot is escaping (most periods none is)."""
        return bool(len(self.escaping)) and int(self.escaping.max()) >= 0

    def can_escape(self, i: int) -> bool:
        """Robot ``i`` saw a free drive in this cell (a way out where the bins are all blocked)."""
        return not math.isnan(self.heading[i])

    def begin(self, i: int, xy: tuple[float, float], cell: int) -> None:
        self.escaping[i] = 0
        self.start_xy[i] = xy
        self.start_cell[i] = cell

    def step(self, i: int, theta: float, permitted: list[int], xy: tuple[float, float], cell: int) -> int:
        """The escaping robot ``i``'s action: turn toward the free heading, then drive; :data:`DONE` where it ended."""
        driven = math.hypot(xy[0] - self.start_xy[i, 0], xy[1] - self.start_xy[i, 1])
        out = driven >= self.min_leg and cell != self.start_cell[i]
        error = _wrap(float(self.heading[i]) - theta)
        drive = int(self.drive[i])
        if out or self.escaping[i] > MAX_PERIODS or (abs(error) <= AIM and not permitted[drive]):
            self.escaping[i] = -1  # out of the fence, given up, or the gap closed: this gap is not tried again here
            self.heading[i], self.off[i] = np.nan, np.inf
            return DONE
        self.escaping[i] += 1
        self.action[i] = drive if abs(error) <= AIM else (LEFT if error > 0 else RIGHT)
        return int(self.action[i])

    def grow(self, n: int) -> None:
        """Rows for robots up to ``n``."""
        if len(self.heading) >= n:
            return
        grow_rows(self, n, {"heading": np.nan, "drive": FORWARD, "off": np.inf, "age": 0, "escaping": -1,
                            "start_xy": np.nan, "start_cell": -1, "action": -1})
