"""Goal swapping: a robot that stalls behind a parked one trades targets with it.

A formation fills from whatever side the robots come from. Where the first arrivals park on the
shape's outline, a later robot whose point lies beyond them (a corner of a square pressed into an
arena corner, the far side of a circle) finds every gap between parked robots closed by its lidar
gate and circles outside the fence until the time runs out. The robot in its way, however, stands
nearer that point and has the whole inside of the shape free behind it.

:class:`GoalSwapper` watches each robot's distance to its target. A robot that has got no
``progress`` m closer for ``stall_periods`` control periods, while a robot already parked at its own
target stands within ``reach`` m of it and nearer the stalled robot's target, swaps targets with
that robot if the swap lowers the pair's sum of squared distances to their targets: the parked one
moves on to the farther point, the stalled one takes the place that is being vacated right in front
of it. This is the deadlock rule of concurrent assignment and planning (goal assignments are
interchangeable among robots that can reach any point), whose assignment minimises that sum; a swap
that does not lower it only hands the stall to the parked robot, which by a wall stalls in turn and
passes the point on. A pair that swapped does not swap again (no ping-pong), and every move stays
the robots' own controllers'.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class SwapRule:
    """When a stalled robot trades targets with a parked one (metres and control periods)."""

    stall_periods: int = 30
    """Periods without getting ``progress`` m closer to its target after which a robot has stalled."""
    progress: float = 0.1
    """Metres closer than its best so far that count as progress."""
    reach: float = 1.5
    """Farthest a parked robot may stand from the stalled one to be the one in its way (m)."""

    def __post_init__(self) -> None:
        if not (isinstance(self.stall_periods, int) and self.stall_periods >= 1):
            raise ValueError(f"stall_periods must be a whole number >= 1, got {self.stall_periods!r}")
        for name in ("progress", "reach"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number of metres > 0, got {value!r}")


class GoalSwapper:
    """Tracks each robot's progress toward its target and proposes swaps.

    Args:
        arrive_radius: a robot within this distance of its target (m) counts as parked there.
        rule: the thresholds.
    """

    def __init__(self, arrive_radius: float, rule: SwapRule = SwapRule()) -> None:
        self.rule = rule
        self.arrive_radius = float(arrive_radius)
        self._assignment = np.zeros(0, dtype=np.intp)
        """The assignment the progress below was counted under (a row that changes starts over)."""
        self._best = np.zeros(0)
        self._since = np.zeros(0, dtype=np.intp)
        self.swaps: list[tuple[int, int]] = []
        """Every swap made, as (stalled robot, parked robot), in order."""

    def update(self, positions: NDArray[np.float64], targets: NDArray[np.float64],
               assignment: NDArray[np.intp]) -> NDArray[np.intp] | None:
        """One control period: the new assignment after a swap, or None when nothing changes.

        Args:
            positions: ``N × 2`` robot positions (m).
            targets: ``N × 2`` their targets (NaN rows: no target).
            assignment: ``assignment[i]`` the formation point of robot i, -1 for none (the object
                agent, robots left out). A robot whose point changed since the last call (a
                tracker's fresh matching) starts counting its progress again.
        """
        assignment = np.asarray(assignment, dtype=np.intp)
        if len(assignment) != len(self._assignment):
            self._assignment = np.full(len(assignment), -2, dtype=np.intp)
            self._best, self._since = np.full(len(assignment), np.inf), np.zeros(len(assignment), dtype=np.intp)
        changed = assignment != self._assignment
        self._best[changed], self._since[changed] = np.inf, 0
        self._assignment = assignment.copy()
        distance = np.linalg.norm(np.asarray(positions, float) - np.asarray(targets, float), axis=1)
        active = np.isfinite(distance)
        improved = active & (distance < self._best - self.rule.progress)
        self._best[improved] = distance[improved]
        self._since[improved] = 0
        self._since[active & ~improved] += 1
        arrived = active & (distance <= self.arrive_radius)
        self._since[arrived] = 0
        stalled = np.flatnonzero(active & ~arrived & (self._since >= self.rule.stall_periods))
        for a in stalled[np.argsort(-distance[stalled], kind="stable")]:
            b = self._blocker(int(a), positions, targets, arrived)
            if b is not None:
                return self._swap(int(a), b)
        return None

    def _blocker(self, a: int, positions: NDArray[np.float64], targets: NDArray[np.float64],
                 arrived: NDArray[np.bool_]) -> int | None:
        """The parked robot nearest ``a`` that stands nearer ``a``'s target than ``a`` does, whose swap
        with ``a`` lowers the pair's sum of squared distances to their targets, and that has not
        swapped with ``a`` before.

        A swap that does not lower it hands the stall on: by a wall the parked robot, sent to a point
        as far off as the stalled robot's, stalls in turn and passes the point on, and the chain takes
        robots off points they had reached."""
        positions, targets = np.asarray(positions, float), np.asarray(targets, float)
        gap = np.linalg.norm(positions - positions[a], axis=1)
        own = np.linalg.norm(positions - targets, axis=1)
        to_a = np.linalg.norm(positions - targets[a], axis=1)
        lowers = own[a] ** 2 + own ** 2 > np.linalg.norm(positions[a] - targets, axis=1) ** 2 + to_a ** 2
        nearer = lowers & (to_a < own[a])
        fresh = np.ones(len(positions), dtype=bool)
        fresh[[a, *(y if x == a else x for x, y in self.swaps if a in (x, y))]] = False
        candidates = np.flatnonzero(arrived & nearer & fresh & (gap <= self.rule.reach))
        return None if len(candidates) == 0 else int(candidates[np.argmin(gap[candidates])])

    def _swap(self, a: int, b: int) -> NDArray[np.intp]:
        """Swap the points of ``a`` and ``b``; their progress starts over under the new assignment."""
        self._assignment[[a, b]] = self._assignment[[b, a]]
        self._best[[a, b]] = np.inf
        self._since[[a, b]] = 0
        self.swaps.append((a, b))
        return self._assignment.copy()
