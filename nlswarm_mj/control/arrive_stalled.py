"""Arrival where the gate holds a robot: within the success radius and getting no closer.

Why. A robot arrives within ``arrive_radius`` (or on entering its target's cell). In a formation
whose neighbours park a few decimetres off their own points, the last few decimetres to a target
may be vetoed by the lidar gate for good: the robot is within the success radius but not within
its arrival radius, so the CML keeps planning, the gate keeps vetoing, the detour keeps stepping
aside, and the robot jiggles in place to the end — "not stopped", and the formation is never
reached although every robot is where it should be.

What. A robot within ``radius`` of its target that has got no ``progress`` m closer than its best
for ``periods`` control periods has arrived where it is. A target that moves by more than
``progress`` between periods starts the count again. The radius stays below the success radius
(a cell), so a robot that stops by this rule counts as placed; one that could still get closer
keeps closing in, since every period of progress restarts the count.
"""

from __future__ import annotations

import numpy as np

from nlswarm_mj.control.piece import Period, Piece, grow_rows

PERIODS = 20
"""Control periods (2 s at 0.1 s) without progress after which a robot within the radius has arrived."""
PROGRESS = 0.02
"""Metres closer than its best so far that count as progress."""


class ArriveStalled(Piece):
    """Arrived = within ``radius`` (m) and no ``progress`` m closer for ``periods`` periods
    (``PlannerOptions.arrive_stalled``).

    Raises:
        ValueError: radius or progress <= 0, or periods < 1.
    """

    def __init__(self, radius: float, periods: int = PERIODS, progress: float = PROGRESS) -> None:
        if not radius > 0 or not progress > 0 or periods < 1:
            raise ValueError(f"arrive_stalled needs a radius > 0 m, progress > 0 m and periods >= 1, "
                             f"got {radius!r}, {progress!r}, {periods!r}")
        self.radius, self.periods, self.progress = float(radius), int(periods), float(progress)
        self.reset()

    def reset(self) -> None:
        self.best = np.zeros(0)
        """Per robot, its closest distance (m) to its current target so far."""
        self.since = np.zeros(0, dtype=np.int64)
        """Per robot, periods since it last got ``progress`` m closer than :attr:`best`."""
        self.target = np.zeros((0, 2))
        """Per robot, the target it had last period (NaN: none yet)."""

    def start(self, period: Period) -> None:
        n = len(period.has_target)
        grow_rows(self, n, {"best": np.inf, "since": 0, "target": np.nan})
        best, since, target = self.best[:n], self.since[:n], self.target[:n]
        moved = ~(np.linalg.norm(period.targets - target, axis=1) <= self.progress)  # NaN: a new target
        best[moved], since[moved] = np.inf, 0
        target[:] = period.targets
        distance = np.where(period.has_target, period.distances, np.inf)
        closer = distance < best - self.progress
        best[closer], since[closer] = distance[closer], 0
        since[~closer] += 1
        period.arrived[:] |= period.has_target & (distance <= self.radius) & (since >= self.periods)
