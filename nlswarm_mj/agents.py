"""Agent types of the source paper's Table I: their observations and discrete actions.

One place for the names, so the simulators, the discretiser, the CML bridge and the
renderer agree. Units: metres, seconds, radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

AGENT_TYPES: tuple[str, ...] = ("holonomic", "tank", "bicycle")


@dataclass(frozen=True)
class AgentSpec:
    """What one agent type observes and which discrete actions it has."""

    name: str
    observation: tuple[str, ...]
    """Names of the observation components, in order (Table I)."""
    actions: tuple[str, ...]
    """Names of the discrete actions, in order of their index."""


SPECS: dict[str, AgentSpec] = {
    "holonomic": AgentSpec(
        "holonomic",
        observation=("x", "y", "vx", "vy"),
        actions=("up", "down", "left", "right", "stop"),
    ),
    "tank": AgentSpec(
        "tank",
        observation=("x", "y", "theta", "v", "omega"),
        actions=("forward", "backward", "rotate_left", "rotate_right", "stop"),
    ),
    "bicycle": AgentSpec(
        "bicycle",
        observation=("x", "y", "theta", "steer", "v", "omega"),
        # forward/backward drive straight (steering 0); the four steering actions set the
        # steering angle to one of BICYCLE_STEER_ANGLES and drive forward at the same time,
        # so every action is a motion primitive that moves the robot.
        # Every type ends with ``stop`` (zero set-points; the bicycle also centres its steering):
        # Table I has no way to stay put, but a robot that reached its target must hold it.
        actions=(
            "forward", "backward", "steer_hard_left", "steer_left", "steer_right", "steer_hard_right", "stop",
        ),
    ),
}

BICYCLE_STEER_ANGLES: tuple[float, ...] = (0.5236, 0.2618, -0.2618, -0.5236)
"""Steering set-points (rad) of bicycle actions 2..5: +30°, +15°, -15°, -30° (left is +)."""

HOLONOMIC_WORLD_ANGLE: dict[str, float] = {
    "up": math.pi / 2, "down": -math.pi / 2, "left": math.pi, "right": 0.0, "stop": math.nan,
}
"""World-frame direction (rad) of each holonomic action: up is +y, right is +x; stop moves nowhere."""

BICYCLE_WHEELBASE = 0.35
"""Distance between the bicycle's axles (m), the world's default (``WorldConfig.bicycle_wheelbase``): a
held steer drives a circle of radius L / tan(steer), which the controller's close-in manoeuvre plans with."""

BICYCLE_MAX_STEER = 0.5236
"""Steering limit of the bicycle (rad), ±30°."""


def check_agent_types(agent_types: str | list[str] | tuple[str, ...], n_agents: int) -> tuple[str, ...]:
    """Expand and validate ``agent_types`` into one type name per agent.

    Args:
        agent_types: one type name for all agents, ``"mixed"`` (cycling through the three types),
            or a sequence with one name per agent.
        n_agents: number of agents (>= 1).

    Returns:
        A tuple of ``n_agents`` type names.

    Raises:
        ValueError: n_agents < 1, an unknown type name, or a sequence of the wrong length.
    """
    if not isinstance(n_agents, int) or isinstance(n_agents, bool) or n_agents < 1:
        raise ValueError(f"n_agents must be a whole number >= 1, got {n_agents!r}")
    if isinstance(agent_types, str):
        if agent_types == "mixed":
            return tuple(AGENT_TYPES[i % len(AGENT_TYPES)] for i in range(n_agents))
        agent_types = [agent_types] * n_agents
    types = tuple(agent_types)
    if len(types) != n_agents:
        raise ValueError(f"agent_types has {len(types)} entries but n_agents is {n_agents}")
    for t in types:
        if t not in SPECS:
            raise ValueError(f"unknown agent type {t!r}; allowed: {', '.join(AGENT_TYPES)} or 'mixed'")
    return types
