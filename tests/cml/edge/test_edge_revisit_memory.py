"""The edge planner's revisit memory, per agent in Python, decides as the array form it replaced, on random visits."""

from __future__ import annotations

import numpy as np

from cml.edge.model import EdgeCML
from cml.edge.planner import EdgePlanner
from cml.edge.revisit_memory import RevisitMemory


class ArrayMemory:
    """The reference: the array form of ``EdgePlanner``'s memory before it moved to ``RevisitMemory`` (as it was)."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.reset()

    def reset(self, agents=None) -> None:
        if agents is None:
            self._nodes = np.full((0, self.size), -1, dtype=np.int64)
            self._actions = np.zeros((0, self.size), dtype=np.int64)
            self._steps = np.zeros(0, dtype=np.int64)
            self._goals = None
            return
        ids = np.asarray(agents, dtype=np.int64).reshape(-1)
        ids = ids[ids < len(self._steps)]
        self._nodes[ids] = -1
        self._steps[ids] = 0

    def start(self, ids, goal_key) -> None:
        ids = np.asarray(ids, dtype=np.int64)
        if self._goals is not None and self._goals.shape[1] != goal_key.shape[1]:
            self.reset()
        grow = max(int(ids.max()) + 1 - len(self._steps), 0)
        if grow or self._goals is None:
            known = len(self._steps)
            self._nodes = np.concatenate([self._nodes, np.full((grow, self.size), -1, np.int64)])
            self._actions = np.concatenate([self._actions, np.zeros((grow, self.size), np.int64)])
            self._steps = np.concatenate([self._steps, np.zeros(grow, np.int64)])
            old = self._goals if self._goals is not None else np.full((known, goal_key.shape[1]), np.nan, np.float32)
            self._goals = np.concatenate([old, np.full((grow, goal_key.shape[1]), np.nan, np.float32)])
        new = (self._goals[ids] != goal_key).any(axis=1)
        changed = ids[new]
        self._nodes[changed] = -1
        self._steps[changed] = 0
        self._goals[changed] = goal_key[new]

    def least_repeated(self, ids, nodes, permitted):
        ids, nodes = np.asarray(ids, dtype=np.int64), np.asarray(nodes, dtype=np.int64)
        here = self._nodes[ids] == nodes[:, None]
        taken = self._actions[ids][:, :, None] == np.arange(permitted.shape[1])
        repeats = (taken & here[:, :, None]).sum(axis=1, dtype=np.float32)
        repeats = np.where(permitted, repeats, np.inf)
        return permitted & (repeats == repeats.min(axis=1, keepdims=True))

    def record(self, ids, nodes, actions) -> None:
        ids = np.asarray(ids, dtype=np.int64)
        slot = self._steps[ids] % self.size
        self._nodes[ids, slot], self._actions[ids, slot] = nodes, actions
        self._steps[ids] += 1


def test_row_memory_keeps_and_clears_as_the_array_form_on_random_visits() -> None:
    """Few nodes (agents come back), goals that change, keep, flip sign of a zero or hold a NaN, agents that
    appear late and partial resets: the permitted sets and every count equal the array form's, call by call."""
    rng = np.random.default_rng(7)
    n_nodes, n_actions, size, width = 5, 5, 4, 3
    goal_pool = rng.normal(size=(4, width)).astype(np.float32)
    goal_pool[1, 0] = 0.0
    goal_pool[2] = goal_pool[1]
    goal_pool[2, 0] = -0.0  # equal to row 1 as numbers: the goal did not change
    goal_pool[3, 2] = np.nan  # never equal to itself: the memory clears every call
    row, ref = RevisitMemory(size), ArrayMemory(size)
    goal_of = rng.integers(0, 4, 12)
    seen = {"narrowed": 0, "cleared": 0, "kept": 0}
    for call in range(600):
        agents = np.flatnonzero(rng.random(min(12, 3 + call // 50)) < 0.4)  # ids grow over the calls
        if len(agents) == 0:
            continue
        if rng.random() < 0.05:
            gone = rng.integers(0, 14, 2).tolist()  # some ids not yet known
            row.reset(gone)
            ref.reset(gone)
        if rng.random() < 0.1:
            goal_of[rng.integers(0, 12)] = rng.integers(0, 4)
        goal_key = goal_pool[goal_of[agents]]
        ids, nodes = agents.tolist(), rng.integers(0, n_nodes, len(agents)).tolist()
        steps_before = np.array([row._steps[i] if i < len(row._steps) else -1 for i in ids])
        row.start(ids, goal_key)
        ref.start(ids, goal_key)
        assert np.array_equal(np.array([row._nodes[i] for i in ids]), ref._nodes[agents])
        cleared = (np.array([row._steps[i] for i in ids]) == 0) & (steps_before > 0)
        seen["cleared"] += int(cleared.sum())
        seen["kept"] += int((~cleared & (steps_before > 0)).sum())
        permitted = rng.random((len(agents), n_actions)) < 0.7
        permitted[rng.random(len(agents)) < 0.05] = False  # a row with nothing permitted stays so
        got, want = row.least_repeated(ids, nodes, permitted), ref.least_repeated(ids, nodes, permitted)
        assert np.array_equal(got, want)
        seen["narrowed"] += int((got != permitted).any())
        scores = rng.normal(size=(len(agents), n_actions))
        actions = np.where(got, scores, -np.inf).argmax(axis=1)
        row.record(ids, nodes, actions.tolist())
        ref.record(ids, nodes, actions)
        assert [row._steps[i] for i in ids] == ref._steps[agents].tolist()
    assert min(seen.values()) > 20, seen


def test_edge_planner_with_memory_rules_out_the_action_it_took_at_a_node() -> None:
    """Back at a node, an agent with a memory takes the best action it has not taken there yet; a new goal forgets."""
    rng = np.random.default_rng(1)
    model = EdgeCML(rng.normal(0, 0.1, (8, 6)).astype(np.float32), rng.normal(0, 1, (8, 4)).astype(np.float32))
    planner = EdgePlanner(model, revisit_memory=3)
    first = planner.act([2], [5], agents=[4])
    second = planner.act([2], [5], agents=[4])
    assert second[0] != first[0]
    ranked = np.argsort(-planner._scores(np.array([2]), model.embed([5]))[0])
    assert first[0] == ranked[0] and second[0] == ranked[1]
    assert planner.act([2], [1], agents=[4])[0] == np.argmax(planner._scores(np.array([2]), model.embed([1]))[0])
