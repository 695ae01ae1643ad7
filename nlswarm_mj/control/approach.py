"""The approach piece (with the hold): a robot entering its goal cell drives on while it closes in.

Entering the target's cell is not being at the target: the target may lie anywhere in the cell.
An arrived robot keeps the motion it holds while its distance to the target falls and stops at the
closest approach (``NodeHold.coasting``). The paper stops on entering the cell.
"""

from __future__ import annotations

from nlswarm_mj.control.hold import Hold
from nlswarm_mj.control.piece import Period, Piece


class Approach(Piece):
    """Arrived robots that still close in keep their held motion (``PlannerOptions.approach``)."""

    def __init__(self, hold: Hold) -> None:
        self.hold = hold

    def start(self, period: Period) -> None:
        coast = self.hold.state.coasting(period.states, period.targets, period.arrived, period.distances)
        if coast.any():  # most periods no robot coasts
            period.coasting |= coast
            period.actions[coast] = self.hold.state.held_by(coast)
