"""Observation -> graph node: the discrete state space on which a CML learns its cognitive map.

A CML is a graph learner: each node is one cell of the robot's configuration space, one-hot
encoded. What a cell must contain depends on what the robot's actions depend on:

- holonomic: the position grid only (its actions ignore its heading);
- tank: position × heading (its "forward" depends on the heading);
- bicycle: position × heading, × steering angle bins when ``n_steer > 1``.

Positions cover the square arena (centred on the origin) with square cells of ``cell_size``;
headings are ``n_headings`` bins centred on 0, 2*pi/n, ...; steering angles are ``n_steer``
equal bins over ±``agents.BICYCLE_MAX_STEER``. Points outside the arena fall into the edge cells.

Node index, row-major: ``((iy * n_side + ix) * n_headings + ih) * n_steer + is``.

An observation and a pose share their first components (x, y, then theta and steer where the
type has them, see ``agents.SPECS``), so ``node`` accepts either.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nlswarm_mj.agents import AGENT_TYPES, BICYCLE_MAX_STEER

_FEW = 64
"""Up to this many rows :meth:`Discretiser.nodes` works row by row in Python (fewer steps than numpy's calls)."""


class Discretiser:
    """Map robot states to node indices and back, for one agent type.

    Args:
        agent_type: ``holonomic``, ``tank`` or ``bicycle``.
        arena_size: side of the square arena (m).
        cell_size: side of one position cell (m); ``arena_size`` must be a whole multiple of it.
        n_headings: heading bins (tank and bicycle; ignored for holonomic).
        n_steer: steering bins (bicycle only; 1 = steering not part of the node).

    Raises:
        ValueError: unknown type, non-positive sizes, arena not a multiple of the cell, fewer than
            one bin, or steering bins for a robot without steering.
    """

    def __init__(
        self,
        agent_type: str,
        arena_size: float,
        cell_size: float = 0.5,
        n_headings: int = 8,
        n_steer: int = 1,
    ) -> None:
        if agent_type not in AGENT_TYPES:
            raise ValueError(
                f"unknown agent type {agent_type!r}; allowed: {', '.join(AGENT_TYPES)}"
            )
        if not arena_size > 0 or not cell_size > 0:
            raise ValueError(
                f"arena_size and cell_size must be > 0 m, got {arena_size}, {cell_size}"
            )
        if cell_size > arena_size:
            raise ValueError(f"cell_size {cell_size} m is larger than the arena ({arena_size} m)")
        ratio = arena_size / cell_size
        n_side = round(ratio)
        if abs(ratio - n_side) > 1e-6 * max(1.0, ratio):
            lower, upper = arena_size / math.ceil(ratio), arena_size / max(1, math.floor(ratio))
            raise ValueError(
                f"arena_size {arena_size} m is not a whole multiple of cell_size {cell_size} m; "
                f"nearby cell sizes that fit: {lower:g} m or {upper:g} m"
            )
        for name, value in (("n_headings", n_headings), ("n_steer", n_steer)):
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name} must be a whole number >= 1, got {value!r}")
        if n_steer > 1 and agent_type != "bicycle":
            raise ValueError(
                f"n_steer={n_steer} needs a steered robot; only 'bicycle' has steering, not {agent_type!r}"
            )
        self.agent_type = agent_type
        self.arena_size = float(arena_size)
        self.cell_size = float(cell_size)
        self.n_side = int(n_side)
        """Position cells along each axis."""
        self.n_headings = int(n_headings) if agent_type != "holonomic" else 1
        self.n_steer = int(n_steer)
        self.n_nodes = self.n_side * self.n_side * self.n_headings * self.n_steer
        """Number of graph nodes (the one-hot length)."""
        self._heading_width = 2.0 * np.pi / self.n_headings
        self._steer_width = 2.0 * BICYCLE_MAX_STEER / self.n_steer
        self._dims = 2 + (agent_type != "holonomic") + (agent_type == "bicycle")
        self._corners = np.array([0, 1, self.n_side, self.n_side + 1]) if self.n_side > 1 else np.zeros(4, np.int64)
        """The four cells of :meth:`soft_cells` as offsets from the lower-left one."""

    def nodes(self, states: ArrayLike) -> NDArray[np.int64]:
        """Node index of each row of ``states`` (M×k: x, y[, theta[, steer]] — observations or poses).

        Raises:
            ValueError: too few columns for this type's node, or non-finite values.
        """
        s = states if type(states) is np.ndarray and states.dtype == np.float64 and states.ndim == 2 else np.atleast_2d(
            np.asarray(states, dtype=np.float64))  # the controller's arrays pass as they are
        need = 3 if self.agent_type != "holonomic" else 2
        if s.ndim != 2 or s.shape[1] < need:
            raise ValueError(
                f"{self.agent_type} states need at least {need} columns (x, y, theta), got shape {s.shape}"
            )
        used = s[:, : need + (self.n_steer > 1 and s.shape[1] > 3)]
        if self.n_steer == 1 and len(s) <= _FEW:
            return self._few_nodes(used)
        if not np.isfinite(used).all():
            raise ValueError(f"states must be finite, got {used.tolist()}")
        node = self._position_cells(s)
        if self.agent_type != "holonomic":
            ih = np.round(s[:, 2] / self._heading_width).astype(np.int64) % self.n_headings
            node = node * self.n_headings + ih
        if self.n_steer > 1:
            steer = s[:, 3] if s.shape[1] > 3 else np.zeros(len(s))
            is_ = np.floor((steer + BICYCLE_MAX_STEER) / self._steer_width).astype(np.int64)
            node = node * self.n_steer + np.clip(is_, 0, self.n_steer - 1)
        return node

    def _few_nodes(self, used: NDArray[np.float64]) -> NDArray[np.int64]:
        """:meth:`nodes` of a few rows (x, y[, theta]) without steering bins, row by row in Python: a tank period's ten
        robots cost some fifteen numpy calls in the array form, about 40 µs, several times this loop. The same IEEE
        operations: ``(v + half) / cell`` in float64, ``floor`` then the clamp to the edge cells, and the heading
        bin as ``round`` (half to even, as ``np.round``) of ``theta / width`` modulo the bins (floored, as numpy's
        integer ``%``)."""
        half, cell, top, side, floor = self.arena_size / 2.0, self.cell_size, self.n_side - 1, self.n_side, math.floor
        width, bins = self._heading_width, self.n_headings
        rows = used.tolist()
        try:  # floor and round of a NaN or an infinity raise: a state that is not finite
            if used.shape[1] > 2:
                out = [(min(max(floor((y + half) / cell), 0), top) * side + min(max(floor((x + half) / cell), 0), top))
                       * bins + round(theta / width) % bins for x, y, theta in rows]
            else:
                out = [min(max(floor((y + half) / cell), 0), top) * side + min(max(floor((x + half) / cell), 0), top)
                       for x, y in rows]
        except (ValueError, OverflowError):
            raise ValueError(f"states must be finite, got {rows}") from None
        return np.array(out, dtype=np.int64)

    def soft_nodes(self, states: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """A population code of each state over the four nearest cell centres (bilinear weights).

        The one-hot node says only which cell a robot is in; this code also says where in the
        cell, so a CML read out through it (s = W_q o with this soft o) changes smoothly with the
        position. Heading and steering bins are those of :meth:`nodes`. Outside the outermost
        cell centres the weights clamp to the edge cells.

        Returns:
            nodes (M×4) and weights (M×4, each row summing to 1).
        """
        s = np.atleast_2d(np.asarray(states, dtype=np.float64))
        per_cell = self.n_headings * self.n_steer
        rest = self.nodes(s) % per_cell
        cells, weights = self.soft_cells(s)
        return cells * per_cell + rest[:, None], weights

    def position_cells(self, xy: ArrayLike) -> NDArray[np.int64]:
        """Position-cell index ``iy * n_side + ix`` of each row's x, y (a node without its heading and steering bins).

        Raises:
            ValueError: non-finite x or y.
        """
        s = self._finite_xy(xy)
        return self._position_cells(s)

    def soft_cells(self, xy: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """The four position cells (M×4) and bilinear weights (M×4) of :meth:`soft_nodes`, from x, y alone.

        Raises:
            ValueError: non-finite x or y.
        """
        return self._soft_cells(self._finite_xy(xy))

    def _soft_cells(self, s: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """:meth:`soft_cells` of finite rows (x, y first)."""
        half = self.arena_size / 2.0
        u = np.minimum(np.maximum((s[:, :2] + half) / self.cell_size - 0.5, 0.0), self.n_side - 1.0)
        low = np.minimum(np.floor(u), max(self.n_side - 2, 0)).astype(np.int64)
        frac = u - low  # fx, fy
        # the corners (x0, y0), (x1, y0), (x0, y1), (x1, y1) as fixed offsets from the first (x1 = x0 + 1 when
        # n_side > 1), and the weights (1 - fx)(1 - fy), fx(1 - fy), (1 - fx)fy, fx fy as one outer product
        # per row: the values of four stacked terms, in a few calls instead of some twenty
        cells = (low[:, 1] * self.n_side + low[:, 0])[:, None] + self._corners
        g = np.concatenate([1 - frac, frac], axis=1).reshape(-1, 2, 2)  # [row, (1 - f, f), (x, y)]
        weights = (g[:, :, None, 1] * g[:, None, :, 0]).reshape(-1, 4)
        return cells, weights

    def _finite_xy(self, xy: ArrayLike) -> NDArray[np.float64]:
        s = xy if type(xy) is np.ndarray and xy.dtype == np.float64 and xy.ndim == 2 else np.atleast_2d(
            np.asarray(xy, dtype=np.float64))  # the controller's arrays pass as they are
        if s.ndim != 2 or s.shape[1] < 2:
            raise ValueError(f"positions need at least 2 columns (x, y), got shape {s.shape}")
        if not np.isfinite(s[:, :2]).all():
            raise ValueError(f"states must be finite, got {s[:, :2].tolist()}")
        return s

    def _position_cells(self, s: NDArray[np.float64]) -> NDArray[np.int64]:
        """``iy * n_side + ix`` of finite rows (x, y first); np.minimum/np.maximum: np.clip's values, less overhead."""
        half, top = self.arena_size / 2.0, self.n_side - 1
        i = np.minimum(np.maximum(np.floor((s[:, :2] + half) / self.cell_size), 0), top).astype(np.int64)  # ix, iy
        return i[:, 1] * self.n_side + i[:, 0]

    def node(self, state: ArrayLike) -> int:
        """Node index of one observation or pose (x, y[, theta[, steer]] first)."""
        return int(self.nodes(np.asarray(state, dtype=np.float64).reshape(1, -1))[0])

    def cell(self, node: int) -> tuple[int, ...]:
        """Bin indices of ``node``: (ix, iy) for holonomic, (ix, iy, ih) tank, (ix, iy, ih, is) bicycle.

        Raises:
            ValueError: a node outside 0..n_nodes-1.
        """
        if not isinstance(node, (int, np.integer)) or not 0 <= node < self.n_nodes:
            raise ValueError(f"node must be an integer in 0..{self.n_nodes - 1}, got {node!r}")
        rest, is_ = divmod(int(node), self.n_steer)
        pos, ih = divmod(rest, self.n_headings)
        iy, ix = divmod(pos, self.n_side)
        return {2: (ix, iy), 3: (ix, iy, ih), 4: (ix, iy, ih, is_)}[self._dims]

    def centre(self, node: int) -> tuple[float, ...]:
        """Centre of ``node``'s cell: (x, y, theta) — theta 0.0 for holonomic — plus steer for bicycle."""
        bins = self.cell(node)
        half = self.arena_size / 2.0
        x = -half + (bins[0] + 0.5) * self.cell_size
        y = -half + (bins[1] + 0.5) * self.cell_size
        if self.agent_type == "holonomic":
            return (x, y, 0.0)
        theta = float((bins[2] * self._heading_width + np.pi) % (2.0 * np.pi) - np.pi)
        if self.agent_type == "tank":
            return (x, y, theta)
        steer = -BICYCLE_MAX_STEER + (bins[3] + 0.5) * self._steer_width
        return (x, y, theta, float(steer))

    def centres(self) -> NDArray[np.float64]:
        """Centres of all nodes, n_nodes × k (k = len of :meth:`centre`'s tuple), in node order."""
        return np.array([self.centre(n) for n in range(self.n_nodes)], dtype=np.float64)

    def one_hot(self, nodes: ArrayLike) -> NDArray[np.float32]:
        """One-hot rows (…×n_nodes, float32) of node indices: the CML's observation vector."""
        idx = np.asarray(nodes, dtype=np.int64)
        if ((idx < 0) | (idx >= self.n_nodes)).any():
            raise ValueError(f"node indices must be in 0..{self.n_nodes - 1}, got {idx.tolist()}")
        out = np.zeros(idx.shape + (self.n_nodes,), dtype=np.float32)
        np.put_along_axis(out, idx[..., None], 1.0, axis=-1)
        return out
