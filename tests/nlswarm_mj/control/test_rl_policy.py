"""The RL controller's arrival: the CML's settle rule stops a robot at its target and keeps it stopped."""

from __future__ import annotations

import numpy as np
import pytest

from nlswarm_mj import parallel_env
from nlswarm_mj.app.rl_checkpoint import load_rl, shipped_rl_checkpoint
from nlswarm_mj.app.evaluation import stack_masks
from nlswarm_mj.control.rl_policy import ARRIVE_RADIUS, RLController, RLOptions
from nlswarm_mj.control.settle import MARGIN

STOP = 4  # holonomic: up, down, left, right, stop


@pytest.fixture(scope="module")
def policy() -> RLController:
    return load_rl(shipped_rl_checkpoint("holonomic")).controller


def _episode(policy: RLController, poses: np.ndarray, targets_at, periods: int):
    """Step a gated kinematic swarm under ``policy``; ``targets_at(k)`` gives period k's targets.
    Returns every period's actions and the states after it."""
    env = parallel_env(agent_types=["holonomic"] * len(poses), n_agents=len(poses), backend="kinematic",
                       gating=True, max_cycles=10**6)
    obs, infos = env.reset(seed=0, options={"poses": poses})
    policy.reset()
    actions, states = [], []
    for k in range(periods):
        targets = targets_at(k)
        env.set_targets(targets)
        s = np.stack(list(obs.values())).astype(np.float64)
        a = policy.act(s, targets, stack_masks(infos, env.possible_agents))
        obs, _, _, _, infos = env.step(dict(zip(env.possible_agents, a.tolist())))
        actions.append(a)
        states.append(np.stack(list(obs.values())).astype(np.float64))
    env.close()
    return np.array(actions), np.array(states)


def test_rl_robot_next_to_its_target_stops_and_stays_stopped(policy):
    """Robots placed within the arrival radius stop at once and never move again: reached."""
    poses = np.array([[-2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, -1.0, 0.0]])
    targets = poses[:, :2] + [[0.15, 0.0], [0.0, -0.1], [0.12, 0.12]]
    actions, states = _episode(policy, poses, lambda k: targets, 100)
    assert (actions == STOP).all()
    np.testing.assert_array_equal(states[:, :, :2], np.broadcast_to(poses[:, :2], states[:, :, :2].shape))
    assert (states[:, :, 2:] == 0).all()  # vx, vy: at rest every period


def test_rl_robot_drives_in_then_holds_until_its_target_moves_beyond_the_margin(policy):
    """From 2 m away the policy drives in and stops within the radius; a target nudged by less than
    the margin leaves it stopped, one moved a metre sends it on and it stops again at the new one."""
    poses = np.array([[-2.0, 0.0, 0.0]])
    first, nudged, moved = np.array([[0.0, 0.0]]), np.array([[0.0, MARGIN / 2]]), np.array([[0.0, 1.0]])

    def targets_at(k: int) -> np.ndarray:
        return first if k < 150 else nudged if k < 200 else moved

    actions, states = _episode(policy, poses, targets_at, 350)
    distance = np.linalg.norm(states[:, 0, :2] - np.array([targets_at(k)[0] for k in range(350)]), axis=1)
    stopped_at = int(np.argmax(actions[:, 0] == STOP))
    assert 0 < stopped_at < 150 and distance[stopped_at] <= ARRIVE_RADIUS + 1e-9
    assert (actions[stopped_at:200, 0] == STOP).all()  # held, the nudge included
    assert (actions[200:, 0] != STOP).any()  # the moved target is beyond the margin: it drives on
    assert (actions[-50:, 0] == STOP).all() and distance[-1] <= ARRIVE_RADIUS
    assert np.linalg.norm(states[-1, 0, 2:]) == 0


def test_without_the_rule_the_network_alone_decides(policy):
    """``RLOptions(settle=None)`` is the bare network (as trained): its actions are the masked argmax
    of its logits, stop or not, even within the radius."""
    bare = RLController(policy.agent_type, policy.weights(), policy.arena_size, RLOptions(settle=None))
    rng = np.random.default_rng(3)
    states = np.column_stack([rng.uniform(-4, 4, (50, 2)), np.zeros((50, 2))])
    angle = rng.uniform(0, 2 * np.pi, 50)
    targets = states[:, :2] + 0.2 * np.column_stack([np.cos(angle), np.sin(angle)])  # 0.2 m < ARRIVE_RADIUS
    masks = np.ones((50, 5), dtype=np.int8)
    np.testing.assert_array_equal(bare.act(states, targets, masks), bare.logits(states, targets).argmax(axis=1))
    assert (policy.act(states, targets, masks) == STOP).all()  # with the rule every one has arrived
    with pytest.raises(ValueError, match="radius > 0"):
        RLController(policy.agent_type, policy.weights(), policy.arena_size, RLOptions(settle=0.0))
