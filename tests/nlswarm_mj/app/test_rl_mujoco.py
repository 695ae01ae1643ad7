"""The deep-RL baseline on MuJoCo: the single-env adapter, fine-tuning, its CLI and the sweep's MuJoCo cells."""

from __future__ import annotations

import json

import numpy as np
import pytest

from nlswarm_mj.app.rl_checkpoint import header, load_rl, save_rl, shipped_rl_checkpoint
from nlswarm_mj.app.rl_training import RLConfig, RLTrained, learn_rl
from nlswarm_mj.app.rl_vec_env import RobotVecEnv, SingleEnvSwarms
from nlswarm_mj.control.rl_policy import policy_features
from nlswarm_mj.sim.batched_env import batched_env

SHIPPED = shipped_rl_checkpoint("holonomic", "kinematic")


def test_single_env_swarms_over_kinematic_give_what_the_batched_adapter_gives():
    """Same seed, same actions: the same features, masks, rewards, episode ends and bookkeeping."""
    world = dict(agent_types="holonomic", n_agents=10, seed=7, arena_size=10.0, gating=True, max_cycles=30)
    batched = RobotVecEnv(batched_env(2, **world))
    single = RobotVecEnv(SingleEnvSwarms(2, backend="kinematic", **world))
    np.testing.assert_allclose(single.reset(), batched.reset(), atol=1e-5)
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(100):
        masks = batched.action_masks()
        np.testing.assert_array_equal(single.action_masks(), masks)
        actions = np.array([rng.choice(np.flatnonzero(m)) for m in masks])
        batched.step_async(actions)
        single.step_async(actions)
        fb, rb, db, ib = batched.step_wait()
        fs, rs, ds, is_ = single.step_wait()
        np.testing.assert_allclose(fs, fb, atol=1e-4)
        np.testing.assert_allclose(rs, rb, atol=1e-4)
        np.testing.assert_array_equal(ds, db)
        for a, b in zip(is_, ib):
            assert a.keys() == b.keys()
            if "terminal_observation" in a:
                assert a["TimeLimit.truncated"] == b["TimeLimit.truncated"]
                np.testing.assert_allclose(a["terminal_observation"], b["terminal_observation"], atol=1e-4)
        ends += int(db.sum())
    assert ends > 20 and single.samples == batched.samples
    assert [e[0] for e in single.episodes] == [e[0] for e in batched.episodes]


def test_mujoco_swarm_features_masks_and_rewards_follow_the_rule():
    """On MuJoCo the shipped kinematic policy drives one episode (stopping within 0.4 m): features
    are the policy's of the env's own observations, masks the env's gate, and every robot's return
    is its progress + 1 on arrival (stopped within 0.5 m) - 0.1 per period of contact."""
    swarms = SingleEnvSwarms(1, backend="mujoco", seed=5, max_cycles=200, gating=True)
    venv = RobotVecEnv(swarms)
    controller = load_rl(SHIPPED).controller
    try:
        features = venv.reset()
        env = swarms.envs[0]
        states, targets = venv.states_and_targets()
        np.testing.assert_allclose(states, np.stack(env.backend.observations()), atol=1e-6)
        np.testing.assert_allclose(features, policy_features("holonomic", states, targets, 10.0), atol=1e-6)
        start = np.linalg.norm(states[:, :2] - targets, axis=1)
        total, hits = np.zeros(10), np.zeros(10)
        arrived = np.zeros(10, dtype=bool)
        for _ in range(200):
            states, targets = venv.states_and_targets()
            masks = swarms.action_mask[0, :, :5]
            actions = controller.act(states, targets, masks)
            near = np.linalg.norm(states[:, :2] - targets, axis=1) <= 0.4
            actions[near] = 4  # stop near the target: the greedy policy itself hovers there
            obs, rewards, terminations, _, infos = swarms.step(actions[None])
            venv._obs = obs  # noqa: SLF001 - the states of the next period, read through the adapter
            active = infos["active"][0]
            total += rewards[0]
            hits += infos["collisions"][0] * active
            if infos["reset"][0]:
                final = infos["final_observation"][0]
                arrived = terminations[0]
                break
        else:
            pytest.fail("the episode did not end within max_cycles")
        end = np.linalg.norm(final[:, 8:10], axis=1)
        np.testing.assert_allclose(total, start - end + arrived - 0.1 * hits, atol=1e-3)
        assert arrived.mean() >= 0.8 and (end[arrived] <= 0.5).all()
    finally:
        venv.close()


