"""The commit piece (with the hold): at a new node a robot keeps its drive while the drive still pays.

A robot keeps the drive it holds while that drive still closes in on the goal in latent space,
−‖s* − (s + W_v a)‖ > −‖s* − s‖ (eq. 2), and turns only where driving on stops paying. Euclidean
latent distance alone makes a tank zig-zag: turning to the axis with the larger offset always
looks better, and every turn costs a step. The paper re-decides at every node.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.control.arrays import amin, as_numpy
from nlswarm_mj.control.hold import Hold
from nlswarm_mj.control.latent_goal import LatentGoal
from nlswarm_mj.control.piece import Period, Piece

if TYPE_CHECKING:
    from cml import CognitiveMapLearner


class Commit(Piece):
    """Robots due to decide that keep their held drive do not ask the CML (``PlannerOptions.commit``)."""

    def __init__(self, hold: Hold, model: CognitiveMapLearner | Any, coding: ActionCoding, latent: LatentGoal) -> None:
        self.hold, self.model, self.coding, self.latent = hold, model, coding, latent

    def start(self, period: Period) -> None:
        asking = period.active & self.hold.due
        if np.count_nonzero(asking):  # no robot due: nobody to keep driving
            kept = self._committed(asking, period)
            if len(kept):
                self.hold.due[kept] = False

    def _committed(self, asking: NDArray[np.bool_], period: Period) -> NDArray[np.int64]:
        """The rows of the robots (of ``asking``) that keep their held drive at their new node."""
        hold = self.hold.state
        nodes, states, targets = period.nodes, period.states, period.targets
        rows = hold.driving_on(asking, nodes, period.action_mask)
        if len(rows) == 0:
            return rows
        held = hold.held_by(rows)
        where = period.where.take(rows)
        goals = self.latent.goal_states(states[rows], targets[rows], where)
        if goals.ndim == 2:
            goals = goals[:, None, :]
        r = goals - self.latent.latent_states(states[rows], where)[:, None, :]  # (k, G, dim)
        v = self.model.W_v[:, self.coding.codes(nodes[rows], held)].T  # (k, dim)
        before = amin((r * r).sum(axis=2), 1)
        after = amin(((r - v[:, None, :]) ** 2).sum(axis=2), 1)
        closes_in = as_numpy(after < before)
        kept = rows[closes_in]
        hold.record(kept, nodes[kept], held[closes_in], targets[kept], states[kept], age=False)
        return kept
