"""Pure-graph worlds: a transition table to train and measure a CML without any simulator.

A world is a table ``next_node = table[node, action]`` with −1 where the action does not exist at
that node (the mask the CML gets). Builders make the graphs the tests and the benchmark use:
a 2D grid with four moves, random connected graphs like the CML paper's notebook (one action code
per directed edge), and an (x, y, heading) lattice with forward/backward/turns, whose action codes
can be heading-conditioned (``heading * 4 + move``) as the non-holonomic robots need.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

ActFn = Callable[[NDArray[np.int64], NDArray[np.int64], NDArray[np.int8]], NDArray[np.int64]]
"""A policy for many agents: (nodes (B,), goal node sets (B, k), mask (B, n_actions)) -> actions (B,)."""


class GraphWorld:
    """Deterministic graph: ``step`` follows the table, ``mask`` says which actions exist.

    Args:
        table: int array (n_states, n_actions); entry = next node, −1 = action unavailable there.

    Raises:
        ValueError: the table is not 2-D, or holds nodes outside [−1, n_states).
    """

    def __init__(self, table: ArrayLike) -> None:
        t = np.asarray(table)
        if t.ndim != 2 or t.size == 0 or not np.issubdtype(t.dtype, np.integer):
            raise ValueError(
                f"table must be a non-empty 2-D int array, got shape {t.shape} {t.dtype}"
            )
        if t.min() < -1 or t.max() >= t.shape[0]:
            raise ValueError(
                f"table entries must be in [-1, {t.shape[0]}), got [{t.min()}, {t.max()}]"
            )
        if not (t >= 0).any(axis=1).all():
            dead = np.flatnonzero(~(t >= 0).any(axis=1))[:5].tolist()
            raise ValueError(f"nodes {dead} have no available action; every node needs one")
        self.table: NDArray[np.int64] = t.astype(np.int64)

    @property
    def n_states(self) -> int:
        """Number of nodes."""
        return self.table.shape[0]

    @property
    def n_actions(self) -> int:
        """Number of action codes."""
        return self.table.shape[1]

    def mask(self, nodes: ArrayLike) -> NDArray[np.int8]:
        """Available actions per node, shape (B, n_actions), 1 = available (PettingZoo's convention)."""
        return (self.table[np.asarray(nodes)] >= 0).astype(np.int8)

    def step(self, nodes: ArrayLike, actions: ArrayLike) -> NDArray[np.int64]:
        """Next node of each agent.

        Raises:
            ValueError: an action is not available at its node.
        """
        n, a = np.asarray(nodes), np.asarray(actions)
        nxt = self.table[n, a]
        if (nxt < 0).any():
            i = int(np.flatnonzero(nxt < 0)[0])
            raise ValueError(f"action {int(a[i])} is not available at node {int(n[i])}")
        return nxt


@dataclass(frozen=True)
class Rollout:
    """What happened to each agent in :func:`rollout`."""

    reached: NDArray[np.bool_]
    """Whether the agent reached its goal set within the step cap."""
    steps: NDArray[np.int64]
    """Steps taken (up to arrival, or the cap)."""
    final_nodes: NDArray[np.int64]
    """Node where each agent ended."""


def rollout(
    world: GraphWorld, act: ActFn, starts: ArrayLike, goals: ArrayLike, max_steps: int
) -> Rollout:
    """Run all agents at once towards their goals; an agent stops when it enters its goal set.

    Args:
        world: the graph.
        act: the policy (all agents each step; arrived agents' choices are ignored).
        starts: start node per agent, shape (B,).
        goals: goal node per agent (B,) or a set of acceptable goal nodes per agent (B, k).
        max_steps: step cap per agent.
    """
    nodes = np.asarray(starts, dtype=np.int64).copy()
    goal_sets = _goal_sets(goals, len(nodes))
    reached = (nodes[:, None] == goal_sets).any(axis=1)
    steps = np.zeros(len(nodes), dtype=np.int64)
    for _ in range(max_steps):
        if reached.all():
            break
        actions = np.asarray(act(nodes, goal_sets, world.mask(nodes)))
        moving = ~reached
        nodes[moving] = world.step(nodes[moving], actions[moving])
        steps[moving] += 1
        reached |= (nodes[:, None] == goal_sets).any(axis=1)
    return Rollout(reached=reached, steps=steps, final_nodes=nodes)


def _goal_sets(goals: ArrayLike, batch: int) -> NDArray[np.int64]:
    g = np.asarray(goals, dtype=np.int64)
    g = g[:, None] if g.ndim == 1 else g
    if g.ndim != 2 or g.shape[0] != batch:
        raise ValueError(
            f"goals must have shape ({batch},) or ({batch}, k), got {np.asarray(goals).shape}"
        )
    return g


# ---- builders ------------------------------------------------------------------------------------

GRID_MOVES: tuple[str, ...] = ("up", "down", "left", "right")
"""Action names of :func:`grid_world`, in index order (the holonomic agent's Table I actions)."""


def grid_world(width: int, height: int) -> GraphWorld:
    """A width × height grid, node ``y * width + x``, moves up (+y), down, left (−x), right.

    Moves off the grid are unavailable (−1), as a lidar-gated wall would be.
    """
    if width < 1 or height < 1:
        raise ValueError(f"grid needs width, height >= 1, got {width} x {height}")
    x, y = np.meshgrid(np.arange(width), np.arange(height))
    x, y = x.ravel(), y.ravel()
    table = np.full((width * height, 4), -1, dtype=np.int64)
    for a, (dx, dy) in enumerate(((0, 1), (0, -1), (-1, 0), (1, 0))):
        nx, ny = x + dx, y + dy
        inside = (nx >= 0) & (nx < width) & (ny >= 0) & (ny < height)
        table[inside, a] = ny[inside] * width + nx[inside]
    return GraphWorld(table)


def random_graph_world(n_nodes: int = 32, mean_degree: float = 3.0, *, seed: int) -> GraphWorld:
    """A random connected undirected graph with one action code per directed edge.

    As in the CML paper's random-graph experiments, an action means "take this edge", so the
    graph has 2 × n_edges action codes and each node permits only its own out-edges. Connected by
    construction: a random spanning tree, then random extra edges up to ``mean_degree``.

    Args:
        n_nodes: number of nodes, >= 2.
        mean_degree: target mean number of neighbours, in [2 (n−1)/n, n − 1].
        seed: seed of the numpy Generator that draws the graph.
    """
    if n_nodes < 2:
        raise ValueError(f"n_nodes must be >= 2, got {n_nodes}")
    n_edges = round(mean_degree * n_nodes / 2)
    if not n_nodes - 1 <= n_edges <= n_nodes * (n_nodes - 1) // 2:
        raise ValueError(
            f"mean_degree {mean_degree} gives {n_edges} edges; a connected simple graph of "
            f"{n_nodes} nodes has {n_nodes - 1} to {n_nodes * (n_nodes - 1) // 2}"
        )
    rng = np.random.default_rng(seed)
    order = rng.permutation(n_nodes)
    edges = {tuple(sorted((int(order[i]), int(order[rng.integers(i)])))) for i in range(1, n_nodes)}
    while len(edges) < n_edges:
        u, v = rng.choice(n_nodes, size=2, replace=False)
        edges.add((int(min(u, v)), int(max(u, v))))
    directed = sorted(edges) + sorted((v, u) for u, v in edges)
    table = np.full((n_nodes, len(directed)), -1, dtype=np.int64)
    for code, (u, v) in enumerate(directed):
        table[u, code] = v
    return GraphWorld(table)


LATTICE_MOVES: tuple[str, ...] = ("forward", "backward", "rotate_left", "rotate_right")
"""Motion primitives of :class:`HeadingLattice`, in index order (the tank's Table I actions)."""


class HeadingLattice:
    """An (x, y, heading) lattice: a tank-like robot that drives along its heading or turns in place.

    Node ``(y * width + x) * n_headings + h``; heading h points at angle 2πh / n_headings
    (h = 0 is +x); forward/backward move one cell along/against it (rounded to the grid for
    8 headings), rotate_left/right change h by ±1. Moves off the lattice are unavailable.

    Args:
        width, height: cells along x and y.
        n_headings: heading bins, 4 or 8.
        heading_conditioned: if True, action code ``h * 4 + move`` (4 · n_headings codes, only the
            current heading's four permitted); if False, the plain four codes the paper used.
    """

    def __init__(
        self, width: int, height: int, n_headings: int = 4, *, heading_conditioned: bool = True
    ) -> None:
        if n_headings not in (4, 8):
            raise ValueError(f"n_headings must be 4 or 8, got {n_headings}")
        if width < 1 or height < 1:
            raise ValueError(f"lattice needs width, height >= 1, got {width} x {height}")
        self.width, self.height, self.n_headings = width, height, n_headings
        self.heading_conditioned = heading_conditioned
        n_moves = len(LATTICE_MOVES)
        n_codes = n_moves * n_headings if heading_conditioned else n_moves
        table = np.full((width * height * n_headings, n_codes), -1, dtype=np.int64)
        for y in range(height):
            for x in range(width):
                for h in range(n_headings):
                    angle = 2 * np.pi * h / n_headings
                    dx, dy = int(np.rint(np.cos(angle))), int(np.rint(np.sin(angle)))
                    targets = (
                        (x + dx, y + dy, h),
                        (x - dx, y - dy, h),
                        (x, y, (h + 1) % n_headings),
                        (x, y, (h - 1) % n_headings),
                    )
                    for move, (tx, ty, th) in enumerate(targets):
                        if 0 <= tx < width and 0 <= ty < height:
                            code = h * n_moves + move if heading_conditioned else move
                            table[self.node(x, y, h), code] = self.node(tx, ty, th)
        self.world = GraphWorld(table)

    def node(self, x: int, y: int, heading: int) -> int:
        """Node index of a pose."""
        return (y * self.width + x) * self.n_headings + heading

    def cell_nodes(self, cells: ArrayLike) -> NDArray[np.int64]:
        """Goal sets "this cell, any heading": (B, n_headings) nodes for cell indices y * width + x."""
        c = np.asarray(cells, dtype=np.int64)
        return c[:, None] * self.n_headings + np.arange(self.n_headings)[None, :]
