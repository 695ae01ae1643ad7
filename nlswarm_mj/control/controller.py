"""The CML as the swarm's controller: observations and targets in, one env action per agent out.

This is where the layers meet (docs/architecture.md): the discretiser turns each robot's observation into
a graph node, the task controller's target becomes a goal in the CML's latent space, the lidar's
action mask gates the codes, and the CML (``cml.Planner``) decides for all robots of one type in
one call.

Goals. ``goal="paper"`` is the source paper's target observation: target (x, y), every other
component masked to the robot's current value, discretised to one node (so a tank must reach the
cell *and* keep its current heading bin). ``goal="cell"`` accepts every node of the target cell
(any heading, any steering): the goal state s* is the mean embedding of those nodes.
``goal="nearest"`` accepts the same nodes but keeps them as a goal set: the planner scores an
action by its imagined distance to the *nearest* of them (``cml.Planner`` with goal sets), so a
turn near the target is not mistaken for progress towards the mean of all headings.
``goal="bearing"`` is the paper's masked target observation with the heading set to the bearing
from the robot to its target instead of the robot's own heading (in the target's cell: its own):
"be at the target, facing the way there". A robot that cannot turn in place (the bicycle) must
turn while it is still far; with any heading accepted, a U-turn only pays once it is almost done,
beyond any short lookahead, and bicycles wandered off (30 % success).

Read-out. ``readout="cell"`` is the paper's: the observation is the one-hot node of the robot's
cell, s = W_q o. Inside the goal cell s = s*, so the CML cannot say where in the cell the target
lies, and a robot that stops on entering its goal cell may be up to a cell diagonal (0.71 m for
0.5 m cells) from its target. ``readout="interpolated"`` feeds the CML a population code instead:
o spreads over the four nearest cell centres with bilinear weights (``Discretiser.soft_nodes``),
for the robot and for its target, so s and s* vary smoothly with position and eq. 5 keeps
pointing at the target inside its cell. The learned W_q, W_v are the same; only eq. 1's
observation vector is soft.

Unsticking. Robots that drive into each other without gating push forever: each one's greedy
choice is the same at the same node. With ``unstick=k`` a robot that commanded a motion but
moved less than ``STALL_MOVE`` (and turned less than ``STALL_TURN``) rules that action out at
its node for k periods, so the CML's next-best action takes it around the obstacle — the
"suppress repeated actions" remedy for greedy loops (docs/cml.md, pitfalls), fed by odometry rather than
lidar. The memory of a robot is cleared when its node changes.

Arrival. With ``arrive_radius=None`` a robot whose position cell is its target's cell is arrived;
with a radius (m), one within that distance of its target. An arrived robot gets ``stop`` (the
last env action); a robot with no target (NaN, e.g. the object agent of "around agent K") stops too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray

from cml import CognitiveMapLearner, Planner
from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.agents import SPECS
from nlswarm_mj.control.detour import Detour
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.control.node_hold import NodeHold

STALL_MOVE = 0.02
"""Displacement (m) in one period below which a commanded motion counts as blocked."""
STALL_TURN = 0.05
"""Heading change (rad) in one period below which a commanded motion counts as blocked."""

GOALS: tuple[str, ...] = ("cell", "paper", "nearest", "bearing")
READOUTS: tuple[str, ...] = ("cell", "interpolated")


@dataclass(frozen=True)
class PlannerOptions:
    """How the CML plans (all options keep it a CML: W_q, W_v and eq. 5 only)."""

    lookahead: int = 1
    """Action sequences of this length imagined in latent space (1 = the paper's greedy planner)."""
    revisit_memory: int = 0
    """Decisions each robot remembers to break loops (0 = off, the paper)."""
    goal: str = "cell"
    """``cell`` (any heading at the target cell, mean embedding), ``nearest`` (the same as a goal set),
    ``paper`` (target obs masked to current values) or ``bearing`` (masked, heading towards the target)."""
    readout: str = "cell"
    """Observation code: ``cell`` (one-hot node, the paper) or ``interpolated`` (bilinear population code)."""
    arrive_radius: float | None = None
    """Distance to the target (m) at which a robot stops; None = on entering the target's cell."""
    hold: bool = False
    """Decide once per node: hold each action until the node changes, as exploration does
    (``nlswarm_mj.control.node_hold``); False = re-plan every control period."""
    align: bool = False
    """With ``hold``: a turn in place is held until the heading reaches a bin centre."""
    approach: bool = False
    """With ``hold``: a robot entering its goal cell keeps driving while it closes in on the target."""
    commit: bool = False
    """With ``hold``: at a new node a robot keeps the drive it holds while that drive still closes
    in on the goal in latent space (−‖s* − (s + W_v a)‖ > −‖s* − s‖, eq. 2); it turns only where
    driving on stops paying. Euclidean latent distance alone makes a tank zig-zag: turning to the
    axis with the larger offset always looks better, and every turn costs a step."""
    unstick: int = 0
    """Periods for which a motion that left the robot where it was stays ruled out at that node (0 = off)."""
    detour: bool = False
    """Holonomic, gated: when the CML's best move is vetoed, follow the obstacle until the CML's
    latent distance to the goal is below the hit's (``nlswarm_mj.control.detour``); False = the paper."""

    def __post_init__(self) -> None:
        if self.goal not in GOALS:
            raise ValueError(f"unknown goal mode {self.goal!r}; allowed: {', '.join(GOALS)}")
        if self.readout not in READOUTS:
            raise ValueError(f"unknown read-out {self.readout!r}; allowed: {', '.join(READOUTS)}")
        if self.unstick < 0:
            raise ValueError(f"unstick must be >= 0 control periods, got {self.unstick!r}")
        if self.arrive_radius is not None and not self.arrive_radius > 0:
            raise ValueError(f"arrive_radius must be > 0 m or None, got {self.arrive_radius!r}")


class CMLController:
    """Plans for every robot of one agent type at once.

    Args:
        model: the trained CML (n_states = discretiser.n_nodes, n_actions = coding.n_codes).
        coding: how env actions map onto the CML's codes (holds the discretiser).
        options: planner options.
        successors: which code may follow which in a lookahead sequence (from the training data).

    Raises:
        ValueError: the model's sizes do not match the discretiser and coding.
    """

    def __init__(
        self,
        model: CognitiveMapLearner,
        coding: ActionCoding,
        options: PlannerOptions = PlannerOptions(),
        successors: ArrayLike | None = None,
    ) -> None:
        d = coding.discretiser
        if (model.n_states, model.n_actions) != (d.n_nodes, coding.n_codes):
            raise ValueError(
                f"the CML has {model.n_states} states × {model.n_actions} codes, but the {d.agent_type} "
                f"discretiser and '{coding.kind}' coding need {d.n_nodes} × {coding.n_codes}"
            )
        self.model = model
        self.coding = coding
        self.discretiser = d
        self.options = options
        self.planner = Planner(
            model, lookahead=options.lookahead, revisit_memory=options.revisit_memory, successors=successors
        )
        self.planner_successors = (
            np.ones((coding.n_codes, coding.n_codes), dtype=bool) if successors is None else np.asarray(successors, bool)
        )
        """Which code may follow which (kept to save with the checkpoint)."""
        self.stop_action = coding.n_motion
        self._per_cell = d.n_headings * d.n_steer
        names = SPECS[d.agent_type].actions
        if options.detour and (d.agent_type != "holonomic" or coding.kind != "plain" or options.goal == "nearest"):
            raise ValueError(f"detour needs holonomic robots, plain coding and one goal state per robot; got "
                             f"{d.agent_type}, {coding.kind!r} coding, goal {options.goal!r}")
        self.detour = Detour(min_distance=d.cell_size) if options.detour else None
        """Boundary-following state (``options.detour``), else None."""
        self.hold = NodeHold(d.n_headings, tuple(i for i, a in enumerate(names) if a.startswith("rotate")),
                             options.align, drives=(names.index("forward"), names.index("backward"))) if options.hold else None
        """Held actions per robot (``options.hold``), else None."""
        self.reset()

    def reset(self) -> None:
        """Forget the planner's and the unsticking's per-robot memory (a new episode)."""
        self.planner.reset()
        if getattr(self, "hold", None) is not None:
            self.hold.reset()
        if getattr(self, "detour", None) is not None:
            self.detour.reset()
        self._previous: tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]] | None = None
        self._blocked_until = np.zeros((0, self.coding.n_motion), dtype=np.int64)
        self._period = 0

    def goal_states(self, states: NDArray[np.float64], targets: NDArray[np.float64]) -> torch.Tensor:
        """s* of each robot (B, dim) for its target (x, y)."""
        if self.options.goal in ("paper", "bearing"):
            masked = np.array(states, dtype=np.float64, copy=True)
            masked[:, :2] = targets[:, :2]
            if self.options.goal == "bearing":
                far = self._cells(states) != self._cells(targets)
                dx, dy = (targets[:, :2] - states[:, :2]).T
                masked[far, 2] = np.arctan2(dy, dx)[far]
            return self.latent_states(masked)
        padded = np.zeros((len(targets), 4))
        padded[:, :2] = targets[:, :2]
        if self.options.readout == "interpolated":
            nodes, weights = self.discretiser.soft_nodes(padded)  # heading bin 0: dropped below
            cells = nodes // self._per_cell
        else:
            cells, weights = self._cells(padded)[:, None], np.ones((len(targets), 1))
        every = self._embeddings(self._cell_nodes(cells))  # B × k × per_cell × dim
        w = torch.as_tensor(weights, dtype=every.dtype)
        if self.options.goal == "nearest":  # a goal set (B, per_cell, dim): any heading, scored by the nearest
            return (every * w[:, :, None, None]).sum(dim=1)
        return (every.mean(dim=2) * w[:, :, None]).sum(dim=1)

    def latent_states(self, states: NDArray[np.float64]) -> torch.Tensor:
        """s = W_q o of each robot (B, dim), o one-hot or interpolated as the options say."""
        if self.options.readout == "cell":
            return self.model.embed(self.discretiser.nodes(states))
        nodes, weights = self.discretiser.soft_nodes(states)
        every = self._embeddings(nodes)
        return (every * torch.as_tensor(weights, dtype=every.dtype)[:, :, None]).sum(dim=1)

    def goal_nodes(self, targets: ArrayLike) -> NDArray[np.int64]:
        """Every node of each target's cell, (B, n_headings * n_steer): the goal sets of the BFS reference."""
        return self._cell_nodes(self._cells(np.atleast_2d(np.asarray(targets, dtype=np.float64))))

    def _cell_nodes(self, cells: NDArray[np.int64]) -> NDArray[np.int64]:
        """Every node (all heading and steering bins) of each position cell: shape cells.shape + (per_cell,)."""
        return cells[..., None] * self._per_cell + np.arange(self._per_cell)

    def _embeddings(self, nodes: NDArray[np.int64]) -> torch.Tensor:
        """Columns of W_q for an array of nodes: shape nodes.shape + (dim,)."""
        return self.model.W_q[:, torch.as_tensor(nodes.reshape(-1))].T.reshape(*nodes.shape, -1)

    def act(
        self,
        states: ArrayLike,
        targets: ArrayLike,
        action_mask: ArrayLike | None = None,
    ) -> NDArray[np.int64]:
        """One env action per robot.

        Args:
            states: observations (B × k, x and y first, then theta and steer where the type has them).
            targets: target (x, y) per robot, B × 2 (m); NaN rows mean "no target: stop".
            action_mask: the env's ``action_mask`` per robot (B × n_env_actions), or None.

        Returns:
            env actions, shape (B,).
        """
        s = np.atleast_2d(np.asarray(states, dtype=np.float64))
        t = np.atleast_2d(np.asarray(targets, dtype=np.float64))
        actions = np.full(len(s), self.stop_action, dtype=np.int64)
        nodes = self.discretiser.nodes(s)
        active = np.isfinite(t).all(axis=1)
        arrived = np.zeros(len(s), dtype=bool)
        if active.any():
            if self.options.arrive_radius is None:
                arrived[active] = self._cells(s[active]) == self._cells(t[active])
            else:
                arrived[active] = np.hypot(*(s[active, :2] - t[active, :2]).T) <= self.options.arrive_radius
            active &= ~arrived
        if self.hold is not None:
            due = self.hold.due(nodes, s, t, action_mask)
            coast = self.hold.coasting(s, t, arrived) if self.options.approach else np.zeros(len(s), dtype=bool)
            self.hold.release(~active & ~coast)
            actions[coast] = self.hold.held()[coast]
        if self.hold is not None and self.options.commit and active.any():
            due &= ~self._committed(active & due, nodes, s, t, action_mask)
        if not active.any():
            return actions
        stuck = self._stalled(s, nodes)
        idx = np.flatnonzero(active)
        if self.hold is not None:  # only robots at a new node (or whose hold ended) ask the CML
            actions[idx] = self.hold.held()[idx]
            idx = idx[due[idx]]
            if len(idx) == 0:
                self.hold.record(idx, nodes[idx], actions[idx], t[idx])
                return actions
        mask = None if action_mask is None else np.asarray(action_mask)[idx]
        if stuck is not None:
            motion = np.ones((len(s), self.coding.n_motion + 1), dtype=bool)
            if action_mask is not None:
                motion[:] = np.asarray(action_mask).astype(bool)
            free = motion[:, : self.coding.n_motion] & ~stuck
            use = free.any(axis=1)  # all motions ruled out: forget the memory, keep the gating
            motion[use, : self.coding.n_motion] = free[use]
            mask = motion[idx].astype(np.int8)
        goals = self.goal_states(s[idx], t[idx])
        latent = self.latent_states(s[idx])
        if self.detour is not None and mask is not None:
            u = ((goals - latent) @ self.model.W_v).numpy()  # eq. 5, ungated
            gap = torch.linalg.vector_norm(goals - latent, dim=1).numpy()
            mask = self.detour.restrict(idx, u, gap, np.hypot(*(s[idx, :2] - t[idx, :2]).T), t[idx, :2], mask)
        code_mask = self.coding.code_mask(nodes[idx], mask)
        if not code_mask.any(axis=1).all():
            # every motion is blocked for some robot: it waits (stop) rather than crash into something
            blocked = ~code_mask.any(axis=1)
            code_mask[blocked] = self.coding.code_mask(nodes[idx][blocked])
            keep = ~blocked
        else:
            keep = np.ones(len(idx), dtype=bool)
        if self.options.readout == "cell":
            latent = None  # the planner embeds the nodes itself
        codes = self.planner.act(nodes[idx], goals, code_mask, agents=idx, states=latent)
        chosen = self.coding.actions(codes)
        actions[idx[keep]] = chosen[keep]
        if self.hold is not None:
            actions[idx[~keep]] = self.stop_action
            actions[idx] = self.hold.record(idx, nodes[idx], actions[idx], t[idx], s[idx])
        if self.options.unstick:
            self._previous = (s.copy(), nodes, actions.copy())
        return actions

    def _committed(self, asking: NDArray[np.bool_], nodes: NDArray[np.int64], states: NDArray[np.float64],
                   targets: NDArray[np.float64], action_mask: ArrayLike | None) -> NDArray[np.bool_]:
        """Robots (of ``asking``) that keep their held drive at their new node (``options.commit``)."""
        held = self.hold.held()
        keep = asking & np.isin(held, self.hold.drives) & (nodes != self.hold.node()) & (self.hold.node() >= 0)
        if action_mask is not None:
            keep &= np.asarray(action_mask)[np.arange(len(held)), held] != 0
        rows = np.flatnonzero(keep)
        if len(rows) == 0:
            return keep
        goals = self.goal_states(states[rows], targets[rows])
        if goals.ndim == 2:
            goals = goals[:, None, :]
        r = goals - self.latent_states(states[rows])[:, None, :]  # (k, G, dim)
        v = self.model.W_v[:, torch.as_tensor(self.coding.codes(nodes[rows], held[rows]))].T  # (k, dim)
        before = (r * r).sum(dim=2).amin(dim=1)
        after = ((r - v[:, None, :]) ** 2).sum(dim=2).amin(dim=1)
        closes_in = (after < before).numpy()
        keep[rows[~closes_in]] = False
        kept = rows[closes_in]
        self.hold.record(kept, nodes[kept], held[kept], targets[kept], states[kept], age=False)
        return keep

    def _stalled(self, states: NDArray[np.float64], nodes: NDArray[np.int64]) -> NDArray[np.bool_] | None:
        """Per robot, the motions ruled out at its node by the unsticking memory (None when off)."""
        if not self.options.unstick:
            return None
        self._period += 1
        n = len(states)
        if self._blocked_until.shape[0] != n or self._previous is None or len(self._previous[0]) != n:
            self._blocked_until = np.zeros((n, self.coding.n_motion), dtype=np.int64)
            return self._blocked_until > self._period
        before, before_nodes, before_actions = self._previous
        moved = np.hypot(*(states[:, :2] - before[:, :2]).T) >= STALL_MOVE
        if states.shape[1] >= 3 and self.discretiser.agent_type != "holonomic":
            turn = np.abs((states[:, 2] - before[:, 2] + np.pi) % (2 * np.pi) - np.pi)
            moved |= turn >= STALL_TURN
        self._blocked_until[nodes != before_nodes] = 0
        blocked = (~moved) & (before_actions < self.coding.n_motion) & (nodes == before_nodes)
        rows = np.flatnonzero(blocked)
        self._blocked_until[rows, before_actions[rows]] = self._period + self.options.unstick
        return self._blocked_until > self._period

    def _cells(self, xy: NDArray[np.float64]) -> NDArray[np.int64]:
        """Position-cell index of each row's x, y (the node with heading and steering bins dropped)."""
        padded = np.zeros((len(xy), 4))
        padded[:, :2] = xy[:, :2]
        return self.discretiser.nodes(padded) // self._per_cell
