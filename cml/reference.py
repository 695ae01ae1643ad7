"""Reference planners on the graph the data revealed: shortest path (BFS) and random actions.

They measure the CML, they do not replace it: the path-length ratio of a CML is its steps divided
by the BFS steps on the same graph, for the same start and goal.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
from numpy.typing import ArrayLike, NDArray


def graph_from_transitions(
    nodes: ArrayLike, actions: ArrayLike, next_nodes: ArrayLike, n_states: int, n_actions: int
) -> NDArray[np.int64]:
    """The transition table the data revealed: for each (node, action), the majority next node.

    Physics is noisy, so one (node, action) can lead to several nodes; the most frequent one
    (ties: the lowest index) is taken as the edge. Pairs never seen are −1.

    Returns:
        int array (n_states, n_actions).
    """
    n, a, m = (np.asarray(v, dtype=np.int64).ravel() for v in (nodes, actions, next_nodes))
    if not len(n) == len(a) == len(m):
        raise ValueError(
            f"nodes, actions, next_nodes differ in length: {len(n)}, {len(a)}, {len(m)}"
        )
    for name, v, size in (
        ("nodes", n, n_states),
        ("actions", a, n_actions),
        ("next_nodes", m, n_states),
    ):
        if len(v) and (v.min() < 0 or v.max() >= size):
            raise ValueError(f"{name} must be in [0, {size}), got range [{v.min()}, {v.max()}]")
    pair = n * n_actions + a
    counts = scipy.sparse.coo_matrix(
        (np.ones(len(pair)), (pair, m)), shape=(n_states * n_actions, n_states)
    ).tocsr()
    table = np.full(n_states * n_actions, -1, dtype=np.int64)
    seen = np.flatnonzero(np.diff(counts.indptr))
    table[seen] = np.asarray(counts[seen].argmax(axis=1)).ravel()
    return table.reshape(n_states, n_actions)


def shortest_path_lengths(
    table: ArrayLike, sources: ArrayLike | None = None
) -> NDArray[np.float64]:
    """BFS hop counts from each source to every node over the table's edges (inf = unreachable).

    Args:
        table: (n_states, n_actions) next nodes, −1 = no edge.
        sources: source nodes; None = all nodes (all pairs, fine up to a few thousand nodes).

    Returns:
        (len(sources), n_states) float array.
    """
    adjacency = _adjacency(np.asarray(table))
    idx = None if sources is None else np.asarray(sources, dtype=np.int64)
    return scipy.sparse.csgraph.shortest_path(
        adjacency, method="D", directed=True, unweighted=True, indices=idx
    )


class ShortestPathPolicy:
    """Optimal actions on a known table: step to a neighbour one hop closer to the goal set.

    Distances to each goal are computed once on the reversed graph and cached, so goals may be
    asked for on demand on large graphs.

    Args:
        table: (n_states, n_actions) next nodes, −1 = no edge (e.g. from :func:`graph_from_transitions`).
    """

    def __init__(self, table: ArrayLike) -> None:
        self.table = np.asarray(table, dtype=np.int64)
        self._reverse = _adjacency(self.table).T.tocsr()
        self._to_goal: dict[int, NDArray[np.float64]] = {}

    def distances(self, nodes: ArrayLike, goals: ArrayLike) -> NDArray[np.float64]:
        """Hops from each node to the nearest node of its goal set (goals (B,) or sets (B, k))."""
        n = np.asarray(nodes, dtype=np.int64)
        g = np.asarray(goals, dtype=np.int64)
        g = g[:, None] if g.ndim == 1 else g
        self._cache(np.unique(g))
        columns = np.stack([self._to_goal[int(v)] for v in g.ravel()]).reshape(*g.shape, -1)
        return columns.min(axis=1)[np.arange(len(n)), n]

    def act(
        self, nodes: ArrayLike, goals: ArrayLike, mask: ArrayLike | None = None
    ) -> NDArray[np.int64]:
        """For each agent, the permitted action whose next node is closest to its goal set."""
        n = np.asarray(nodes, dtype=np.int64)
        nxt = self.table[n]  # (B, n_actions)
        g = np.asarray(goals, dtype=np.int64)
        g = g[:, None] if g.ndim == 1 else g
        dist = np.stack(
            [self.distances(np.maximum(nxt[:, a], 0), g) for a in range(self.table.shape[1])],
            axis=1,
        )
        permitted = nxt >= 0 if mask is None else (nxt >= 0) & (np.asarray(mask) != 0)
        dist[~permitted] = np.inf
        return dist.argmin(axis=1).astype(np.int64)

    def _cache(self, goals: NDArray[np.int64]) -> None:
        missing = [int(v) for v in goals if int(v) not in self._to_goal]
        if missing:
            d = scipy.sparse.csgraph.shortest_path(
                self._reverse, method="D", directed=True, unweighted=True, indices=missing
            )
            self._to_goal.update({v: row for v, row in zip(missing, np.atleast_2d(d))})


class RandomPolicy:
    """Uniformly random permitted actions: the floor any planner must beat.

    Args:
        seed: seed of its own numpy Generator.
    """

    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def act(self, nodes: ArrayLike, goals: ArrayLike, mask: ArrayLike) -> NDArray[np.int64]:
        """One uniformly drawn permitted action per row of ``mask`` (nodes and goals are ignored)."""
        m = np.asarray(mask) != 0
        if not m.any(axis=1).all():
            raise ValueError("some agents have no permitted action in the mask")
        keys = np.where(m, self.rng.random(m.shape), -1.0)
        return keys.argmax(axis=1).astype(np.int64)


def _adjacency(table: NDArray[np.int64]) -> scipy.sparse.csr_matrix:
    """Sparse node→node adjacency (1 per edge, self-loops dropped) of a transition table."""
    src, act = np.nonzero(table >= 0)
    dst = table[src, act]
    keep = src != dst
    n = table.shape[0]
    adj = scipy.sparse.coo_matrix(
        (np.ones(keep.sum()), (src[keep], dst[keep])), shape=(n, n)
    ).tocsr()
    adj.data[:] = 1.0  # duplicate edges summed by tocsr; BFS only needs existence
    return adj
