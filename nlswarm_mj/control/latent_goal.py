"""The CML's view of robots and targets: the latent state s (read-out) and the goal state s* (goal mode).

Goals. ``goal="paper"`` is the source paper's target observation: target (x, y), every other
component masked to the robot's current value, discretised to one node (so a tank must reach the
cell *and* keep its current heading bin). ``goal="cell"`` accepts every node of the target cell
(any heading, any steering): the goal state s* is the mean embedding of those nodes.
``goal="nearest"`` accepts the same nodes but keeps them as a goal set: the planner scores an
action by its imagined distance to the *nearest* of them (``cml.Planner`` with goal sets), so a
turn near the target is not mistaken for progress towards the mean of all headings.
``goal="bearing"`` is the paper's masked target observation with the heading set to the bearing
from the robot to its target instead of the robot's own heading (in the target's cell: its own):
"be at the target, facing the way there". A robot that cannot turn in place (the bicycle) must
turn while it is still far; with any heading accepted, a U-turn only pays once it is almost done,
beyond any short lookahead, and bicycles wandered off (30 % success). With ``reverse_beyond`` a
target far behind the robot gets the heading away from it instead (``nlswarm_mj.control.reverse_goal``).

Read-out. ``readout="cell"`` is the paper's: the observation is the one-hot node of the robot's
cell, s = W_q o. Inside the goal cell s = s*, so the CML cannot say where in the cell the target
lies, and a robot that stops on entering its goal cell may be up to a cell diagonal (0.71 m for
0.5 m cells) from its target. ``readout="interpolated"`` feeds the CML a population code instead:
o spreads over the four nearest cell centres with bilinear weights (``Discretiser.soft_nodes``),
for the robot and for its target, so s and s* vary smoothly with position and eq. 5 keeps
pointing at the target inside its cell. The learned W_q, W_v are the same; only eq. 1's
observation vector is soft.

Kept goal states. For ``cell`` and ``nearest`` s* depends on the targets alone, and targets stay put
for many periods: with read-only numpy matrices (``cml.edge``, which never learns) the last call's s*
is returned again while the targets are the same (bit for bit, the same rows), so a period skips the
targets' population code and its gather (0.08 of 0.56 ms CPU per holonomic edge step, BENCHMARKS.md).
Torch matrices change in training: their s* is computed every call.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nlswarm_mj.control.arrays import like
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.control.located import Located
from nlswarm_mj.control.reverse_goal import goal_headings

if TYPE_CHECKING:
    from cml import CognitiveMapLearner

GOALS: tuple[str, ...] = ("cell", "paper", "nearest", "bearing")
READOUTS: tuple[str, ...] = ("cell", "interpolated")


class LatentGoal:
    """s and s* of robots of one type, for one goal mode and read-out.

    ``reverse_beyond``: with goal ``bearing``, the angle (rad) off a robot's heading beyond which its target
    gets the goal heading away from it (``nlswarm_mj.control.reverse_goal``), where it is no farther than
    ``reverse_within`` (m, None = at any distance); None = always towards it.

    Raises:
        ValueError: unknown goal mode or read-out.
    """

    def __init__(self, model: CognitiveMapLearner | Any, discretiser: Discretiser, goal: str, readout: str,
                 reverse_beyond: float | None = None, reverse_within: float | None = None) -> None:
        if goal not in GOALS:
            raise ValueError(f"unknown goal mode {goal!r}; allowed: {', '.join(GOALS)}")
        if readout not in READOUTS:
            raise ValueError(f"unknown read-out {readout!r}; allowed: {', '.join(READOUTS)}")
        self.model = model
        self.discretiser = discretiser
        self.goal = goal
        self.readout = readout
        self.reverse_beyond = reverse_beyond
        self.reverse_within = reverse_within
        self._per_cell = discretiser.n_headings * discretiser.n_steer
        self._kept: tuple[Any, bytes, Any] | None = None
        """(W_q, the targets' bytes, s*) of the last call, for read-only numpy W_q."""
        self._gathered = readout == "cell" and (goal == "nearest" or self._per_cell == 1)
        """s* is W_q's columns of the target cell's nodes, no arithmetic (× 1, sums of one term): row by row exact."""

    def goal_states(self, states: NDArray[np.float64], targets: NDArray[np.float64], where: Located | None = None) -> Any:
        """s* of each robot (B, dim) for its target (x, y); goal sets (B, G, dim) for ``nearest``.

        ``where``: the same rows' :class:`Located` (the controller's, discretised once per period); None = discretise here.
        """
        if self.goal in ("cell", "nearest"):
            w_q = self.model.W_q
            if not (isinstance(w_q, np.ndarray) and not w_q.flags.writeable):
                return self._target_goals(states, targets, where)
            whole = where._parent if where is not None else None
            if whole is not None and whole.targets is not None and self._gathered:
                # some robots of the period (commit's, the deciding ones): their rows of the whole period's s*,
                # which is kept while the targets are; a gather per row, so the same values as for these rows alone
                return self.goal_states(whole.states, whole.targets, whole)[where._rows]
            key = np.ascontiguousarray(targets[:, :2], dtype=np.float64).tobytes()  # the values the discretiser reads
            kept = self._kept
            if kept is None or kept[0] is not w_q or kept[1] != key:
                goals = self._target_goals(states, targets, where)
                goals.flags.writeable = False  # handed out again: nobody may write it
                kept = self._kept = (w_q, key, goals)
            return kept[2]
        where = Located(self.discretiser, states, targets) if where is None else where
        if self.goal in ("paper", "bearing"):
            masked = np.array(states, dtype=np.float64, copy=True)
            masked[:, :2] = targets[:, :2]
            if self.goal == "bearing":
                far = where.cells != where.target_cells
                masked[far, 2] = goal_headings(states, targets, self.reverse_beyond, self.reverse_within)[far]
            return self.latent_states(masked)
        raise AssertionError(self.goal)  # every goal mode is one of the above

    def _target_goals(self, states: NDArray[np.float64], targets: NDArray[np.float64], where: Located | None) -> Any:
        """s* (or the goal sets) of goal modes ``cell`` and ``nearest``: from the targets' cells alone."""
        where = Located(self.discretiser, states, targets) if where is None else where
        if self.readout == "interpolated":
            cells, weights = where.target_soft  # the heading bin does not matter: every bin is taken below
        else:
            cells, weights = where.target_cells[:, None], np.ones((len(targets), 1))
        if self._per_cell == 1 and self.goal != "nearest":  # one node per cell: its embedding is the cell's
            every = self._embeddings(cells)  # B × k × dim
            return (every * like(every, weights)[:, :, None]).sum(axis=1)
        every = self._embeddings(self._cell_nodes(cells))  # B × k × per_cell × dim
        w = like(every, weights)
        if self.goal == "nearest":  # a goal set (B, per_cell, dim): any heading, scored by the nearest
            return (every * w[:, :, None, None]).sum(axis=1)
        return (every.mean(axis=2) * w[:, :, None]).sum(axis=1)

    def latent_states(self, states: NDArray[np.float64], where: Located | None = None) -> Any:
        """s = W_q o of each robot (B, dim), o one-hot or interpolated as the read-out says (``where`` as above)."""
        where = Located(self.discretiser, states) if where is None else where
        if self.readout == "cell":
            return self._embeddings(where.nodes)
        nodes, weights = where.soft
        every = self._embeddings(nodes)
        return (every * like(every, weights)[:, :, None]).sum(axis=1)

    def goal_nodes(self, targets: ArrayLike) -> NDArray[np.int64]:
        """Every node of each target's cell, (B, n_headings * n_steer): the goal sets of the BFS reference."""
        return self._cell_nodes(self.cells(np.atleast_2d(np.asarray(targets, dtype=np.float64))))

    def cells(self, xy: NDArray[np.float64]) -> NDArray[np.int64]:
        """Position-cell index of each row's x, y (the node with heading and steering bins dropped)."""
        return self.discretiser.position_cells(xy)

    def _cell_nodes(self, cells: NDArray[np.int64]) -> NDArray[np.int64]:
        """Every node (all heading and steering bins) of each position cell: shape cells.shape + (per_cell,)."""
        return cells[..., None] * self._per_cell + np.arange(self._per_cell)

    def _embeddings(self, nodes: NDArray[np.int64]) -> Any:
        """Columns of W_q for an array of nodes: shape nodes.shape + (dim,).

        For a tensor, ``index_select`` gives the very tensor ``W_q[:, nodes]`` gives (same values,
        same strides, so every sum over it rounds the same) 3-4x faster: at 1000 robots that gather
        was most of a controller call (BENCHMARKS.md, planning at swarm scale)."""
        w_q, flat = self.model.W_q, nodes.reshape(-1)
        if isinstance(w_q, np.ndarray):
            return w_q[:, flat].T.reshape(*nodes.shape, -1)
        import torch

        return w_q.index_select(1, torch.as_tensor(flat)).T.reshape(*nodes.shape, -1)