@pytest.mark.slow
def test_short_mujoco_fine_tune_records_its_origin_round_trips_and_evaluates(tmp_path):
    warm = load_rl(SHIPPED)
    config = RLConfig(sim="mujoco", transitions=6000, budget_s=None, seed=7, swarms=2, n_steps=64,
                      critic_warmup=1, warm_start=SHIPPED.name)
    tuned = learn_rl(config, progress=False, warm_start=warm)
    assert tuned.env_samples >= 6000 and tuned.config.sim == "mujoco"
    assert tuned.fine_tuned_from["warm_start"] == SHIPPED.name and tuned.fine_tuned_from["sim"] == "kinematic"
    assert tuned.fine_tuned_from["env_samples"] == warm.env_samples
    again = learn_rl(config, progress=False, warm_start=warm)  # same seed, same policy
    for (w1, b1), (w2, b2) in zip(tuned.controller.layers, again.controller.layers):
        np.testing.assert_array_equal(w1, w2)
        np.testing.assert_array_equal(b1, b2)
    changed = any(not np.array_equal(a[0], b[0]) for a, b in zip(tuned.controller.layers, warm.controller.layers))
    assert changed, "the fine-tune did not update the actor"
    path = save_rl(tuned, tmp_path / "ft.safetensors")
    loaded = load_rl(path)
    assert isinstance(loaded, RLTrained) and loaded.config == tuned.config
    assert loaded.fine_tuned_from == tuned.fine_tuned_from
    result = loaded.evaluate(episodes=1, seed=11, max_steps=200)
    assert result.success_rate >= 0.8, result.as_dict()


@pytest.mark.slow
def test_cli_rl_train_sim_mujoco_fine_tunes_the_shipped_policy_and_evaluates(tmp_path):
    from nlswarm_mj.app.cli import main

    out, log = tmp_path / "p.safetensors", tmp_path / "train.json"
    assert main(["rl", "train", "--sim", "mujoco", "--budget-s", "0", "--transitions", "3000", "--swarms", "1",
                 "--n-steps", "64", "--out", str(out), "--json", str(log), "--quiet", "--seed", "4"]) == 0
    head = header(out)
    assert head["config"]["sim"] == "mujoco" and head["config"]["warm_start"] == SHIPPED.name
    assert head["fine_tuned_from"]["sim"] == "kinematic" and json.loads(log.read_text())["env_samples"] >= 3000
    figures = tmp_path / "eval.json"
    assert main(["evaluate", "--checkpoint", str(out), "--sim", "mujoco", "--episodes", "1", "--steps", "60",
                 "--json", str(figures)]) == 0
    payload = json.loads(figures.read_text())
    assert payload["controller"] == "rl" and payload["sim"] == "mujoco"


@pytest.mark.slow
def test_sweep_mujoco_cell_trains_kinematic_then_fine_tunes_on_mujoco():
    from types import SimpleNamespace

    from nlswarm_mj.app.rl_checkpoint import from_bytes
    from nlswarm_mj.app.sweep_controllers import RLSweepController

    sweep = RLSweepController()
    cell = sweep.train("holonomic", "mujoco", 5, SimpleNamespace(transitions=6000, minibatches=None, shipped=False))
    d = cell.details
    assert d["trained_on"] == "kinematic, then fine-tuned on mujoco"
    assert d["kinematic"]["env_samples"] >= 3000 and d["mujoco"]["env_samples"] >= 3000
    assert cell.env_samples == d["kinematic"]["env_samples"] + d["mujoco"]["env_samples"]
    assert from_bytes(cell.checkpoint).config.sim == "mujoco"
    spec = SimpleNamespace(episodes=1, n_agents=4, max_steps=50, gating=False)
    assert sweep.evaluate(cell, "holonomic", "mujoco", 2, spec).robots == 4
