"""The tank detour forgets a way it saw blocked: a tank boxed in by four robots, one of which
then drives off, takes the way that opened and reaches its target (kinematic simulator, the
run's gate ±60°, 0.35 m). Remembering every way as blocked for as long as it stood in its cell,
it waited there to the end (formation bench, development seeds 67 and 70)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nlswarm_mj.app import training
from nlswarm_mj.control import tank_detour
from nlswarm_mj.sim.env import parallel_env

FORWARD, BACKWARD, STOP = 0, 1, 4  # the tank's env actions (forward, backward, rotate_left, rotate_right, stop)

# robot 0 in a cell's centre, its target 2.1 m north-east; robots 1-4 parked 0.6 m north, east, west
# and south of it (each vetoes one of its four world moves); robot 3, the west one, backs off after 6 s
START = np.array([[0.25, 0.25, 0.0], [0.25, 0.85, 0.0], [0.85, 0.25, 0.0], [-0.35, 0.25, 0.0], [0.25, -0.35, 0.0]])
TARGET = np.array([[1.75, 1.75]])
LEAVES, LEAVING = 60, 20  # the west robot drives backward (west) 2 m from period 60


def _tank_after(periods: int) -> tuple[np.ndarray, np.ndarray]:
    """Robot 0 planned by the shipped tank controller, the others scripted; its final state and actions."""
    controller = training.load_default("tank", "kinematic").controller
    env = parallel_env(agent_types="tank", backend="kinematic", n_agents=len(START), clearance=0.35,
                       gate_cone=math.radians(60), max_cycles=10**6)
    try:
        obs, infos = env.reset(seed=0, options={"poses": START})
        env.set_targets(np.r_[TARGET, np.full((len(START) - 1, 2), np.nan)])
        actions = []
        for k in range(periods):
            step = dict.fromkeys(env.possible_agents, STOP)
            state = obs["agent_0"][None].astype(np.float64)
            step["agent_0"] = int(controller.act(state, TARGET, infos["agent_0"]["action_mask"][None])[0])
            if LEAVES <= k < LEAVES + LEAVING:
                step["agent_3"] = BACKWARD
            actions.append(step["agent_0"])
            obs, _, _, _, infos = env.step(step)
        return obs["agent_0"].astype(np.float64), np.array(actions)
    finally:
        env.close()


def test_a_boxed_in_tank_takes_the_way_that_opened_and_reaches_its_target() -> None:
    state, actions = _tank_after(400)
    assert np.hypot(*(state[:2] - TARGET[0])) <= 0.5
    assert (actions[-20:] == STOP).all()  # and it stopped there


def test_remembering_a_blocked_way_for_ever_leaves_the_tank_waiting_in_its_cell(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(tank_detour, "FORGET", 10**9)  # the follower's memory as it was: until the cell changes
    state, actions = _tank_after(400)
    assert np.hypot(*(state[:2] - START[0, :2])) < 0.1 and (actions[-100:] == STOP).all()
