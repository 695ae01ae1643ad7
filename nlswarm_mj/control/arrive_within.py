"""Arrival by distance: a robot stops within a radius of its target, not on entering its cell.

The paper's robot has arrived when its node is its target's (for the masked target observation:
when it enters the target's cell). The target may lie anywhere in that cell, up to a cell
diagonal (0.71 m for 0.5 m cells) from where the robot stops; with an interpolated read-out the
CML can steer on inside the cell, so it may stop within ``radius`` instead.
"""

from __future__ import annotations

from nlswarm_mj.control.piece import Period, Piece


class ArriveWithin(Piece):
    """Arrived = within ``radius`` (m) of the target (``PlannerOptions.arrive_radius``)."""

    def __init__(self, radius: float) -> None:
        if not radius > 0:
            raise ValueError(f"arrive_radius must be > 0 m, got {radius!r}")
        self.radius = float(radius)

    def start(self, period: Period) -> None:
        period.arrived[:] = period.has_target & (period.distances <= self.radius)  # NaN (no target) compares False
