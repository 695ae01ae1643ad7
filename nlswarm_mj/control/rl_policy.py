"""A deep-RL policy as a robot controller: the same arrays in and actions out as the CML's.

The policy is a multilayer perceptron trained with masked PPO (``nlswarm_mj/app/rl_training.py``)
and shared by every robot of one type. It sees what the CML controller sees, no more: the
robot's Table I observation, its target and the lidar gate's action mask. So it runs wherever a
CML runs (both simulators, ``nlswarm run``, ``nlswarm evaluate``) and the comparison is made on
equal information. The mask is not a network input: it only removes gated actions from the
choice, so a policy trained with gating also acts with gating off (every action permitted).

Inference is a numpy forward pass over the saved weights (no RL library, no torch): tanh hidden
layers, then one logit per action; the chosen action is the permitted one with the highest logit
(the policy's mode). A robot with no target (NaN row) or with every action gated stops.

Arrival is the CML's rule, not the network's choice: the greedy policy hovers a few centimetres
from its target and does not pick ``stop`` (training rewards choosing it once, within 0.5 m, and
then ends the robot's episode: holding still is never rewarded; BENCHMARKS.md, "Deep-RL
baseline"), so a formation was never "reached" (every robot within the success radius *and*
stopped). The controller therefore stops a robot by
the CML's settle rule (``nlswarm_mj.control.settle``): within :data:`ARRIVE_RADIUS` of its target
it has arrived and stops, and it stays stopped until pushed 5 cm beyond where it arrived; then
the policy takes it back. Both controllers stop by the same rule, so their comparison is fair.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nlswarm_mj.agents import SPECS
from nlswarm_mj.control.located import target_distances
from nlswarm_mj.control.settle import Settle

HEADING_TYPES = ("tank", "bicycle")
"""Types whose moves are in the body frame: their target is also given in the robot's frame."""


def feature_count(agent_type: str) -> int:
    """Width of :func:`policy_features` for one robot type."""
    spec = SPECS[agent_type]
    heading = "theta" in spec.observation
    own = len(spec.observation) - 2 - heading  # x, y and theta enter transformed
    return 8 + own + (6 if heading else 0)


def policy_features(
    agent_type: str, states: ArrayLike, targets: ArrayLike, arena_size: float
) -> NDArray[np.float32]:
    """The network input of each robot (B × :func:`feature_count`), float32.

    Scaled so that every column is of order one: position and target offset over half the arena,
    the unit direction to the target, the distance (half-arena units and clipped metres, which
    resolves the last metre where the robot must stop), the type's other Table I components as
    they are (m/s, rad/s, rad) and, for robots with a heading, cos/sin of it and the target's
    offset and direction in the robot's frame.

    Args:
        agent_type: the robot type (all rows are of it).
        states: (B, k) Table I observations of that type.
        targets: (B, 2) targets (m); NaN rows give zeros (the controller stops those robots).
        arena_size: arena side (m).
    """
    spec = SPECS[agent_type]
    s = np.asarray(states, dtype=np.float64)
    t = np.nan_to_num(np.asarray(targets, dtype=np.float64) - s[:, :2])
    half = arena_size / 2.0
    dist = np.linalg.norm(t, axis=1, keepdims=True)
    unit = t / np.maximum(dist, 1e-6)
    own = [c for c in range(2, len(spec.observation)) if spec.observation[c] != "theta"]
    columns = [s[:, :2] / half, t / half, unit, dist / half, np.minimum(dist, 1.0), s[:, own]]
    if "theta" in spec.observation:
        theta = s[:, spec.observation.index("theta")]
        c, n = np.cos(theta)[:, None], np.sin(theta)[:, None]
        body = np.concatenate([t[:, :1] * c + t[:, 1:] * n, -t[:, :1] * n + t[:, 1:] * c], axis=1)
        columns += [c, n, body / half, body / np.maximum(dist, 1e-6)]
    return np.concatenate(columns, axis=1).astype(np.float32)


ARRIVE_RADIUS = 0.25
"""Metres from its target within which a robot has arrived and stops: the shipped holonomic CML's
``PlannerOptions.arrive_radius`` (half a 0.5 m cell; the success radius is the whole cell)."""


