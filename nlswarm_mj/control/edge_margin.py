"""Hysteresis at bin edges: a robot just across a cell or heading-bin edge has not yet left its node.

Why. With the hold a robot decides again the period its node changes, so every decision is taken
right at a bin edge, and the move the CML then picks often leads straight back across it: a
bicycle that reversed into the next cell steers forward into the cell it came from, one that
steered into the next heading bin steers back out of it (the MuJoCo bicycle, dev seed 78: 0.33
such out-and-back hops per shortest-path hop; BENCHMARKS.md, "MuJoCo bicycles: hysteresis at bin
edges, measured and not shipped"). With a margin the robot keeps its
held motion until it is ``fraction`` of a bin past the edge of the node where its hold began, so
it decides inside the new node, and a move back must travel the margin before it counts again.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.discretise import Discretiser


class EdgeMargin:
    """Which robots are still within a margin of a given node's bins (position cell and heading bin).

    Args:
        discretiser: the robots' node layout.
        fraction: the margin as a fraction of a bin: ``fraction * cell_size`` metres past a cell
            edge and ``fraction * 2*pi / n_headings`` radians past a heading-bin edge.

    Raises:
        ValueError: ``fraction`` outside (0, 0.5).
    """

    def __init__(self, discretiser: Discretiser, fraction: float) -> None:
        if not 0.0 < fraction < 0.5:
            raise ValueError(f"edge margin must be a fraction of a bin in (0, 0.5), got {fraction!r}")
        self.discretiser = discretiser
        self.margin_m = fraction * discretiser.cell_size
        self.heading_width = 2.0 * np.pi / discretiser.n_headings
        self.margin_rad = fraction * self.heading_width
        self.per_cell = discretiser.n_headings * discretiser.n_steer

    def near(self, states: NDArray[np.float64], nodes: NDArray[np.int64], current: NDArray[np.int64]) -> NDArray[np.bool_]:
        """Per row, whether ``states`` (x, y[, theta]), whose node is ``current``, lies within the margin of
        ``nodes``'s cell and heading bin, i.e. no farther than the margin outside either, in the same steering
        bin (False where a node is −1: no node yet)."""
        d = self.discretiser
        known = nodes >= 0
        node = np.where(known, nodes, 0)
        cell, rest = np.divmod(node, self.per_cell)
        iy, ix = np.divmod(cell, d.n_side)
        half, top = d.arena_size / 2.0, d.n_side - 1
        # the outermost cells reach beyond the arena (the discretiser clamps points outside into them)
        bins = np.stack([ix, iy], axis=1)
        low = np.where(bins == 0, -np.inf, -half + bins * d.cell_size)
        high = np.where(bins == top, np.inf, -half + (bins + 1) * d.cell_size)
        outside = np.maximum(low - states[:, :2], states[:, :2] - high).max(axis=1)
        near = known & (outside <= self.margin_m) & (current % d.n_steer == node % d.n_steer)
        if d.agent_type != "holonomic":
            centre = (rest // d.n_steer) * self.heading_width
            off = np.abs((states[:, 2] - centre + np.pi) % (2.0 * np.pi) - np.pi)  # from the bin's centre
            near &= off <= 0.5 * self.heading_width + self.margin_rad
        return near
