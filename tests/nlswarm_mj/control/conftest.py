"""Shared by the bicycle arrival tests: one bicycle driven by a controller on a simulator."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from nlswarm_mj.sim.env import parallel_env


def drive_bicycle(controller, pose, target, steps: int = 200, sim: str = "kinematic") -> tuple[float, np.ndarray]:
    """One bicycle from ``pose`` towards ``target`` on ``sim``, gating off (as ``nlswarm evaluate``):
    its final distance to the target and the actions it was sent."""
    env = parallel_env(agent_types="bicycle", backend=sim, n_agents=1, gating=False, max_cycles=10**6)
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
