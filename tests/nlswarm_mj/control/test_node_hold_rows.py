"""NodeHold row by row in Python: the same decisions, coasting and state as its array form, on random episodes.

The array form below is the hold as it was before it was rewritten for speed (BENCHMARKS.md, edge
controller: the tank step); both are fed the same random periods (nodes that change now and then, poses
that stall, targets that jiggle or jump, gated actions, drives started off a bin centre) and must agree
bit for bit: every ``due``, every action ``record`` returns, and the held state after each call.
"""

import numpy as np
import pytest

from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.control.arrays import one_of
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.control.node_hold import ALIGN_TOLERANCE, STALL_MOVE, STALL_TURN, TARGET_MOVE, NodeHold


class ArrayHold(NodeHold):
    """``due`` and ``record`` in their array form (the reference)."""

    def due(self, nodes, states, targets, action_mask):
        n = len(nodes)
        if len(self._node) != n:
            self._node, self._action = np.full(n, -1, dtype=np.int64), np.zeros(n, dtype=np.int64)
            self._periods, self._target = np.zeros(n, dtype=np.int64), np.full((n, 2), np.nan)
            self._pose, self._after = np.full((n, 3), np.nan), np.full(n, -1, dtype=np.int64)
            self._distance = np.full(n, np.inf)
        pose = np.zeros((n, 3))
        pose[:, : min(3, states.shape[1])] = states[:, :3]
        step = pose - self._pose
        moved = np.hypot(step[:, 0], step[:, 1]) >= STALL_MOVE
        moved |= np.abs(np.remainder(step[:, 2] + np.pi, 2 * np.pi) - np.pi) >= STALL_TURN
        stalled = ~moved & (self._periods >= 2) & (self._node >= 0)
        self._pose = pose
        same_target = np.hypot(*(targets[:, :2] - self._target).T) < TARGET_MOVE
        due = (nodes != self._node) | (self._periods >= self.max_hold) | ~same_target | stalled
        if self.align:
            offset = np.abs(self._offset(states))
            turning = one_of(self._action, self.rotations) & (self._node >= 0) & (self._periods < self.max_hold)
            due &= ~(turning & same_target & (offset > ALIGN_TOLERANCE))
            squared = (self._after >= 0) & (offset <= ALIGN_TOLERANCE) & ~due
            if np.count_nonzero(squared):
                self._action[squared], self._after[squared] = self._after[squared], -1
            self._after[due] = -1
        if action_mask is not None:
            due |= np.asarray(action_mask)[np.arange(n), self._action] == 0
        return due

    def record(self, rows, nodes, actions, targets, states=None, age=True):
        """The squaring in array form; the plain writes are the hold's own (``states=None``: no squaring there)."""
        actions = np.asarray(actions, dtype=np.int64).copy()
        if self.align and states is not None and len(rows):
            offset = self._offset(states)
            square = one_of(actions, self.drives) & (np.abs(offset) > ALIGN_TOLERANCE)
            if np.count_nonzero(square):
                self._after[rows[square]] = actions[square]
                actions[square] = np.where(offset[square] > 0, self.rotations[-1], self.rotations[0])
        return NodeHold.record(self, rows, nodes, actions, targets, None, age)

    def coasting(self, states, targets, arrived, distances=None):
        distance = np.hypot(*(states[:, :2] - targets[:, :2]).T) if distances is None else distances
        closing = distance < self._distance - 1e-3
        self._distance = np.where(np.isfinite(distance), distance, np.inf)
        return arrived & closing & (self._node >= 0) & (self._after < 0)


STATE = ("_node", "_action", "_periods", "_target", "_pose", "_after", "_distance")


def _same_state(a: NodeHold, b: NodeHold) -> None:
    for name in STATE:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name


