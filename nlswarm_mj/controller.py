"""The CML as the swarm's controller: observations and targets in, one env action per agent out.

This is where the layers meet (STYLE.md §3): the discretiser turns each robot's observation into
a graph node, the task controller's target becomes a goal in the CML's latent space, the lidar's
action mask gates the codes, and the CML (``cml.Planner``) decides for all robots of one type in
one call.

Goals. ``goal="paper"`` is the source paper's target observation: target (x, y), every other
component masked to the robot's current value, discretised to one node (so a tank must reach the
cell *and* keep its current heading bin). ``goal="cell"`` accepts every node of the target cell
(any heading, any steering): the goal state s* is the mean embedding of those nodes.

Read-out. ``readout="cell"`` is the paper's: the observation is the one-hot node of the robot's
cell, s = W_q o. Inside the goal cell s = s*, so the CML cannot say where in the cell the target
lies, and a robot that stops on entering its goal cell may be up to a cell diagonal (0.71 m for
0.5 m cells) from its target. ``readout="interpolated"`` feeds the CML a population code instead:
o spreads over the four nearest cell centres with bilinear weights (``Discretiser.soft_nodes``),
for the robot and for its target, so s and s* vary smoothly with position and eq. 5 keeps
pointing at the target inside its cell. The learned W_q, W_v are the same; only eq. 1's
observation vector is soft.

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
from nlswarm_mj.action_coding import ActionCoding
from nlswarm_mj.discretise import Discretiser

GOALS: tuple[str, ...] = ("cell", "paper")
READOUTS: tuple[str, ...] = ("cell", "interpolated")


@dataclass(frozen=True)
class PlannerOptions:
    """How the CML plans (all options keep it a CML: W_q, W_v and eq. 5 only)."""

    lookahead: int = 1
    """Action sequences of this length imagined in latent space (1 = the paper's greedy planner)."""
    revisit_memory: int = 0
    """Decisions each robot remembers to break loops (0 = off, the paper)."""
    goal: str = "cell"
    """``cell`` (any heading at the target cell) or ``paper`` (target obs masked to current values)."""
    readout: str = "cell"
    """Observation code: ``cell`` (one-hot node, the paper) or ``interpolated`` (bilinear population code)."""
    arrive_radius: float | None = None
    """Distance to the target (m) at which a robot stops; None = on entering the target's cell."""

    def __post_init__(self) -> None:
        if self.goal not in GOALS:
            raise ValueError(f"unknown goal mode {self.goal!r}; allowed: {', '.join(GOALS)}")
        if self.readout not in READOUTS:
            raise ValueError(f"unknown read-out {self.readout!r}; allowed: {', '.join(READOUTS)}")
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

    def reset(self) -> None:
        """Forget the planner's per-robot memory (a new episode)."""
        self.planner.reset()

    def goal_states(self, states: NDArray[np.float64], targets: NDArray[np.float64]) -> torch.Tensor:
        """s* of each robot (B, dim) for its target (x, y)."""
        if self.options.goal == "paper":
            masked = np.array(states, dtype=np.float64, copy=True)
            masked[:, :2] = targets
            return self.latent_states(masked)
        padded = np.zeros((len(targets), 4))
        padded[:, :2] = targets[:, :2]
        if self.options.readout == "interpolated":
            nodes, weights = self.discretiser.soft_nodes(padded)  # heading bin 0: dropped below
            cells = nodes // self._per_cell
        else:
            cells, weights = self._cells(padded)[:, None], np.ones((len(targets), 1))
        sets = cells[:, :, None] * self._per_cell + np.arange(self._per_cell)[None, None, :]  # B × k × per_cell
        every = self.model.W_q[:, torch.as_tensor(sets.reshape(-1))].T.reshape(*sets.shape, -1)
        w = torch.as_tensor(weights, dtype=every.dtype)
        return (every.mean(dim=2) * w[:, :, None]).sum(dim=1)

    def latent_states(self, states: NDArray[np.float64]) -> torch.Tensor:
        """s = W_q o of each robot (B, dim), o one-hot or interpolated as the options say."""
        if self.options.readout == "cell":
            return self.model.embed(self.discretiser.nodes(states))
        nodes, weights = self.discretiser.soft_nodes(states)
        every = self.model.W_q[:, torch.as_tensor(nodes.reshape(-1))].T.reshape(*nodes.shape, -1)
        return (every * torch.as_tensor(weights, dtype=every.dtype)[:, :, None]).sum(dim=1)

    def goal_nodes(self, targets: ArrayLike) -> NDArray[np.int64]:
        """Every node of each target's cell, (B, n_headings * n_steer): the goal sets of the BFS reference."""
        cells = self._cells(np.atleast_2d(np.asarray(targets, dtype=np.float64)))
        return cells[:, None] * self._per_cell + np.arange(self._per_cell)[None, :]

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
        if active.any():
            arrived = np.zeros(len(s), dtype=bool)
            if self.options.arrive_radius is None:
                arrived[active] = self._cells(s[active]) == self._cells(t[active])
            else:
                arrived[active] = np.hypot(*(s[active, :2] - t[active, :2]).T) <= self.options.arrive_radius
            active &= ~arrived
        if not active.any():
            return actions
        idx = np.flatnonzero(active)
        mask = None if action_mask is None else np.asarray(action_mask)[idx]
        code_mask = self.coding.code_mask(nodes[idx], mask)
        if not code_mask.any(axis=1).all():
            # every motion is blocked for some robot: it waits (stop) rather than crash into something
            blocked = ~code_mask.any(axis=1)
            code_mask[blocked] = self.coding.code_mask(nodes[idx][blocked])
            keep = ~blocked
        else:
            keep = np.ones(len(idx), dtype=bool)
        goals = self.goal_states(s[idx], t[idx])
        latent = None if self.options.readout == "cell" else self.latent_states(s[idx])
        codes = self.planner.act(nodes[idx], goals, code_mask, agents=idx, states=latent)
        chosen = self.coding.actions(codes)
        actions[idx[keep]] = chosen[keep]
        return actions

    def _cells(self, xy: NDArray[np.float64]) -> NDArray[np.int64]:
        """Position-cell index of each row's x, y (the node with heading and steering bins dropped)."""
        padded = np.zeros((len(xy), 4))
        padded[:, :2] = xy[:, :2]
        return self.discretiser.nodes(padded) // self._per_cell
