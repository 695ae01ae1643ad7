"""The shared replay buffer: all agents of a swarm write their (node, action, next node) here.

As in the source paper, many agents act randomly at once and one buffer holds what they saw;
minibatches for the CML are drawn from it uniformly. The buffer is a ring: when full, the oldest
transitions are overwritten. It has its own numpy Generator, so sampling is reproducible and
independent of any other randomness; save/load keep the Generator's state too, so a resumed
buffer draws exactly what the original would have.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

Batch = tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]
"""(nodes, actions, next_nodes), each int64 of shape (B,)."""


class ReplayBuffer:
    """Ring buffer of integer transitions with reproducible uniform sampling.

    Args:
        capacity: most transitions kept, >= 1.
        seed: seed of the buffer's own numpy Generator.
    """

    def __init__(self, capacity: int, seed: int) -> None:
        if (
            not isinstance(capacity, (int, np.integer))
            or isinstance(capacity, bool)
            or capacity < 1
        ):
            raise ValueError(f"capacity must be a whole number >= 1, got {capacity!r}")
        self.capacity = int(capacity)
        self.seed = int(seed)
        self.rng = np.random.default_rng(seed)
        self._data = np.zeros((3, self.capacity), dtype=np.int64)  # rows: node, action, next node
        self._size = 0
        self._next = 0  # where the next transition is written

    def __len__(self) -> int:
        return self._size

    def add(self, nodes: ArrayLike, actions: ArrayLike, next_nodes: ArrayLike) -> None:
        """Append a batch of transitions (equal-length int arrays, e.g. one per agent)."""
        rows = [np.asarray(v).ravel() for v in (nodes, actions, next_nodes)]
        if not len(rows[0]) == len(rows[1]) == len(rows[2]):
            raise ValueError(
                f"nodes, actions, next_nodes differ in length: {[len(r) for r in rows]}"
            )
        for name, r in zip(("nodes", "actions", "next_nodes"), rows):
            if len(r) and (not np.issubdtype(r.dtype, np.integer) or r.min() < 0):
                raise ValueError(
                    f"{name} must be non-negative whole numbers, got dtype {r.dtype}, min {r.min()}"
                )
        batch = np.stack(rows).astype(np.int64)[:, -self.capacity :]  # only the newest fit
        where = (self._next + np.arange(batch.shape[1])) % self.capacity
        self._data[:, where] = batch
        self._next = int((self._next + batch.shape[1]) % self.capacity)
        self._size = min(self.capacity, self._size + batch.shape[1])

    def sample(self, batch_size: int) -> Batch:
        """``batch_size`` transitions drawn uniformly with replacement."""
        if self._size == 0:
            raise ValueError("cannot sample from an empty replay buffer; add transitions first")
        if batch_size < 1:
            raise ValueError(f"batch_size must be >= 1, got {batch_size}")
        idx = self.rng.integers(self._size, size=batch_size)
        nodes, actions, next_nodes = self._data[:, idx]
        return nodes, actions, next_nodes

    def transitions(self) -> Batch:
        """Copies of all stored transitions, oldest first."""
        order = (
            (self._next + np.arange(self._size)) % self.capacity
            if self._size == self.capacity
            else np.arange(self._size)
        )
        nodes, actions, next_nodes = self._data[:, order].copy()
        return nodes, actions, next_nodes

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the buffer, with its Generator state, to an .npz file (no pickled objects)."""
        nodes, actions, next_nodes = self.transitions()
        np.savez_compressed(
            Path(path),
            nodes=nodes,
            actions=actions,
            next_nodes=next_nodes,
            capacity=np.int64(self.capacity),
            seed=np.int64(self.seed),
            rng_state=np.array(json.dumps(self.rng.bit_generator.state)),
        )

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> ReplayBuffer:
        """Read a buffer written by :meth:`save`; never executes code (``allow_pickle=False``).

        Raises:
            ValueError: the file is not such a buffer (names the missing entry).
        """
        with np.load(Path(path), allow_pickle=False) as f:
            missing = {"nodes", "actions", "next_nodes", "capacity", "seed", "rng_state"} - set(
                f.files
            )
            if missing:
                raise ValueError(f"{path} is not a saved ReplayBuffer: missing {sorted(missing)}")
            buffer = cls(int(f["capacity"]), int(f["seed"]))
            buffer.add(f["nodes"], f["actions"], f["next_nodes"])
            buffer.rng.bit_generator.state = json.loads(str(f["rng_state"]))
        return buffer
