"""The edge planner's revisit memory, kept per agent in plain Python.

Why. A tank decision has one to three agents; the array form (one (agents, M) table of nodes and of
actions, a (agents, G·dim) table of goals) made some fifteen numpy calls per decision on those few rows,
a fifth of the planner's call on a tank step. Per agent the memory is M (node, action) pairs and the
goal it is for: a handful of Python comparisons. What it decides is the array form's, exactly: an agent's
memory is cleared when some component of its goal differs (``!=``: NaN differs from itself, 0.0 equals
−0.0), and at its node the permitted actions it took there least often are kept.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray


class RevisitMemory:
    """The last ``size`` (node, action) decisions of each agent id, and the goal they were taken for."""

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self.reset()

    def reset(self, agents: list[int] | None = None) -> None:
        """Forget the decisions of the given agent ids (all, and every goal, when None)."""
        if agents is None:
            self._nodes: list[list[int]] = []
            self._actions: list[list[int]] = []
            self._steps: list[int] = []
            self._goals: list[NDArray[np.float32] | None] = []
            """Each agent's goal key, a float32 row; None: never seen (counts as changed)."""
            self._goal_bytes: list[bytes | None] = []
            self._goal_nan: list[bool] = []
            """Whether the goal key holds a NaN (never equal to itself: that agent's memory is cleared every call)."""
            self._width: int | None = None
            return
        for i in agents:
            if i < len(self._steps):
                self._nodes[i] = [-1] * self.size
                self._steps[i] = 0

    def start(self, ids: list[int], goal_key: NDArray[np.float32]) -> None:
        """Grow the memory to hold ``ids``; clear the agents whose goal (a row of ``goal_key``) changed."""
        if self._width is not None and self._width != goal_key.shape[1]:
            self.reset()
        self._width = goal_key.shape[1]
        grow = max(max(ids, default=-1) + 1 - len(self._steps), 0)
        for _ in range(grow):
            self._nodes.append([-1] * self.size)
            self._actions.append([0] * self.size)
            self._steps.append(0)
            self._goals.append(None)
            self._goal_bytes.append(None)
            self._goal_nan.append(False)
        for k, i in enumerate(ids):
            row = goal_key[k]
            key = row.tobytes()
            if key == self._goal_bytes[i]:  # the same bits: the same values, unless a NaN is among them
                if not self._goal_nan[i]:
                    continue
            elif self._goals[i] is not None and not (self._goals[i] != row).any():  # e.g. 0.0 and −0.0: the same goal
                continue
            self._nodes[i] = [-1] * self.size
            self._steps[i] = 0
            self._goals[i] = row.copy()
            self._goal_bytes[i] = key
            self._goal_nan[i] = bool(np.isnan(row).any())

    def least_repeated(self, ids: list[int], nodes: list[int], permitted: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """``permitted`` restricted to the actions each agent took least often at its current node."""
        out = None
        for k, (i, node) in enumerate(zip(ids, nodes)):
            taken = [a for n, a in zip(self._nodes[i], self._actions[i]) if n == node]
            if not taken:  # nothing taken here: every count 0, the row as it is
                continue
            row = permitted[k].tolist()
            counts = [taken.count(a) if p else math.inf for a, p in enumerate(row)]
            least = min(counts)
            if out is None:
                out = permitted.copy()
            out[k] = [p and c == least for p, c in zip(row, counts)]
        return permitted if out is None else out

    def record(self, ids: list[int], nodes: list[int], actions: list[int]) -> None:
        """Remember each agent's decision, over its oldest one once ``size`` are held."""
        for i, node, action in zip(ids, nodes, actions):
            slot = self._steps[i] % self.size
            self._nodes[i][slot], self._actions[i][slot] = node, action
            self._steps[i] += 1
