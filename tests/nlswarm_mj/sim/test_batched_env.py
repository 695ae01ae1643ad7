"""The batched env steps each of its swarms exactly as the single kinematic env, and runs episodes for learning."""

import numpy as np
import pytest

import nlswarm_mj
from nlswarm_mj.agents import SPECS
from nlswarm_mj.sim.backends.kinematic_motion import STATE
from nlswarm_mj.sim.env import parallel_env

# A crowded world (9 robots in 5 m with two boxes) so that contacts and gating happen often.
WORLD = dict(arena_size=5.0, obstacles=[(1.0, 1.0), (-1.2, -0.8, 0.4, 0.2)])
SWARMS = 3
STEPS = 80


def _pick(rng, masks, n_actions, permitted_share=0.8):
    """Mostly a permitted action, sometimes any action (so that robots do collide)."""
    permitted = rng.random(masks.shape) * masks
    anything = rng.random(masks.shape) * (np.arange(masks.shape[-1]) < n_actions[:, None])
    choice = np.where(rng.random(masks.shape[:-1])[..., None] < permitted_share, permitted, anything)
    return choice.argmax(axis=-1)


@pytest.mark.parametrize("types", ["holonomic", "tank", "bicycle", "mixed"])
def test_each_swarm_moves_and_senses_as_the_single_env(types):
    singles = [
        parallel_env(agent_types=types, n_agents=9, backend="kinematic", max_cycles=10_000, **WORLD)
        for _ in range(SWARMS)
    ]
    starts = [single.reset(seed=10 + k) for k, single in enumerate(singles)]  # obs, infos
    poses = np.stack([single.unwrapped.backend.poses() for single in singles])
    batched = nlswarm_mj.batched_env(
        num_envs=SWARMS, agent_types=types, n_agents=9, seed=0, arrival_radius=0.0,
        max_cycles=10_000, **WORLD,
    )
    obs = batched.reset(poses=poses)
    names = singles[0].possible_agents
    table_i = [
        [STATE.index(c) for c in SPECS[t].observation] for t in batched.agent_types
    ]
    masks = batched.action_mask
    rng = np.random.default_rng(1)
    collided = blocked = 0
    for step in range(STEPS + 1):
        for k, single in enumerate(singles):
            single_obs, single_infos = starts[k]
            backend = single.unwrapped.backend
            np.testing.assert_array_equal(batched.poses()[k], backend.poses(), err_msg=f"step {step}")
            np.testing.assert_array_equal(batched.lidar()[k], backend.lidar(), err_msg=f"step {step}")
            for i, name in enumerate(names):
                np.testing.assert_array_equal(obs[k, i, table_i[i]], single_obs[name])
                mask = single_infos[name]["action_mask"]
                np.testing.assert_array_equal(masks[k, i, : len(mask)], mask)
                assert not masks[k, i, len(mask):].any()
                if step:
                    assert infos["collisions"][k, i] == single_infos[name]["collisions"]
        if step == STEPS:
            break
        # each robot keeps its action a few periods (random walks that travel into each other)
        fresh = _pick(rng, masks, batched.n_actions, permitted_share=0.5)
        actions = fresh if step == 0 else np.where(rng.random(fresh.shape) < 0.3, fresh, actions)
        obs, _, terminations, truncations, infos = batched.step(actions)
        assert not terminations.any() and not truncations.any()
        masks = infos["action_mask"]
        collided += int(infos["collisions"].sum())
        blocked += int((masks[..., :5] == 0).sum())  # every type has 5 actions or more
        starts = [
            single.step({name: int(a) for name, a in zip(names, actions[k])})[::4]  # obs, infos
            for k, single in enumerate(singles)
        ]
    assert collided > 0 and blocked > 0  # the comparison covered contacts and gated actions


def test_observation_columns_hold_state_target_and_lidar():
    env = nlswarm_mj.batched_env(num_envs=2, agent_types="mixed", n_agents=6, seed=3, lidar_rays=12)
    obs = env.reset()
    assert obs.shape == (2, 6, 8 + 2 + 12) == env.observation_space.shape
    assert env.observation_columns[:10] == (*STATE, "target_dx", "target_dy")
    poses = env.poses()
    np.testing.assert_array_equal(obs[..., 0:3], poses.astype(np.float32))
    np.testing.assert_array_equal(obs[..., 8:10], (env.targets - poses[..., :2]).astype(np.float32))
    np.testing.assert_array_equal(obs[..., 10:], env.lidar().astype(np.float32))
    assert env.action_space.shape == (2, 6)
    np.testing.assert_array_equal(env.action_space.nvec[0], [5, 5, 7, 5, 5, 7])
    rng = np.random.default_rng(0)
    for _ in range(30):
        assert env.observation_space.contains(obs)
        obs, *_ = env.step(_pick(rng, env.action_mask, env.n_actions))


def test_reward_is_progress_plus_arrival_bonus_minus_collision_penalty():
    env = nlswarm_mj.batched_env(num_envs=4, agent_types="tank", n_agents=8, seed=5, **WORLD)
    env.reset()
    rng = np.random.default_rng(2)
    seen_collision = False
    for _ in range(40):
        before = np.linalg.norm(env.poses()[..., :2] - env.targets, axis=-1)
        _, rewards, terminations, _, infos = env.step(rng.integers(0, 5, size=(4, 8)))
        after = np.linalg.norm(env.poses()[..., :2] - env.targets, axis=-1)
        expected = before - after - 0.1 * infos["collisions"] + 1.0 * (terminations & infos["active"])
        np.testing.assert_allclose(rewards, np.where(infos["active"], expected, 0.0), atol=1e-6)
        seen_collision |= bool(infos["collisions"].any())
    assert seen_collision


