"""A hierarchical Cognitive Map Learner: a coarse map over regions, a fine map over a local window.

A flat CML over the cells of a large arena has one node per cell (and heading): its exploration
and its training grow with the area. Two ideas make both independent of it:

* **Regions.** The cells are tiled into square blocks of ``block`` × ``block`` cells, the regions.
  A *coarse* CML has one node per region and four actions, "head for the neighbour region to the
  east / north / west / south". It is learned, with the paper's rules, from the region crossings
  seen in the ordinary exploration data: a transition whose start and end cells lie in different
  regions is a transition (region, direction, next region). Its map has (side / block)² nodes, so
  it stays small, and planning on it picks which neighbour region to head for next.
* **A translation-invariant window.** A floor looks the same everywhere, so "one cell east" is the
  same step wherever a robot is. A *fine* CML is learned over a window of (2 r + 1)² relative cell
  offsets (× the heading and steering bins of a cell): every exploration transition, wherever in
  the arena it happened, is placed at a random position of the window (same displacement, same
  action, same heading bins), so one window map serves every place of every arena. The robot plans
  its moves on it toward a subgoal inside the window: the goal itself when it lies in the window,
  otherwise the point of the next region (the coarse plan's pick) nearest to the goal.

Both levels are plain :class:`~cml.model.CognitiveMapLearner` maps trained with eqs. 1-5; this
module knows only cells, regions and window offsets (numpy/torch), not robots.

Node layout, shared with the robot-side discretiser: ``node = cell * per_cell + rest`` where
``cell = iy * side + ix`` and ``rest`` enumerates the heading (and steering) bins of the cell;
a window node is ``(wy * width + wx) * per_cell + rest`` with ``width = 2 r + 1``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray

from cml.graphs import GraphWorld
from cml.model import CognitiveMapLearner, winner_take_all
from cml.reference import graph_from_transitions
from cml.replay import ReplayBuffer
from cml.train import TrainConfig, TrainLog, graph_evaluator, train

DIRECTIONS: tuple[tuple[int, int], ...] = ((1, 0), (0, 1), (-1, 0), (0, -1))
"""The coarse actions: the (dx, dy) of the neighbour region to head for (east, north, west, south)."""


@dataclass(frozen=True)
class RegionLattice:
    """Cells of a square arena tiled into regions, and the local window the fine map covers.

    Args:
        side: cells along each axis of the arena.
        per_cell: nodes per cell (heading × steering bins; 1 for a holonomic robot).
        block: cells along each axis of a region; must divide ``side``.
        window_radius: cells from the window's centre to its edge. The window is centred on the
            centre cell of the robot's region; ``block + block // 2`` (the default when None) makes
            it cover that region and its eight neighbours, so a subgoal in a neighbour region is
            always inside it.

    Raises:
        ValueError: sizes below 1, a block that does not divide the side, or a window too small to
            hold the neighbour regions.
    """

    side: int
    per_cell: int
    block: int
    window_radius: int | None = None

    def __post_init__(self) -> None:
        for name in ("side", "per_cell", "block"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name} must be a whole number >= 1, got {value!r}")
        if self.side % self.block:
            fits = [b for b in range(1, self.side + 1) if self.side % b == 0]
            raise ValueError(f"a region of {self.block} cells does not tile {self.side} cells; blocks that do: {fits}")
        if self.window_radius is None:
            object.__setattr__(self, "window_radius", self.block + self.block // 2)
        if self.window_radius < self.block + self.block // 2:
            raise ValueError(f"window_radius must be >= {self.block + self.block // 2} cells (the region and its "
                             f"neighbours) for blocks of {self.block}, got {self.window_radius}")

    @property
    def regions_per_side(self) -> int:
        """Regions along each axis."""
        return self.side // self.block

    @property
    def n_regions(self) -> int:
        """Nodes of the coarse map."""
        return self.regions_per_side**2

    @property
    def width(self) -> int:
        """Cells along each axis of the window (2 r + 1)."""
        return 2 * self.window_radius + 1

    @property
    def n_window_nodes(self) -> int:
        """Nodes of the fine map."""
        return self.width**2 * self.per_cell

    def cells_xy(self, nodes: ArrayLike) -> NDArray[np.int64]:
        """(ix, iy) of each arena node's cell, shape (B, 2)."""
        cell = np.asarray(nodes, dtype=np.int64) // self.per_cell
        return np.stack([cell % self.side, cell // self.side], axis=-1)

    def regions(self, cells_xy: ArrayLike) -> NDArray[np.int64]:
        """Coarse node of each (ix, iy) cell."""
        c = np.asarray(cells_xy, dtype=np.int64) // self.block
        return c[..., 1] * self.regions_per_side + c[..., 0]

    def anchors(self, regions: ArrayLike) -> NDArray[np.int64]:
        """(ix, iy) of the centre cell of each region: where its window is centred."""
        r = np.asarray(regions, dtype=np.int64)
        n = self.regions_per_side
        return np.stack([r % n, r // n], axis=-1) * self.block + self.block // 2

    def region_bounds(self, regions: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """First and one-past-last cell (ix, iy) of each region, shapes (B, 2)."""
        low = self.anchors(regions) - self.block // 2
        return low, low + self.block

    def region_transitions(
        self, nodes: ArrayLike, next_nodes: ArrayLike
    ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
        """The coarse map's data: (region, direction, next region) of every transition that crossed
        into a 4-neighbour region (a move through a region's corner is no coarse action, dropped)."""
        start, end = self.regions(self.cells_xy(nodes)), self.regions(self.cells_xy(next_nodes))
        n = self.regions_per_side
        step = np.stack([end % n - start % n, end // n - start // n], axis=-1)
        direction = np.full(len(start), -1, dtype=np.int64)
        for a, d in enumerate(DIRECTIONS):
            direction[(step == d).all(axis=1)] = a
        keep = direction >= 0
        return start[keep], direction[keep], end[keep]

    def window_transitions(
        self, nodes: ArrayLike, next_nodes: ArrayLike, *, seed: int
    ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_]]:
        """Each transition placed at a random position of the window (the fine map's data).

        The displacement and the heading/steering bins of start and end are kept; the start cell
        is drawn uniformly among the window cells from which the end stays inside the window.

        Returns:
            window start nodes, window end nodes, and which transitions were kept (a move longer
            than the window is dropped), so the caller can select the matching actions.
        """
        n, m = np.asarray(nodes, dtype=np.int64), np.asarray(next_nodes, dtype=np.int64)
        step = self.cells_xy(m) - self.cells_xy(n)
        low, high = np.maximum(0, -step), self.width - np.maximum(0, step)
        keep = (high > low).all(axis=1)
        rng = np.random.default_rng(seed)
        start = low[keep] + np.floor(rng.random(low[keep].shape) * (high - low)[keep]).astype(np.int64)
        end = start + step[keep]
        return self.window_nodes(start, n[keep]), self.window_nodes(end, m[keep]), keep

    def window_nodes(self, window_xy: ArrayLike, arena_nodes: ArrayLike) -> NDArray[np.int64]:
        """Window node of window cell (wx, wy) with the heading/steering bins of ``arena_nodes``."""
        w = np.asarray(window_xy, dtype=np.int64)
        rest = np.asarray(arena_nodes, dtype=np.int64) % self.per_cell
        return (w[..., 1] * self.width + w[..., 0]) * self.per_cell + rest


class HierarchicalCML:
    """The two maps of one arena and how they plan together.

    Args:
        lattice: the cells, regions and window.
        coarse: CML over ``lattice.n_regions`` nodes with one action per :data:`DIRECTIONS`.
        fine: CML over ``lattice.n_window_nodes`` nodes with the robot's action codes.
        coarse_edges: bool (n_regions, 4), which region crossings the exploration saw (the coarse
            gate: a region plans only toward neighbours it was seen to reach).

    Raises:
        ValueError: a map or the edge table does not fit the lattice, or a region with no edge.
    """

    def __init__(self, lattice: RegionLattice, coarse: CognitiveMapLearner, fine: CognitiveMapLearner,
                 coarse_edges: ArrayLike) -> None:
        edges = np.asarray(coarse_edges, dtype=bool)
        expected = {"coarse": ((coarse.n_states, coarse.n_actions), (lattice.n_regions, len(DIRECTIONS))),
                    "coarse_edges": (edges.shape, (lattice.n_regions, len(DIRECTIONS))),
                    "fine": ((fine.n_states,), (lattice.n_window_nodes,))}
        for name, (got, need) in expected.items():
            if tuple(got) != need:
                raise ValueError(f"{name} has shape {tuple(got)}, the lattice needs {need}")
        if not edges.any(axis=1).all():
            lonely = np.flatnonzero(~edges.any(axis=1))[:5].tolist()
            raise ValueError(f"regions {lonely} have no crossing in the data; explore more (or use larger regions)")
        self.lattice = lattice
        self.coarse = coarse
        self.fine = fine
        self.coarse_edges = edges

    def next_regions(self, regions: ArrayLike, goal_regions: ArrayLike) -> NDArray[np.int64]:
        """The neighbour region each robot heads for: eq. 5 on the coarse map, gated by the seen edges.

        A robot already in its goal region keeps it.
        """
        r, g = np.asarray(regions, dtype=np.int64), np.asarray(goal_regions, dtype=np.int64)
        out = r.copy()
        away = r != g
        if away.any():
            utilities = self.coarse.utilities(r[away], g[away])
            direction = winner_take_all(utilities, torch.as_tensor(self.coarse_edges[r[away]]))
            n = self.lattice.regions_per_side
            step = np.asarray(DIRECTIONS, dtype=np.int64)[direction]
            out[away] = (r[away] // n + step[:, 1]) * n + r[away] % n + step[:, 0]
        return out

    def in_window(self, anchors: ArrayLike, cells_xy: ArrayLike) -> NDArray[np.bool_]:
        """Whether each cell lies inside the window centred on its anchor cell."""
        offset = np.abs(np.asarray(cells_xy, dtype=np.int64) - np.asarray(anchors, dtype=np.int64))
        return (offset <= self.lattice.window_radius).all(axis=-1)


def coarse_edges_from(regions: ArrayLike, directions: ArrayLike, n_regions: int) -> NDArray[np.bool_]:
    """(n_regions, 4) bool: which (region, direction) crossings occur in the data."""
    edges = np.zeros((n_regions, len(DIRECTIONS)), dtype=bool)
    edges[np.asarray(regions, dtype=np.int64), np.asarray(directions, dtype=np.int64)] = True
    return edges


def train_coarse(lattice: RegionLattice, nodes: ArrayLike, next_nodes: ArrayLike, config: TrainConfig,
                 progress: bool = False) -> tuple[CognitiveMapLearner, NDArray[np.bool_], TrainLog]:
    """Learn the coarse map from arena transitions: their region crossings, eqs. 3-4, early stopping on
    the region graph the crossings revealed (hops left after 64 walks to random goal regions).

    Returns:
        The coarse CML, its edge table (:func:`coarse_edges_from`) and the training log.

    Raises:
        ValueError: no transition crosses a region border.
    """
    regions, directions, next_regions = lattice.region_transitions(nodes, next_nodes)
    if len(regions) == 0:
        raise ValueError("the exploration crossed no region border; explore more or use smaller regions")
    model = config.new_model(lattice.n_regions, len(DIRECTIONS))
    table = graph_from_transitions(regions, directions, next_regions, lattice.n_regions, len(DIRECTIONS))
    evaluate = graph_evaluator(GraphWorld(table), 64, 4 * lattice.regions_per_side, seed=config.seed + 1)
    log = train(model, transition_buffer(regions, directions, next_regions, config.seed), evaluate, config, progress)
    return model, coarse_edges_from(regions, directions, lattice.n_regions), log


def transition_buffer(nodes: ArrayLike, actions: ArrayLike, next_nodes: ArrayLike, seed: int) -> ReplayBuffer:
    """A replay buffer holding exactly these transitions."""
    buffer = ReplayBuffer(len(np.asarray(nodes)), seed=seed)
    buffer.add(nodes, actions, next_nodes)
    return buffer
