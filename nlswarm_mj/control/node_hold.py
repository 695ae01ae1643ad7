"""Decide once per node, as exploration does: hold each robot's action until its node changes.

Exploration (``nlswarm_mj.app.exploration``) holds a random action until the node changes, so every
edge the CML learns is "this action, held, leads from this node to that one". A controller that
re-plans every control period asks the CML again at the same node (the answer cannot change) and
makes the planner's revisit memory count periods instead of decisions: after one period it would
rule out the action it is still executing. Holding keeps the decisions on the learned edges and
makes revisit suppression mean what it says (do not repeat at a node what was already tried there).

A robot re-decides when its node changed (with an ``edge_margin``: once it is that margin past the edge of
the node where its hold began, ``nlswarm_mj.control.edge_margin``), when its held action becomes masked (lidar gating), when
its target moved (by ``TARGET_MOVE`` or more), when the last period left it where it was (``STALL_MOVE``, ``STALL_TURN``:
pressed against a wall or a robot), or after ``max_hold`` periods without a new node.

Alignment (``align``, robots that turn in place): a rotation enters the next heading bin at its
edge, half a bin (22.5° for 8 bins) off the bin's centre, so the "forward" that follows drives
diagonally across cells and lands in a neighbour the map did not predict. With ``align`` a rotation
is held on, past the node change, until the heading is within ``ALIGN_TOLERANCE`` of the new bin's
centre; the node does not change meanwhile, so the learned edges are the same. For the same reason
a drive (``drives``) chosen while the heading is off its bin centre (at the start of an episode, or
after a push) first turns, within the bin, to the centre and then drives: no extra node, no drift.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.edge_margin import EdgeMargin

ALIGN_TOLERANCE = 0.12
"""Heading error (rad) from a bin centre at which an aligning rotation ends (a tank turns
``tank_turn_rate * control_dt`` = 0.2 rad per period, so a window of ±0.12 rad is never skipped)."""


TARGET_MOVE = 0.1
"""A target that moved less than this (m) since the hold began is the same target. Formation
targets follow their object robot, which MuJoCo jiggles by millimetres every period; re-deciding
on every such move broke every hold (tanks turned back and forth on the spot in mixed swarms)."""

STALL_MOVE = 0.02
"""Displacement (m) in one period below which a held motion counts as blocked."""
STALL_TURN = 0.05
"""Heading change (rad) in one period below which a held motion counts as blocked."""


class NodeHold:
    """Per-robot held actions for a swarm (rows = robots of one controller call).

    Args:
        n_headings: heading bins of the discretiser (for alignment).
        rotations: env actions that turn in place, (left, right) (aligned when ``align``); empty = none.
        drives: env actions that drive straight (started from a bin centre when ``align``).
        align: hold rotations until the heading reaches a bin centre.
        max_hold: periods an action is held without a new node before deciding again.
        edge_margin: a node change counts only once the robot is this margin past the edge (None = at the edge).
    """

    def __init__(self, n_headings: int, rotations: tuple[int, ...] = (), align: bool = False, max_hold: int = 30,
                 drives: tuple[int, ...] = (), edge_margin: EdgeMargin | None = None) -> None:
        if max_hold < 1:
            raise ValueError(f"max_hold must be >= 1 period, got {max_hold}")
        self.bin_width = 2.0 * np.pi / n_headings
        self.rotations = np.asarray(rotations, dtype=np.int64)
        self.align = bool(align) and len(self.rotations) > 0
        self.drives = np.asarray(drives, dtype=np.int64)
        self._rotations, self._drives = tuple(self.rotations.tolist()), tuple(self.drives.tolist())
        self.max_hold = int(max_hold)
        self.edge_margin = edge_margin
        self.reset()

    def reset(self) -> None:
        """Forget every held action (a new episode)."""
        self._node = np.empty(0, dtype=np.int64)
        self._action = np.empty(0, dtype=np.int64)
        self._periods = np.empty(0, dtype=np.int64)
        self._target = np.empty((0, 2))
        self._pose = np.empty((0, 3))
        self._after = np.empty(0, dtype=np.int64)  # drive to start once squared up, −1 = none
        self._distance = np.empty(0)  # distance to the target at the last call

    def due(
        self,
        nodes: NDArray[np.int64],
        states: NDArray[np.float64],
        targets: NDArray[np.float64],
        action_mask: NDArray[np.integer] | None,
    ) -> NDArray[np.bool_]:
        """Which robots must ask the planner now (B,); the others keep :meth:`held`."""
        n = len(nodes)
        if len(self._node) != n:
            self._node = np.full(n, -1, dtype=np.int64)
            self._action = np.zeros(n, dtype=np.int64)
            self._periods = np.zeros(n, dtype=np.int64)
            self._target = np.full((n, 2), np.nan)
            self._pose = np.full((n, 3), np.nan)
            self._after = np.full(n, -1, dtype=np.int64)
            self._distance = np.full(n, np.inf)
        pose = np.array(states[:, :3], dtype=np.float64) if states.shape[1] >= 3 else np.zeros((n, 3))
        if states.shape[1] < 3:
            pose[:, : states.shape[1]] = states
        step = pose - self._pose
        shift = np.hypot(step[:, 0], step[:, 1]).tolist()  # NaN (no pose yet): every comparison below is False
        gap = targets[:, :2] - self._target  # the same elementwise differences, one call
        drift = np.hypot(gap[:, 0], gap[:, 1]).tolist()
        self._pose = pose
        # the per-robot tests in plain Python: a dozen comparisons on each of a few robots cost less than the
        # dozen numpy calls over them (each 1-2 µs on 10 rows, a seventh of a tank's step); the same IEEE
        # operations as the array form (``%`` is ``np.remainder`` for floats), so the same answers
        pi, w, half = np.pi, self.bin_width, 0.5 * self.bin_width
        node, action = self._node.tolist(), self._action.tolist()
        near = [False] * n if self.edge_margin is None else self.edge_margin.near(states, self._node, nodes).tolist()
        periods, after = self._periods.tolist(), self._after.tolist()
        turn, heading = step[:, 2].tolist(), states[:, 2].tolist() if self.align else None
        gate = None if action_mask is None else np.asarray(action_mask).tolist()
        rotations, max_hold, align = self._rotations, self.max_hold, self.align
        due = [False] * n
        squared = False
        for i, new in enumerate(nodes.tolist()):
            moved = shift[i] >= STALL_MOVE or abs((turn[i] + pi) % (2 * pi) - pi) >= STALL_TURN
            same_target = drift[i] < TARGET_MOVE  # NaN: not the same
            d = (new != node[i] and not near[i]) or periods[i] >= max_hold or not same_target or (
                not moved and periods[i] >= 2 and node[i] >= 0)
            if align:
                offset = abs((heading[i] + half) % w - half)  # :meth:`_offset`
                turning = action[i] in rotations and node[i] >= 0 and periods[i] < max_hold
                d = d and not (turning and same_target and offset > ALIGN_TOLERANCE)
                if after[i] >= 0:
                    if offset <= ALIGN_TOLERANCE and not d:
                        action[i], after[i], squared = after[i], -1, True
                    elif d:
                        after[i], squared = -1, True
            if gate is not None and not d:
                d = gate[i][action[i]] == 0
            due[i] = d
        if squared:
            self._action[:], self._after[:] = action, after
        return np.array(due, dtype=bool)

    def coasting(self, states: NDArray[np.float64], targets: NDArray[np.float64],
                 arrived: NDArray[np.bool_], distances: NDArray[np.float64] | None = None) -> NDArray[np.bool_]:
        """Robots that entered their goal cell and keep their held motion while it still closes in.

        Entering the target's cell is not being at the target: the target may lie anywhere in the
        cell, up to a cell diagonal away. A robot that arrived this way keeps driving as it was
        while its distance to the target falls, and stops at the closest approach. Call after
        :meth:`due` every period; it remembers each robot's distance (``distances``: those of the states to the
        targets, when the caller has them).
        """
        distance = np.hypot(*(states[:, :2] - targets[:, :2]).T) if distances is None else distances
        distance, before = distance.tolist(), self._distance.tolist()
        node, after = self._node.tolist(), self._after.tolist()
        coast = [a and d < b - 1e-3 and v >= 0 and f < 0  # row by row: the array form's comparisons, fewer steps
                 for a, d, b, v, f in zip(arrived.tolist(), distance, before, node, after)]
        self._distance = np.array([d if math.isfinite(d) else np.inf for d in distance])
        return np.array(coast, dtype=bool)

    def held(self) -> NDArray[np.int64]:
        """The action each robot holds (B,)."""
        return self._action.copy()

    def held_by(self, rows: NDArray[np.int64]) -> NDArray[np.int64]:
        """The actions ``rows`` hold (a new array: ``held()[rows]`` without copying every row first)."""
        return self._action[rows]

    def driving_on(self, asking: NDArray[np.bool_], nodes: NDArray[np.int64],
                   action_mask: NDArray[np.integer] | None) -> NDArray[np.int64]:
        """The robots of ``asking`` (B,) that hold a drive begun at another node than ``nodes``, not gated by
        ``action_mask``: the commit's candidates (row by row in Python: a few robots, a few comparisons each)."""
        drives, began, held = self._drives, self._node, self._action
        gate = None if action_mask is None else np.asarray(action_mask)
        rows = []
        for i, new in zip(asking.nonzero()[0].tolist(), nodes[asking].tolist()):
            action, start = int(held[i]), int(began[i])
            if action in drives and new != start and start >= 0 and (gate is None or gate[i, action] != 0):
                rows.append(i)
        return np.array(rows, dtype=np.int64)

    def node(self) -> NDArray[np.int64]:
        """The node at which each robot's hold began (−1 = none)."""
        return self._node.copy()

    def record(self, rows: NDArray[np.int64], nodes: NDArray[np.int64], actions: NDArray[np.int64],
               targets: NDArray[np.float64], states: NDArray[np.float64] | None = None,
               age: bool = True) -> NDArray[np.int64]:
        """Start holding ``actions`` for robots ``rows`` at ``nodes``; every robot's hold ages one period
        (``age=False``: only restart these holds, e.g. a drive kept on at a new node).

        Returns:
            the actions to send now: ``actions``, except a drive from an off-centre heading
            (``align``, ``states`` given), which becomes the turn towards the bin centre first.
        """
        actions = np.asarray(actions, dtype=np.int64).copy()
        if len(rows):  # no robot: only the ageing below
            self._node[rows] = nodes
            if self.align and states is not None:
                drives, w, half = self._drives, self.bin_width, 0.5 * self.bin_width
                for k, (action, theta) in enumerate(zip(actions.tolist(), states[:, 2].tolist())):
                    if action in drives:  # a drive from an off-centre heading turns to the bin centre first
                        offset = (theta + half) % w - half  # :meth:`_offset`
                        if abs(offset) > ALIGN_TOLERANCE:
                            self._after[rows[k]] = action
                            actions[k] = self.rotations[-1] if offset > 0 else self.rotations[0]
            self._action[rows] = actions
            self._periods[rows] = 0
            self._target[rows] = targets[:, :2]
        if age:
            self.age()
        return actions

    def keep(self, rows: NDArray[np.int64], actions: NDArray[np.int64]) -> None:
        """Hold ``actions`` for ``rows`` as they are, no alignment (a drive at a heading between bins: the
        tank detour's way out of a fence, ``nlswarm_mj.control.tank_gap``)."""
        self._action[rows] = actions
        self._after[rows] = -1
        self._periods[rows] = 0

    def age(self) -> None:
        """Every hold lasts one period more."""
        self._periods += 1

    def _offset(self, states: NDArray[np.float64]) -> NDArray[np.float64]:
        """Signed heading error (rad) of each state from its bin centre, in [−w/2, w/2)."""
        return np.remainder(states[:, 2] + 0.5 * self.bin_width, self.bin_width) - 0.5 * self.bin_width

    def release(self, rows: NDArray[np.bool_]) -> None:
        """Drop the holds of ``rows`` (robots that arrived or have no target): they decide afresh."""
        self._node[rows] = -1
        self._target[rows] = np.nan
