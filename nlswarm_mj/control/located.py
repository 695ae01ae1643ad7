"""Where each robot and its target lie on the graph this period, discretised once and shared.

Why. Every piece reads the robots' nodes or cells: the arrival test, the hold, the commit, the
tank detour, the goal state and the read-out each discretised the same observations again, about
seven ``Discretiser`` calls per control period, most of a 10-robot period's time on an edge board
(BENCHMARKS.md, edge controller); the distance to the target was computed by three pieces. :class:`Located` computes each figure on first use, for all
robots at once, and hands the pieces the rows they ask about (``take``). The discretisation is
elementwise, so a row of the whole batch's figures equals the figure of that row alone: the
actions do not change.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.discretise import Discretiser


class _once:
    """A property computed on first use and then stored on the instance (``functools.cached_property``
    without its lock, which cost more than the figures on a 10-robot period)."""

    def __init__(self, compute) -> None:
        self.compute, self.name, self.__doc__ = compute, compute.__name__, compute.__doc__

    def __get__(self, owner, kind=None):
        if owner is None:
            return self
        value = owner.__dict__[self.name] = self.compute(owner)
        return value


class Located:
    """The nodes, cells and population codes of ``states`` and ``targets`` (rows = robots), computed on first use.

    Args:
        discretiser: the robots' node layout.
        states: observations (B × k: x, y, then theta and steer where the type has them).
        targets: target (x, y) per robot (B × 2), or None when only the robots are read.
        partial_targets: rows without a finite target get cell −1 and weight 0 (the controller,
            which never plans for them); False = such a target raises ``ValueError`` as the
            discretiser does.
        target_cells: :attr:`target_cells` when the caller has them (the controller keeps them while the
            targets stay the same), None = computed on first use.
    """

    def __init__(self, discretiser: Discretiser, states: NDArray[np.float64], targets: NDArray[np.float64] | None = None,
                 partial_targets: bool = False, target_cells: NDArray[np.int64] | None = None) -> None:
        self.discretiser, self.states, self.targets = discretiser, states, targets
        if target_cells is not None:
            self.__dict__["target_cells"] = target_cells  # what ``_once`` would store
        self.partial_targets = partial_targets
        self.per_cell = discretiser.n_headings * discretiser.n_steer
        self._parent: Located | None = None
        self._rows: NDArray[np.int64] | None = None

    def take(self, rows: NDArray[np.int64]) -> Located:
        """The same figures for ``rows`` only (indexing this batch's, computed once for all rows; all rows in
        order: this batch itself)."""
        if len(rows) == len(self.states) and (rows == np.arange(len(rows))).all():
            return self
        child = Located.__new__(Located)  # its states and targets only when read: its figures are this batch's rows
        child.discretiser, child.partial_targets, child.per_cell = self.discretiser, self.partial_targets, self.per_cell
        child._parent, child._rows = self, rows
        return child

    @_once
    def states(self) -> NDArray[np.float64]:
        """The observations (B × k); a part's (``take``) are its rows of the whole batch's, indexed on first use."""
        return self._parent.states[self._rows]

    @_once
    def targets(self) -> NDArray[np.float64] | None:
        """The targets (B × 2) or None; a part's as for :attr:`states`."""
        return None if self._parent.targets is None else self._parent.targets[self._rows]

    @_once
    def nodes(self) -> NDArray[np.int64]:
        """Each robot's node (B,)."""
        return self._inherit("nodes") if self._parent is not None else self.discretiser.nodes(self.states)

    @_once
    def cells(self) -> NDArray[np.int64]:
        """Each robot's position cell (B,): its node without the heading and steering bins."""
        return self._inherit("cells") if self._parent is not None else self.nodes // self.per_cell

    @_once
    def soft(self) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """Each robot's population code, nodes and weights (B × 4 each, ``Discretiser.soft_nodes``)."""
        if self._parent is not None:
            return self._inherit("soft")
        cells, weights = self.discretiser.soft_cells(self.states)
        if self.per_cell == 1:  # one node per cell (holonomic): the cells are the nodes
            return cells, weights
        return cells * self.per_cell + (self.nodes % self.per_cell)[:, None], weights

    @_once
    def distances(self) -> NDArray[np.float64]:
        """Each robot's Euclidean distance (m) to its target (B,; NaN without one): read by the arrival, settle and detour pieces."""
        if self._parent is not None:
            return self._inherit("distances")
        return target_distances(self.states, self.targets)

    @_once
    def target_cells(self) -> NDArray[np.int64]:
        """Each target's position cell (B,)."""
        if self._parent is not None:
            return self._inherit("target_cells")
        return self._of_targets(self.discretiser._position_cells, lambda n: np.full(n, -1, dtype=np.int64))

    @_once
    def target_soft(self) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """Each target's four nearest position cells and their bilinear weights (B × 4 each)."""
        if self._parent is not None:
            return self._inherit("target_soft")
        return self._of_targets(self.discretiser._soft_cells,
                                lambda n: (np.full((n, 4), -1, dtype=np.int64), np.zeros((n, 4))))

    def _of_targets(self, figure, missing):
        """``figure`` (the discretiser's, of finite rows) of the targets; with ``partial_targets``, only of the
        finite ones (``missing(n)`` elsewhere), else a non-finite target raises ``ValueError``."""
        t = self.targets
        if not self.partial_targets:
            return figure(self.discretiser._finite_xy(t))
        finite = np.isfinite(t[:, :2]).all(axis=1)
        if finite.all():
            return figure(t)
        out = missing(len(t))
        if finite.any():
            if isinstance(out, tuple):
                for part, value in zip(out, figure(t[finite])):
                    part[finite] = value
            else:
                out[finite] = figure(t[finite])
        return out

    def _inherit(self, name: str):
        value = getattr(self._parent, name)
        if isinstance(value, tuple):
            return tuple(part[self._rows] for part in value)
        return value[self._rows]


def target_distances(states: NDArray[np.float64], targets: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per row, the Euclidean distance (m) from the state's x, y to the target's (NaN where the target is)."""
    gap = states[:, :2] - targets[:, :2]
    return np.hypot(gap[:, 0], gap[:, 1])
