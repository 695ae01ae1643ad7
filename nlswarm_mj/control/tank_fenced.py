"""A way out for a tank fenced in at all four heading bins: look between the bins, take the free heading nearest the target.

Why. The tank detour (``nlswarm_mj.control.tank_detour``) moves on the tank's four world moves, one
per heading bin, and the CML's map knows no others. Robots parked 0.6-1.0 m around a tank can veto
the drive, forward and backward, at every bin centre while a heading between two bins points
through a gap (the gate reads a ±60° cone of rays around the heading, so which rays see a
neighbour turns with the tank). The follower then finds every way blocked and waits, probing the
four bins again every few seconds, to the end of the command: development seed 42, "surround agent
4", agent 9 waited 50 s 0.71 m from its point with the gate's forward free at 105-150°, the
target's bearing 131°.

What. Such a tank turns on the spot through half a turn (forward and backward together read every
direction once) and remembers where the gate let it drive; of the free directions whose neighbours
on both sides (the next readings, a turn step away) are free too, it takes the one nearest the
target's bearing, if that lies within ``TOWARD`` of it, faces it (forward or backward, whichever is
the shorter turn) and drives ``leg`` metres along it: out of the fence, or the rest of the way to a
point inside it. The drive ends early where the gate vetoes it or the tank stops moving; then the
detour and the CML decide again from where it stands. Where no such direction is free it waits, as
before, and looks again at the follower's next "every way blocked". Only turns in place and
straight drives, the tank's own primitives, under the gate.

Why those two conditions (development seeds 40-49, the first form took the free direction nearest
the bearing, whatever it was): a gap's edge is where a neighbour stands just outside the gate's
cone, and a way out that leads away from the target leads back into the fence; the first 47
episodes lost 9 tanks (524 -> 515 placed) and collisions rose from 54 to 89.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.piece import grow_rows

FORWARD, BACKWARD, LEFT, RIGHT = 0, 1, 2, 3
"""The tank's motion actions (``agents.SPECS['tank']``)."""
IDLE, SCAN, FACE, DRIVE = 0, 1, 2, 3
"""What a robot's escape is doing: nothing, turning to read the gate, turning to the way out, driving it."""
TOWARD = math.pi / 2
"""Largest angle (rad) between the way out and the target's bearing: a way away from the target leads back."""
FACING = 0.12
"""Heading error (rad) at which the turn to the way out ends (the hold's ``ALIGN_TOLERANCE``: never skipped at 0.2 rad a period)."""
STILL = 0.02
"""Metres a period below which a drive has stopped moving (pressed against something)."""
REST = 30
"""Periods (3 s, the follower's ``FORGET``) a robot whose scan found no way out waits before it scans again:
without it, the follower's next "every way blocked" came at once and a fenced tank turned on the spot,
scan after scan, for the rest of the command (development seed 41's circle: 25 scans by one robot)."""
MAX_PERIODS = 80
"""Periods after which an escape ends whatever it is doing (half a turn is about 16, a leg 10)."""


