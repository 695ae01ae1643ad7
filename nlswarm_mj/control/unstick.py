"""The unstick piece: a motion that left a robot where it was is ruled out at that node for a while.

Robots that drive into each other without gating push forever: each one's greedy choice is the
same at the same node. A robot that commanded a motion but moved less than ``STALL_MOVE`` (and
turned less than ``STALL_TURN``) rules that action out at its node for ``periods`` periods, so the
CML's next-best action takes it around the obstacle — suppressing repeated actions against greedy
loops (docs/cml.md, pitfalls), fed by odometry rather than lidar. A robot's memory is cleared when
its node changes; where every motion would be ruled out, the memory is ignored (the gate still
applies). The paper has no such memory.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.located import target_distances
from nlswarm_mj.control.piece import Decision, Period, Piece

STALL_MOVE = 0.02
"""Displacement (m) in one period below which a commanded motion counts as blocked."""
STALL_TURN = 0.05
"""Heading change (rad) in one period below which a commanded motion counts as blocked."""


class Unstick(Piece):
    """Per-robot, per-motion bans from odometry (``PlannerOptions.unstick`` periods).

    Args:
        periods: how long a blocked motion stays ruled out, >= 1.
        n_motion: env motion actions (all but the trailing ``stop``).
        turns: the robots have a heading whose change counts as moving (tank, bicycle).
    """

    def __init__(self, periods: int, n_motion: int, turns: bool) -> None:
        if periods < 1:
            raise ValueError(f"unstick must be >= 1 control period here, got {periods!r}")
        self.periods, self.n_motion, self.turns = int(periods), int(n_motion), bool(turns)
        self.reset()

    def reset(self) -> None:
        self._previous: tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]] | None = None
        self._blocked_until = np.zeros((0, self.n_motion), dtype=np.int64)
        self._period = 0
        self.stuck = np.zeros((0, self.n_motion), dtype=bool)
        """Per robot, the motions ruled out at its node this period."""

    def start(self, period: Period) -> None:
        if period.active.any():
            self.stuck = self._stalled(period.states, period.nodes)

    def restrict(self, period: Period, decision: Decision,
                 mask: NDArray[np.integer] | None) -> NDArray[np.integer] | None:
        motion = np.ones((len(decision.rows), self.n_motion + 1), dtype=bool) if mask is None else np.asarray(mask) != 0
        stuck = self.stuck[decision.rows]
        if not stuck.any():  # nothing ruled out: the gate's mask
            return motion.astype(np.int8)
        free = motion[:, : self.n_motion] & ~stuck
        use = free.any(axis=1)  # all motions ruled out: forget the memory, keep the gating
        motion[use, : self.n_motion] = free[use]
        return motion.astype(np.int8)

    def finish(self, period: Period, rows: NDArray[np.int64]) -> None:
        if len(rows):
            self._previous = (period.states.copy(), period.nodes, period.actions.copy())

    def _stalled(self, states: NDArray[np.float64], nodes: NDArray[np.int64]) -> NDArray[np.bool_]:
        """Per robot, the motions ruled out at its node by the memory."""
        self._period += 1
        n = len(states)
        if self._blocked_until.shape[0] != n or self._previous is None or len(self._previous[0]) != n:
            self._blocked_until = np.zeros((n, self.n_motion), dtype=np.int64)
            return self._blocked_until > self._period
        before, before_nodes, before_actions = self._previous
        moved = target_distances(states, before) >= STALL_MOVE
        if states.shape[1] >= 3 and self.turns:
            turn = np.abs((states[:, 2] - before[:, 2] + np.pi) % (2 * np.pi) - np.pi)
            moved |= turn >= STALL_TURN
        same = nodes == before_nodes
        self._blocked_until[~same] = 0
        blocked = (~moved) & (before_actions < self.n_motion) & same
        if blocked.any():
            rows = np.flatnonzero(blocked)
            self._blocked_until[rows, before_actions[rows]] = self._period + self.periods
        return self._blocked_until > self._period
