"""The CML's two matrices as numpy arrays: eq. 1 and the goal/gate helpers the planner pieces call.

The same interface as ``cml.CognitiveMapLearner`` where planning reads it (``W_q``, ``W_v``,
``embed``, ``goal_states``, ``gate``, ``node_indices``), without learning and without torch.
``W_q`` is a transposed view of a (n_states, dim) array, so taking the columns of some nodes
(what every read-out does) copies contiguous rows. Both are read-only copies: a planner that runs
on a board never learns, and what is derived from them may be kept (``LatentGoal``'s goal states).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


class EdgeCML:
    """A trained CML for planning only: W_q (dim, n_states), W_v (dim, n_actions), float32.

    Raises:
        ValueError: the matrices are not 2-D float arrays with one latent dimension.
    """

    def __init__(self, w_q: ArrayLike, w_v: ArrayLike) -> None:
        q, v = np.asarray(w_q), np.asarray(w_v)
        if q.ndim != 2 or v.ndim != 2 or q.shape[0] != v.shape[0]:
            raise ValueError(f"W_q and W_v must be (dim, n) matrices of one dim, got {q.shape} and {v.shape}")
        self.W_q: NDArray[np.float32] = _read_only(q.T).T
        self.W_v: NDArray[np.float32] = _read_only(v)
        self.dim, self.n_states = self.W_q.shape
        self.n_actions = self.W_v.shape[1]

    def embed(self, nodes: ArrayLike) -> NDArray[np.float32]:
        """s = W_q o of one-hot nodes, (B, dim)."""
        return self.W_q[:, self.node_indices(nodes)].T

    def goal_states(self, goals: ArrayLike, batch: int) -> NDArray[np.float32]:
        """s* per agent: goal embeddings (batch, dim) pass through, goal nodes (batch,) are embedded."""
        g = np.asarray(goals)
        if g.ndim == 2 and g.dtype.kind == "f":
            if g.shape != (batch, self.dim):
                raise ValueError(f"goal embeddings must have shape ({batch}, {self.dim}), got {g.shape}")
            return g.astype(np.float32, copy=False)
        nodes = self.node_indices(g)
        if len(nodes) != batch:
            raise ValueError(f"got {len(nodes)} goal nodes for {batch} agents")
        return self.embed(nodes)

    def gate(self, mask: ArrayLike | None, batch: int) -> NDArray[np.bool_]:
        """The mask as bool (batch, n_actions), True = permitted; all True for None."""
        if mask is None:
            return np.ones((batch, self.n_actions), dtype=bool)
        m = np.asarray(mask)
        if m.shape != (batch, self.n_actions):
            raise ValueError(f"mask must have shape ({batch}, {self.n_actions}), got {m.shape}")
        return m != 0

    def node_indices(self, nodes: ArrayLike) -> NDArray[np.int64]:
        """Checked node indices, 1-D int64 (ValueError when outside [0, n_states))."""
        n = np.asarray(nodes).reshape(-1)
        if n.size and n.dtype.kind not in "iu":
            raise ValueError(f"node indices must be whole numbers, got {n.dtype}")
        if n.size:
            listed = n.tolist() if n.size <= 64 else None  # a few robots: Python's min and max, less overhead
            low, high = (min(listed), max(listed)) if listed is not None else (n.min(), n.max())
            if low < 0 or high >= self.n_states:
                raise ValueError(f"node indices must be in [0, {self.n_states}), got "
                                 f"{n[(n < 0) | (n >= self.n_states)][:5].tolist()}")
        return n.astype(np.int64, copy=False)


def _read_only(a: NDArray) -> NDArray[np.float32]:
    """A C-ordered float32 copy of ``a`` that cannot be written."""
    out = np.array(a, dtype=np.float32, order="C")
    out.flags.writeable = False
    return out