@dataclass(frozen=True)
class RLOptions:
    """How the policy acts (saved nowhere: these are the controller's, not the network's)."""

    deterministic: bool = True
    """Always the most likely permitted action (the policy's mode)."""
    settle: float | None = ARRIVE_RADIUS
    """The CML's settle rule with this radius (m): arrived robots stop and stay stopped (module
    docstring); None = the network alone decides when to stop (how the policy was trained)."""


class RLController:
    """One type's trained policy network, acting for all robots of that type in one call.

    Args:
        agent_type: the robot type it was trained for.
        weights: ``{"hidden.K.weight", "hidden.K.bias", "logits.weight", "logits.bias"}`` numpy
            arrays (out × in, as a torch Linear stores them).
        arena_size: the arena (m) it was trained in (its feature scale).
        options: how it acts (the arrival rule).

    Raises:
        ValueError: weights that do not chain from the type's features to its actions, or a
            settle radius that is not > 0 m.
    """

    def __init__(self, agent_type: str, weights: Mapping[str, ArrayLike], arena_size: float,
                 options: RLOptions = RLOptions()) -> None:
        if agent_type not in SPECS:
            raise ValueError(f"unknown agent type {agent_type!r}; allowed: {', '.join(SPECS)}")
        self.agent_type = agent_type
        self.arena_size = float(arena_size)
        self.options = options
        self.arrival = None if options.settle is None else Settle(options.settle)
        """The CML's settle piece, which remembers who has arrived (None: the network decides)."""
        depth = sum(1 for k in weights if k.startswith("hidden.") and k.endswith(".weight"))
        names = [f"hidden.{k}" for k in range(depth)] + ["logits"]
        try:
            self.layers = [
                (np.asarray(weights[f"{n}.weight"], np.float64), np.asarray(weights[f"{n}.bias"], np.float64))
                for n in names
            ]
        except KeyError as err:
            raise ValueError(f"policy weights lack {err.args[0]!r}") from None
        width = feature_count(agent_type)
        for n, (w, b) in zip(names, self.layers):
            if w.ndim != 2 or w.shape[1] != width or b.shape != (w.shape[0],):
                raise ValueError(f"policy layer {n!r} has shape {w.shape} / {b.shape}; expected (·, {width})")
            width = w.shape[0]
        if width != len(SPECS[agent_type].actions):
            raise ValueError(f"policy gives {width} logits; {agent_type} robots have {len(SPECS[agent_type].actions)} actions")

    def weights(self) -> dict[str, NDArray[np.float32]]:
        """The policy's tensors by name (``hidden.K.weight``, ..., ``logits.bias``), float32 copies."""
        names = [f"hidden.{k}" for k in range(len(self.layers) - 1)] + ["logits"]
        out = {}
        for n, (w, b) in zip(names, self.layers):
            out[f"{n}.weight"] = np.ascontiguousarray(w, dtype=np.float32)
            out[f"{n}.bias"] = np.ascontiguousarray(b, dtype=np.float32)
        return out

    def logits(self, states: ArrayLike, targets: ArrayLike) -> NDArray[np.float64]:
        """(B, A) action logits before masking."""
        h = policy_features(self.agent_type, states, targets, self.arena_size).astype(np.float64)
        for w, b in self.layers[:-1]:
            h = np.tanh(h @ w.T + b)
        w, b = self.layers[-1]
        return h @ w.T + b

    def act(self, states: ArrayLike, targets: ArrayLike, masks: ArrayLike) -> NDArray[np.int64]:
        """One env action per robot: the permitted action with the highest logit; ``stop`` for a
        robot that has arrived (``options.settle``), has no target or has every action gated."""
        stop = len(SPECS[self.agent_type].actions) - 1
        s = np.asarray(states, dtype=np.float64)
        if len(s) == 0:
            return np.zeros(0, dtype=np.int64)
        t = np.asarray(targets, dtype=np.float64)
        m = np.asarray(masks)[:, : stop + 1].astype(bool)
        scores = np.where(m, self.logits(s, t), -np.inf)
        actions = scores.argmax(axis=1)
        has_target = np.isfinite(t).all(axis=1)
        idle = ~has_target | ~m.any(axis=1)
        if self.arrival is not None:
            idle |= self.arrival.arrived(target_distances(s, t), has_target, np.zeros(len(s), dtype=bool))
        return np.where(idle, stop, actions).astype(np.int64)

    def reset(self) -> None:
        """Forget who has arrived (a new episode); the network itself has no memory between periods."""
        if self.arrival is not None:
            self.arrival.reset()