def _wrap(angle: float) -> float:
    """``angle`` in [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


class FencedEscape:
    """Per-robot escapes of fenced-in tanks (rows = robots of one controller call).

    Args:
        leg: metres driven along the way out.

    Raises:
        ValueError: a leg that is not > 0 m.
    """

    def __init__(self, leg: float) -> None:
        if not leg > 0:
            raise ValueError(f"the escape's leg must be > 0 m, got {leg!r}")
        self.leg = float(leg)
        self.reset()

    def reset(self) -> None:
        self.phase = np.zeros(0, dtype=np.int64)
        self.turn = np.zeros(0, dtype=np.int64)
        """The scan's turn (LEFT or RIGHT)."""
        self.turned = np.zeros(0)
        """Radians turned in the scan so far."""
        self.seen: list[list[tuple[float, bool]]] = []
        """Per robot, the scan's readings so far: (direction (world, rad), whether the gate let it drive that way)."""
        self.way = np.zeros(0)
        """The way out (world, rad)."""
        self.heading = np.zeros(0)
        """The heading to face for the drive (rad)."""
        self.drive = np.zeros(0, dtype=np.int64)
        """FORWARD or BACKWARD along the way out."""
        self.origin = np.zeros((0, 2))
        """Where the drive began (m)."""
        self.last = np.zeros((0, 2))
        """Where the robot stood in the previous period (m)."""
        self.periods = np.zeros(0, dtype=np.int64)
        self.rest = np.zeros(0, dtype=np.int64)
        """Periods before the robot may scan again (after a scan that found no way out)."""

    @property
    def busy(self) -> NDArray[np.bool_]:
        """Which robots are escaping."""
        return self.phase != IDLE

    def tick(self) -> None:
        """A period passed: every rest is one period shorter."""
        np.maximum(self.rest - 1, 0, out=self.rest)

    def begin(self, i: int, pose: NDArray[np.float64], target: NDArray[np.float64]) -> None:
        """Robot ``i`` found every world move blocked: it starts to scan, turning toward its target's side
        (unless it is resting after a scan that found no way out: it waits then)."""
        self._grow(i + 1)
        if self.rest[i] > 0:
            return
        bearing = math.atan2(target[1] - pose[1], target[0] - pose[0])
        self.phase[i], self.periods[i], self.turned[i] = SCAN, 0, 0.0
        self.turn[i] = LEFT if _wrap(bearing - pose[2]) >= 0 else RIGHT
        self.seen[i] = []
        self.last[i] = pose[:2]

    def end(self, i: int) -> None:
        """Robot ``i`` escapes no more (its target moved, it arrived, or the detour let it go)."""
        if i < len(self.phase):
            self.phase[i] = IDLE

    def step(self, i: int, pose: NDArray[np.float64], target: NDArray[np.float64], permitted: NDArray[np.integer],
             turned: float) -> int | None:
        """The action of escaping robot ``i`` this period, or None where its escape ended (the detour decides).

        Args:
            pose: its (x, y, theta) now.
            target: its target (x, y).
            permitted: the gate's mask for it now (forward, backward, rotate_left, rotate_right, stop).
            turned: radians it turned in the last period.
        """
        self.periods[i] += 1
        x, y, theta = float(pose[0]), float(pose[1]), float(pose[2])
        moved = math.hypot(x - self.last[i, 0], y - self.last[i, 1])
        self.last[i] = (x, y)
        if self.periods[i] > MAX_PERIODS:
            self.phase[i] = IDLE
            return None
        bearing = math.atan2(target[1] - y, target[0] - x)
        if self.phase[i] == SCAN:
            self.turned[i] += abs(turned)
            self.seen[i] += [(_wrap(theta), permitted[FORWARD] != 0), (_wrap(theta + math.pi), permitted[BACKWARD] != 0)]
            if self.turned[i] < math.pi:
                return int(self.turn[i])
            way = _way_out(self.seen[i], bearing)
            if way is None:  # no room toward the target at any heading: wait, as before, and look again later
                self.phase[i], self.rest[i] = IDLE, REST
                return None
            self.way[i] = way
            forward_turn = abs(_wrap(float(self.way[i]) - theta))
            self.drive[i] = FORWARD if forward_turn <= math.pi / 2 else BACKWARD
            self.heading[i] = self.way[i] if self.drive[i] == FORWARD else _wrap(float(self.way[i]) + math.pi)
            self.phase[i] = FACE
        if self.phase[i] == FACE:
            error = _wrap(float(self.heading[i]) - theta)
            if abs(error) > FACING:
                return LEFT if error > 0 else RIGHT
            self.phase[i], self.origin[i] = DRIVE, (x, y)
            moved = math.inf  # the drive begins: nothing to judge yet
        driven = math.hypot(x - self.origin[i, 0], y - self.origin[i, 1])
        if driven >= self.leg or permitted[self.drive[i]] == 0 or moved < STILL:
            self.phase[i] = IDLE
            return None
        return int(self.drive[i])

    def _grow(self, n: int) -> None:
        if len(self.phase) >= n:
            return
        self.seen += [[] for _ in range(n - len(self.seen))]
        grow_rows(self, n, {"phase": IDLE, "turn": LEFT, "turned": 0.0, "way": np.nan,
                            "heading": 0.0, "drive": FORWARD, "origin": np.nan, "last": np.nan, "periods": 0,
                            "rest": 0})


def _way_out(readings: list[tuple[float, bool]], bearing: float) -> float | None:
    """Of the free readings whose neighbours on both sides, in the order of direction, are free too, the
    direction nearest ``bearing`` within ``TOWARD`` of it; None where there is none."""
    ordered = sorted(readings)
    n, best, way = len(ordered), TOWARD, None
    for k, (direction, free) in enumerate(ordered):
        if free and ordered[k - 1][1] and ordered[(k + 1) % n][1]:
            error = abs(_wrap(direction - bearing))
            if error <= best:
                best, way = error, direction
    return way
