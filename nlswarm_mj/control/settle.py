"""Settling: a robot near its target has arrived wherever its cell, and an arrived robot stays so.

Why. Arrival by cell (the paper's) has two holes. A target on or near a cell edge may lie a few
centimetres from a robot that sits in the neighbouring cell: not arrived, so the CML plans, and a
tank in front of a gated drive spins on the spot 3 cm from its target. And an arrived robot that
is nudged across a cell edge (a neighbour brushing past, MuJoCo's contact jiggle, a target that
follows a jiggling object robot) is not arrived any more: it turns and drives to get back into
the cell, and a formation of tanks and bicycles never stops correcting ("reached" needs every
robot stopped).

What. Arrived is also: within ``radius`` of the target; and once arrived (by any rule), staying
within ``margin`` of the distance at which it arrived (at least ``radius``) — a robot pushed a few
centimetres stays stopped; pushed out by more, it is active again and the CML takes it back. The
success radius is not touched: a robot counts as arrived here only within a distance it already
had, plus ``margin``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.piece import Period, Piece

MARGIN = 0.05
"""Metres an arrived robot may be pushed beyond the distance it arrived at and stay arrived."""


class Settle(Piece):
    """Arrived within ``radius`` (m); arrived robots stay so within ``margin`` (``PlannerOptions.settle``).

    Raises:
        ValueError: radius <= 0 or margin < 0.
    """

    def __init__(self, radius: float, margin: float = MARGIN) -> None:
        if not radius > 0 or margin < 0:
            raise ValueError(f"settle needs a radius > 0 m and a margin >= 0 m, got {radius!r}, {margin!r}")
        self.radius, self.margin = float(radius), float(margin)
        self.reset()

    def reset(self) -> None:
        self.keep = np.zeros(0)
        """Per robot, the distance (m) to its target up to which it stays arrived; NaN = not arrived."""

    def start(self, period: Period) -> None:
        period.arrived[:] = self.arrived(period.distances, period.has_target, period.arrived)

    def arrived(self, distances: NDArray[np.float64], has_target: NDArray[np.bool_],
                arrived: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """Which robots have arrived this period (B,), given their distances to their targets (m),
        which have a target and which arrived by another rule; remembers who is held.

        The CML calls it through :meth:`start`; the RL policy (``rl_policy.RLController``) calls it
        directly, so both controllers stop a robot at its target by this one rule."""
        n = len(distances)
        if len(self.keep) != n:
            self.keep = np.full(n, np.nan)
        # row by row in Python (a few robots: fewer steps than the array form's ten numpy calls), the same
        # comparisons; ``max`` is ``np.maximum`` here (the distance of a robot with a target is never NaN)
        keep, radius, margin = self.keep.tolist(), self.radius, self.margin
        out = [False] * n
        for i, (distance, has, was) in enumerate(zip(distances.tolist(), has_target.tolist(), arrived.tolist())):
            if not has:
                keep[i] = np.nan
                continue
            held = distance <= keep[i]  # NaN (not arrived) compares False
            if was or held or distance <= radius:
                out[i] = True
                if not held:  # newly arrived: stays so up to here, plus the margin
                    keep[i] = max(distance, radius) + margin
            else:
                keep[i] = np.nan
        self.keep = np.array(keep)
        return np.array(out, dtype=bool)
