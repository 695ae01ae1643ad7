"""A tank fenced in at all four heading bins closes in along the target's bearing, between the bins.

Why. With 4 heading bins a tank's map knows four world moves (east, north, west, south), and the tank
detour (``tank_detour.py``) follows obstacles along those only. Where parked neighbours stand on the
diagonals (a tank inside a ring beside its object agent, or between the points of a tight star or
triangle), the gate vetoes the forward and backward drive at every bin centre, the follower has seen
every way blocked and waits, probes again when its memory of a way lapses (``tank_detour.FORGET``), and
waits again — to the end of the command, 0.7-1.5 m from its point, while the heading toward its point,
between two bins, is free: the commonest tank miss of the mixed swarm on development seeds 90-99 ("gated").

What. A tank within ``REACH`` of its target whose detour has seen all four ways of its cell
blocked, or waits behind a vetoed drive next to its target, counts as arrived for the close-in
piece (``close_in.py``), which faces the target and drives straight at it under the gate: the one
heading the bins leave out that can only shorten its way. It ends when the tank leaves that cell (the
CML plans again from the new cell), when its drive along the bearing is vetoed (that fence is real: the
detour waits and probes as before, and the tank tries the bearing again only after ``rest`` periods), or
when its target moves. Within the close-in radius it stops, as any tank closing in does. Every motion
is a turn in place or a drive the gate permits; a tank that is not fenced in is not touched.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.agents import SPECS
from nlswarm_mj.control.node_hold import TARGET_MOVE
from nlswarm_mj.control.piece import Period, Piece, grow_rows
from nlswarm_mj.control.tank_detour import BLOCKED, FORGET, TankDetour

STOP = SPECS["tank"].actions.index("stop")

REACH = 1.5
"""Metres from its target within which a fenced-in tank closes in along the bearing: the misses were 0.5-1.5 m off,
among the parked robots of its own formation. Farther off, the detour's own way out of a dead end (the obstacle's side)
comes first: an object agent in an arena corner, fenced by the walls and a parked line, walks out along the wall
(``tests/nlswarm_mj/control/test_tank_detour_forgets.py``), not toward its room 2.6 m away diagonally through the wall.
"""

REST = FORGET
"""Periods after a vetoed drive along the bearing before a fenced tank tries the bearing again (as long as
the detour remembers a way seen blocked: it has probed the bins again by then)."""


class FencedCloseIn(Piece):
    """Tanks fenced in at all four bins close in along the bearing (``PlannerOptions.close_in_fenced``).

    Args:
        detour: the tank detour, whose memory of each cell's four ways says who is fenced in.
        radius: the close-in radius (m): within it the tank has arrived.
        rest: periods after a vetoed bearing before the next try.
        reach: metres from the target within which a fenced tank closes in along the bearing.

    Raises:
        ValueError: radius not in (0, reach) or rest < 0.
    """

    def __init__(self, detour: TankDetour, radius: float, rest: int = REST, reach: float = REACH) -> None:
        if not 0 < radius < reach or rest < 0:
            raise ValueError(f"fenced close-in needs 0 < radius < reach (m) and rest >= 0 periods, got {radius!r}, "
                             f"{reach!r}, {rest!r}")
        self.detour, self.radius, self.rest, self.reach = detour, float(radius), int(rest), float(reach)
        self.reset()

    def reset(self) -> None:
        self.cell = np.zeros(0, dtype=np.int64)
        """Per robot, the cell it is fenced in and closing in from (−1: not closing in this way)."""
        self.target = np.zeros((0, 2))
        """Per robot, the target it closes in on."""
        self.resting = np.zeros(0, dtype=np.int64)
        """Per robot, periods left before it may try the bearing again."""

    def start(self, period: Period) -> None:
        """Row by row in Python where the arrays are a few robots long (every period, on the edge board too): the
        same comparisons as the array form, which cost some twenty numpy calls a period."""
        n = len(period.nodes)
        grow_rows(self, n, {"cell": -1, "target": np.nan, "resting": 0})
        cells = period.where.cells.tolist()
        cell = self.cell[:n].tolist()
        resting = [r - 1 if r > 0 else r for r in self.resting[:n].tolist()]
        has, active, distances = period.has_target.tolist(), period.active.tolist(), period.distances.tolist()
        closing = [i for i in range(n) if cell[i] >= 0]
        if closing:  # it goes on in the same cell, toward the same target (NaN: none)
            kept = (np.hypot(*(period.targets[closing] - self.target[closing]).T) < TARGET_MOVE).tolist()
            for i, same_target in zip(closing, kept):
                if not (same_target and cell[i] == cells[i] and has[i]):
                    cell[i] = -1
        d = self.detour
        k = min(n, len(d.cell))
        seen, detour_cell, waited = d.seen[:k].tolist(), d.cell[:k].tolist(), d.waited[:k].tolist()
        new = [i for i in range(k)
               if cell[i] < 0 and active[i] and resting[i] == 0
               and self.radius < distances[i] <= self.reach  # NaN (no target): False
               and (waited[i] or (detour_cell[i] == cells[i] and all(way == BLOCKED for way in seen[i])))]
        for i in new:
            cell[i] = cells[i]
        if new:
            self.target[new] = period.targets[new]
        self.cell[:n], self.resting[:n] = cell, resting
        arrived = [i for i in range(n) if cell[i] >= 0]
        if arrived:
            period.arrived[arrived] = True

    def finish(self, period: Period, rows: NDArray[np.int64]) -> None:
        n = len(period.nodes)
        closing = self.cell[:n] >= 0
        if not closing.any():  # most periods: nobody closes in this way
            return
        vetoed = closing & (period.actions == STOP) & (period.distances > self.radius)  # close-in waits: drive vetoed
        done = closing & ~(period.distances > self.radius)
        self.cell[:n][vetoed | done] = -1
        self.resting[:n][vetoed] = self.rest
