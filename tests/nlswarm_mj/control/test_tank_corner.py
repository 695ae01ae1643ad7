"""A tank that starts in an arena corner drives out to its target (kinematic simulator, the run's gate
±60°, 0.35 m). Within about 0.39 m of both walls the gate vetoes the drives of all four heading bins,
forward and backward (the rays at ±45° of each read a wall nearer than radius + clearance = 0.55 m);
only headings near the corner's diagonal are free. The tank detour, which probes the bins, waited there
for every command, 5-10 m from its targets: a lone tank at (4.7, 4.7) never moved, at any of 8 headings
and 3 targets (development scenes, issue 11 round 21). It now drives out along the free heading it saw
while turning (``nlswarm_mj.control.tank_gap``), reaches its target and stops."""

from __future__ import annotations

import math

import numpy as np
import pytest

STOP = 4  # the tank's env action ``stop``


@pytest.mark.parametrize(("corner", "heading", "target"), [
    ((4.7, 4.7), 0, (0.0, 0.0)),  # facing along the north wall; the target at the centre
    ((-4.7, 4.68), 135, (4.2, 4.4)),  # facing into the corner; the target along the north wall
    ((4.7, -4.7), 270, (-4.2, -4.2)),  # facing the south wall; the target in the far corner
])
def test_a_tank_in_an_arena_corner_drives_out_to_its_target_and_stops(drive_tank, corner, heading, target) -> None:
    path, actions = drive_tank(np.array([[*corner, math.radians(heading)]]), 0, target, 450)
    assert np.hypot(*(path[-1] - target)) <= 0.5
    assert (actions[-20:] == STOP).all()


def test_a_mujoco_tank_in_an_arena_corner_drives_out_to_its_target() -> None:
    """The same corner on MuJoCo with the shipped MuJoCo tank controller: it never moved before either."""
    from nlswarm_mj.app import training
    from nlswarm_mj.sim.env import parallel_env

    controller = training.load_default("tank", "mujoco").controller
    env = parallel_env(agent_types="tank", backend="mujoco", n_agents=1, clearance=0.35, gate_cone=math.radians(60),
                       max_cycles=10**6)
    goal = np.array([(0.0, 0.0)])
    try:
        obs, infos = env.reset(seed=0, options={"poses": np.array([[4.7, 4.7, 0.0]])})
        env.set_targets(goal)
        for _ in range(450):
            action = int(controller.act(obs["agent_0"][None].astype(np.float64), goal, infos["agent_0"]["action_mask"][None])[0])
            obs, _, _, _, infos = env.step({"agent_0": action})
        assert np.hypot(*(obs["agent_0"][:2] - goal[0])) <= 0.5
    finally:
        env.close()
