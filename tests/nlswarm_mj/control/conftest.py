"""Shared by the control tests: one bicycle driven by a controller on a simulator (the bicycle arrival tests);
one tank planned by the shipped controller among robots standing still (the tank detour tests)."""

from __future__ import annotations

from collections.abc import Callable

import math

import numpy as np
import pytest

from nlswarm_mj.app import training
from nlswarm_mj.sim.env import parallel_env

TANK_STOP = 4
"""The tank's env action ``stop`` (forward, backward, rotate_left, rotate_right, stop)."""


def drive_bicycle(controller, pose, target, steps: int = 200, sim: str = "kinematic",
                  arena_size: float = 10.0) -> tuple[float, np.ndarray]:
    """One bicycle from ``pose`` towards ``target`` on ``sim`` in an ``arena_size`` m arena, gating off
    (as ``nlswarm evaluate``): its final distance to the target and the actions it was sent."""
    env = parallel_env(agent_types="bicycle", backend=sim, n_agents=1, gating=False, max_cycles=10**6,
                       arena_size=arena_size)
    targets = np.asarray([target], dtype=np.float64)
    try:
        obs, infos = env.reset(seed=0, options={"poses": np.asarray([pose], dtype=np.float64)})
        env.set_targets(targets)
        name, actions = env.possible_agents[0], []
        for _ in range(steps):
            state = obs[name][None].astype(np.float64)
            actions.append(int(controller.act(state, targets, infos[name]["action_mask"][None])[0]))
            obs, _, _, _, infos = env.step({name: actions[-1]})
        return float(np.hypot(*(obs[name][:2] - targets[0]))), np.array(actions)
    finally:
        env.close()


@pytest.fixture
def drive() -> Callable[..., tuple[float, np.ndarray]]:
    """:func:`drive_bicycle`."""
    return drive_bicycle


def drive_tank_among(poses: np.ndarray, robot: int, target: tuple[float, float], periods: int,
                     scripted: Callable[[int], dict[str, int]] = lambda k: {},
                     controller=None) -> tuple[np.ndarray, np.ndarray]:
    """``robot`` planned by the shipped kinematic tank controller (or ``controller``) toward ``target`` under the
    run's gate (±60°, 0.35 m), the other robots stopped but for ``scripted(period)`` ({agent name: action}): its
    positions (periods + 1 × 2) and the actions it was sent."""
    controller = training.load_default("tank", "kinematic").controller if controller is None else controller
    env = parallel_env(agent_types="tank", backend="kinematic", n_agents=len(poses), clearance=0.35,
                       gate_cone=math.radians(60), max_cycles=10**6)
    name, goal = f"agent_{robot}", np.array([target], dtype=np.float64)
    targets = np.full((len(poses), 2), np.nan)
    targets[robot] = target
    try:
        obs, infos = env.reset(seed=0, options={"poses": poses})
        env.set_targets(targets)
        path, actions = [obs[name][:2]], []
        for k in range(periods):
            step = {**dict.fromkeys(env.possible_agents, TANK_STOP), **scripted(k)}
            state = obs[name][None].astype(np.float64)
            step[name] = int(controller.act(state, goal, infos[name]["action_mask"][None])[0])
            actions.append(step[name])
            obs, _, _, _, infos = env.step(step)
            path.append(obs[name][:2])
        return np.array(path, dtype=np.float64), np.array(actions)
    finally:
        env.close()


@pytest.fixture
def drive_tank() -> Callable[..., tuple[np.ndarray, np.ndarray]]:
    """:func:`drive_tank_among`."""
    return drive_tank_among
