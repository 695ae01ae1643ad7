"""The hierarchical CML as the swarm's controller: the coarse map picks a region, the window map moves there.

Each period, for each robot (``cml.hierarchical`` says why two levels):

1. its cell and region in the arena; the window is centred on its region's centre cell;
2. the subgoal: the target itself when the target's cell lies in that window, otherwise the point
   of the next region (eq. 5 on the coarse map, ``HierarchicalCML.next_regions``) nearest to the
   target, so that a robot crossing regions keeps closing in on the target;
3. robot and subgoal in window coordinates (shifted by the window centre), and the fine map plans
   the move there with every piece of the flat controller: a plain :class:`CMLController` over the
   window's discretiser, so the lidar's mask gates the fine actions exactly as in a flat map.

The window moves only when the robot changes region, i.e. when its cell changes, so a piece that
watches for a node change (hold, unstick) sees the same events as in the flat map.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cml.hierarchical import HierarchicalCML, RegionLattice
from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.control.controller import CMLController, PlannerOptions
from nlswarm_mj.control.discretise import Discretiser

EDGE = 1e-6
"""How far inside a region's border (in cells) a subgoal is placed, so it is in that region's cells."""


def window_discretiser(discretiser: Discretiser, lattice: RegionLattice) -> Discretiser:
    """The fine map's cells: the window as a small arena of the arena's cells and bins, centred on 0."""
    d = discretiser
    return Discretiser(d.agent_type, lattice.width * d.cell_size, d.cell_size, d.n_headings, d.n_steer)


class HierarchicalController:
    """Plans for every robot of one agent type at once, on a coarse and a fine CML.

    Args:
        hcml: the two trained maps.
        discretiser: the arena's cells (its side and bins must match ``hcml.lattice``).
        coding: ``plain`` or ``heading`` (``nlswarm_mj.control.action_coding``).
        options: planner options of the fine level (the flat controller's).
        successors: which fine code may follow which in a lookahead sequence.

    Raises:
        ValueError: the discretiser does not fit the lattice, or as for :class:`CMLController`.
    """

    def __init__(self, hcml: HierarchicalCML, discretiser: Discretiser, coding: str,
                 options: PlannerOptions = PlannerOptions(), successors: ArrayLike | None = None) -> None:
        lattice, d = hcml.lattice, discretiser
        if (d.n_side, d.n_headings * d.n_steer) != (lattice.side, lattice.per_cell):
            raise ValueError(f"the discretiser has {d.n_side} cells per side and {d.n_headings * d.n_steer} bins per "
                             f"cell, the hierarchical CML {lattice.side} and {lattice.per_cell}")
        self.hcml = hcml
        self.discretiser = d
        """The arena's cells: node_of for the evaluation's path-length ratio."""
        self.window = window_discretiser(d, lattice)
        """The fine map's cells: relative offsets around a region's centre cell."""
        self.fine = CMLController(hcml.fine, ActionCoding(coding, self.window), options, successors)
        self.options = options
        self.stop_action = self.fine.stop_action

    @property
    def planner_successors(self) -> NDArray[np.bool_]:
        """Which fine code may follow which (saved with the checkpoint)."""
        return self.fine.planner_successors

    def reset(self) -> None:
        """Forget every robot's memory (a new episode)."""
        self.fine.reset()

    def goal_nodes(self, targets: ArrayLike) -> NDArray[np.int64]:
        """Every arena node of each target's cell (the BFS reference's goal sets)."""
        t = np.atleast_2d(np.asarray(targets, dtype=np.float64))
        per_cell = self.hcml.lattice.per_cell
        return (self._cells(t) // per_cell)[:, None] * per_cell + np.arange(per_cell)

    def subgoals(self, states: NDArray[np.float64], targets: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Each robot's window centre (x, y) and subgoal (x, y), in metres in the arena (rows with targets)."""
        lattice, d = self.hcml.lattice, self.discretiser
        here = lattice.cells_xy(self._cells(states))
        goal = lattice.cells_xy(self._cells(targets))
        region = lattice.regions(here)
        anchor = lattice.anchors(region)
        subgoal = targets[:, :2].copy()
        far = ~self.hcml.in_window(anchor, goal)
        if far.any():
            low, high = lattice.region_bounds(self.hcml.next_regions(region[far], lattice.regions(goal[far])))
            cells = np.clip(self._cell_units(subgoal[far]), low + EDGE, high - EDGE)
            subgoal[far] = cells * d.cell_size - d.arena_size / 2.0
        return (anchor + 0.5) * d.cell_size - d.arena_size / 2.0, subgoal

    def act(self, states: ArrayLike, targets: ArrayLike, action_mask: ArrayLike | None = None) -> NDArray[np.int64]:
        """One env action per robot (B,), as :meth:`CMLController.act`: NaN targets stop."""
        s = np.atleast_2d(np.asarray(states, dtype=np.float64))
        t = np.atleast_2d(np.asarray(targets, dtype=np.float64))
        rows = np.isfinite(t).all(axis=1)
        local_s, local_t = s.copy(), np.full_like(t, np.nan)
        if rows.any():
            centre, subgoal = self.subgoals(s[rows], t[rows])
            local_s[rows, :2] -= centre
            local_t[rows] = subgoal - centre
        return self.fine.act(local_s, local_t, action_mask)

    def _cells(self, xy: NDArray[np.float64]) -> NDArray[np.int64]:
        """Arena node (heading bin 0) of each row's x, y: its cell times the bins per cell."""
        padded = np.zeros((len(xy), 4))
        padded[:, :2] = xy[:, :2]
        return self.discretiser.nodes(padded)

    def _cell_units(self, xy: NDArray[np.float64]) -> NDArray[np.float64]:
        """x, y in cells from the arena's lower-left corner."""
        return (xy[:, :2] + self.discretiser.arena_size / 2.0) / self.discretiser.cell_size