def _episode(rng: np.random.Generator, n: int, periods: int, columns: int):
    """Random periods: poses that move, stall or turn a little; targets that jiggle or jump; masks."""
    pose = np.column_stack([rng.uniform(-4, 4, (n, 2)), rng.uniform(-np.pi, np.pi, n), rng.uniform(-0.5, 0.5, n)])
    target = rng.uniform(-4, 4, (n, 2))
    for _ in range(periods):
        still = rng.random(n) < 0.3
        pose[:, :2] += np.where(still[:, None], rng.normal(0, 0.005, (n, 2)), rng.normal(0, 0.08, (n, 2)))
        pose[:, 2] += np.where(rng.random(n) < 0.4, rng.choice([-0.2, 0.2, 0.01], n), 0.0)
        target += np.where(rng.random((n, 1)) < 0.1, rng.uniform(-1, 1, (n, 2)), rng.normal(0, 0.02, (n, 2)))
        targets = np.where(rng.random((n, 1)) < 0.05, np.nan, target)
        nodes = rng.integers(0, 6, n)  # few nodes: a node is often the same as before
        mask = (rng.random((n, 5)) < 0.8).astype(np.int8) if rng.random() < 0.8 else None
        yield nodes, pose[:, :columns].copy(), targets, mask


@pytest.mark.parametrize("align,columns", [(True, 3), (False, 3), (False, 2), (True, 4)])
def test_row_by_row_hold_equals_the_array_form(align: bool, columns: int) -> None:
    squared = off_centre = due = coasts = 0  # how often the branches that differ most in form were taken
    for seed in range(15):
        rng = np.random.default_rng(seed)
        kw = dict(n_headings=4, rotations=(2, 3), align=align, max_hold=int(rng.integers(3, 30)), drives=(0, 1))
        new, old = NodeHold(**kw), ArrayHold(**kw)
        n = int(rng.integers(1, 11))
        for nodes, states, targets, mask in _episode(rng, n, 60, columns):
            waiting = old._after >= 0 if len(old._after) == n else np.zeros(n, dtype=bool)
            due_new, due_old = new.due(nodes, states, targets, mask), old.due(nodes, states, targets, mask)
            assert due_new.dtype == bool and np.array_equal(due_new, due_old)
            _same_state(new, old)
            squared += int((waiting & (old._after < 0) & ~due_old).sum())
            due += int(due_old.sum())
            rows = np.flatnonzero(due_new if rng.random() < 0.8 else rng.random(n) < 0.3)
            actions = rng.integers(0, 5, len(rows))
            age = bool(rng.random() < 0.8)
            args = (rows, nodes[rows], actions, np.nan_to_num(targets[rows]), states[rows] if columns >= 3 else None)
            got, want = new.record(*args, age=age), old.record(*args, age=age)
            assert np.array_equal(got, want)
            off_centre += int((got != actions).sum())
            _same_state(new, old)
            arrived = rng.random(n) < 0.5
            coast = new.coasting(states, targets, arrived)
            assert coast.dtype == bool and np.array_equal(coast, old.coasting(states, targets, arrived))
            coasts += int(coast.sum())
            _same_state(new, old)
            asking = rng.random(n) < 0.6
            began, held = old.node(), old.held()
            want = asking & one_of(held, old.drives) & (nodes != began) & (began >= 0)
            if mask is not None:
                want &= mask[np.arange(n), held] != 0
            assert np.array_equal(new.driving_on(asking, nodes, mask), np.flatnonzero(want))
    assert due > 0 and coasts > 0, (due, coasts)
    assert not align or (squared > 0 and off_centre > 0), (squared, off_centre)


def test_code_mask_or_block_is_the_code_mask_with_blocked_rows_given_their_block() -> None:
    coding = ActionCoding("heading", Discretiser("tank", 10.0, 0.5, n_headings=4))
    rng = np.random.default_rng(1)
    nodes = rng.integers(0, coding.discretiser.n_nodes, 50)
    mask = (rng.random((50, 5)) < 0.3).astype(np.int8)
    want = coding.code_mask(nodes, mask)
    blocked = ~want.any(axis=1)
    assert 0 < blocked.sum() < 50  # both kinds of row occur
    want[blocked] = coding.code_mask(nodes[blocked])
    got, got_blocked = coding.code_mask_or_block(nodes, mask)
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(got_blocked, blocked)
