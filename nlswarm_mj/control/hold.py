"""The hold piece: decide once per node, holding each robot's action until its node changes.

The reasons, and when a robot decides again, are those of ``nlswarm_mj.control.node_hold``
(``NodeHold`` keeps the per-robot state). The paper re-plans every control period.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.agents import SPECS
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.control.edge_margin import EdgeMargin
from nlswarm_mj.control.node_hold import NodeHold
from nlswarm_mj.control.piece import Period, Piece


class Hold(Piece):
    """Only robots whose hold ended ask the CML; the others keep their held action.

    Args:
        discretiser: the robots' node layout (heading bins, agent type).
        align: hold turns in place until the heading reaches a bin centre (``PlannerOptions.align``).
        edge_margin: a node change ends a hold only this fraction of a bin past the edge (``PlannerOptions.edge_margin``;
            None = at the edge).
    """

    def __init__(self, discretiser: Discretiser, align: bool, edge_margin: float | None = None) -> None:
        names = SPECS[discretiser.agent_type].actions
        self.state = NodeHold(discretiser.n_headings, tuple(i for i, a in enumerate(names) if a.startswith("rotate")),
                              align, drives=tuple(i for i, a in enumerate(names) if a in ("forward", "backward")),
                              edge_margin=None if edge_margin is None else EdgeMargin(discretiser, edge_margin))
        """The held actions (shared with the pieces that refine the hold: approach, commit)."""
        self.due = np.zeros(0, dtype=bool)
        """Robots that must ask the CML this period (B,), set by :meth:`start` (commit may clear some)."""
        self.scheduled = np.zeros(0, dtype=bool)
        """Robots whose hold ended this period, before commit kept some drives (the tank detour
        asks at every node)."""

    def reset(self) -> None:
        self.state.reset()

    def start(self, period: Period) -> None:
        self.due = self.state.due(period.nodes, period.states, period.targets, period.action_mask)
        self.scheduled = self.due.copy()

    def ask(self, period: Period, rows: NDArray[np.int64]) -> NDArray[np.int64]:
        period.actions[rows] = self.state.held_by(rows)
        return rows[self.due[rows]]

    def finish(self, period: Period, rows: NDArray[np.int64]) -> None:
        # row by row in Python: a few robots, the array form's five numpy calls fewer, the same tests
        active = [has and not arrived for has, arrived in zip(period.has_target.tolist(), period.arrived.tolist())]
        done = [not a and not c for a, c in zip(active, period.coasting.tolist())]
        if any(done):  # most periods every robot is still on its way
            self.state.release(np.array(done))
        if len(rows):
            period.actions[rows] = self.state.record(rows, period.nodes[rows], period.actions[rows],
                                                     period.targets[rows], period.states[rows])
        elif any(active):  # nobody decided: every hold ages (``record`` of no robot)
            self.state.age()