def test_a_robot_arrives_when_it_stops_at_its_target_and_then_holds():
    env = nlswarm_mj.batched_env(num_envs=2, agent_types="holonomic", n_agents=4, seed=1)
    env.reset()
    targets = env.poses()[..., :2].copy()
    targets[0, 0] += [0.3, 0.0]  # swarm 0, robot 0: 0.3 m to go, within the 0.5 m radius
    env.set_targets(targets)
    stop, right = 4, 3
    actions = np.full((2, 4), stop)
    actions[0, 0] = right  # within reach but not stopping: not arrived
    actions[0, 1] = right  # at its target but moving: not arrived
    _, rewards, terminations, truncations, infos = env.step(actions)
    assert terminations.tolist() == [[False, False, True, True], [True] * 4]
    assert not truncations.any()
    assert infos["reset"].tolist() == [False, True]  # swarm 1 arrived entirely: a new episode
    assert rewards[0, 2] == pytest.approx(1.0) and rewards[0, 0] == pytest.approx(0.1)
    held = env.poses()[0, 2:]
    _, rewards, terminations, _, infos = env.step(np.full((2, 4), right))  # ignored for the arrived
    np.testing.assert_array_equal(env.poses()[0, 2:], held)
    assert infos["active"][0].tolist() == [True, True, False, False]
    assert rewards[0, 2:].tolist() == [0.0, 0.0] and terminations[0, 2:].all()


def test_finished_swarms_reset_with_new_starts_and_targets_and_the_final_observation():
    env = nlswarm_mj.batched_env(num_envs=3, agent_types="bicycle", n_agents=5, seed=4, max_cycles=4)
    env.reset()
    first_targets = env.targets
    for step in range(1, 9):
        obs, _, terminations, truncations, infos = env.step(np.zeros((3, 5), dtype=np.int64))
        ends = step % 4 == 0
        assert truncations.all() == ends and not terminations.any()
        assert infos["reset"].tolist() == [ends] * 3
        if ends:
            assert not np.array_equal(infos["final_observation"], obs)
            np.testing.assert_array_equal(obs[..., :2], env.poses()[..., :2].astype(np.float32))
            np.testing.assert_array_equal(obs[..., 3:8], 0.0)  # at rest at the new start
            assert not np.array_equal(env.targets, first_targets)
        else:
            np.testing.assert_array_equal(infos["final_observation"], obs)


def test_same_seed_same_episodes_and_each_swarm_draws_from_its_own_generator():
    def run(seed, num_envs):
        env = nlswarm_mj.batched_env(num_envs=num_envs, agent_types="mixed", n_agents=6, seed=seed, max_cycles=5)
        frames = [env.reset()]
        rng = np.random.default_rng(0)
        for _ in range(12):  # two auto-resets
            frames.append(env.step(rng.integers(0, 5, size=(num_envs, 6)))[0])
        return np.stack(frames)

    a, b = run(7, 3), run(7, 3)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(run(8, 3)[0], a[0])
    # swarm k's starts and targets come from its own generator: the same whatever the batch size
    np.testing.assert_array_equal(run(7, 2)[[0, 5, 10], :2], a[[0, 5, 10], :2])


def test_reset_with_a_seed_restarts_the_same_episode():
    env = nlswarm_mj.batched_env(num_envs=2, n_agents=3, seed=0)
    first = env.reset(seed=11)
    env.step(np.ones((2, 3), dtype=np.int64))
    np.testing.assert_array_equal(env.reset(seed=11), first)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(num_envs=0), "num_envs must be a whole number >= 1"),
        (dict(num_envs=2, backend="mujoco"), "unknown batched backend 'mujoco'"),
        (dict(num_envs=2, render_mode="rgb_array"), "unknown argument(s) ['render_mode']"),
        (dict(num_envs=2, agent_types="boat"), "unknown agent type 'boat'"),
        (dict(num_envs=2, max_cycles=0), "max_cycles must be a whole number >= 1"),
        (dict(num_envs=2, arrival_radius=-1), "arrival_radius must be a finite number >= 0"),
    ],
)
def test_bad_arguments_are_refused_clearly(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[").replace("]", r"\]")):
        nlswarm_mj.batched_env(**kwargs)


def test_bad_actions_and_targets_are_refused_clearly():
    env = nlswarm_mj.batched_env(num_envs=2, agent_types=["tank", "bicycle"], seed=0)
    with pytest.raises(ValueError, match="call reset"):
        env.step(np.zeros((2, 2), dtype=np.int64))
    env.reset()
    with pytest.raises(ValueError, match=r"must be a \(2, 2\) integer array"):
        env.step(np.zeros((2, 3), dtype=np.int64))
    with pytest.raises(ValueError, match=r"action 5 of swarm 1, agent 0 \(tank\) is not in 0..4"):
        env.step(np.array([[0, 6], [5, 0]]))
    with pytest.raises(ValueError, match="targets must lie inside the walls"):
        env.set_targets(np.full((2, 2, 2), 9.0))
    with pytest.raises(ValueError, match=r"targets must be a finite \(2, 2, 2\) array"):
        env.set_targets(np.full((2, 2, 2), np.nan))
