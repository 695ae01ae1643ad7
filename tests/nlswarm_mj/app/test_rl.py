"""The deep-RL baseline: the SB3 adapter, the policy as a controller, its checkpoint."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from cml.checkpoint import CheckpointError
from nlswarm_mj.app import rl_training
from nlswarm_mj.app.rl_checkpoint import load_any, load_rl, save_rl
from nlswarm_mj.app.rl_training import RLConfig, RLTrained, learn_rl, make_model, policy_weights
from nlswarm_mj.app.training import default_checkpoint
from nlswarm_mj.control.rl_policy import RLController, RLOptions

torch.set_num_threads(1)


@pytest.mark.parametrize("agent_type", ["holonomic", "tank", "bicycle"])
def test_controller_acts_as_the_sb3_policy_it_was_taken_from(agent_type):
    """The numpy controller rebuilt from the actor's tensors picks SB3's own masked mode, robot for robot
    (the network alone: without the arrival rule, which SB3's policy does not have)."""
    model = make_model(RLConfig(agent_type=agent_type, swarms=2, n_agents=5, seed=3, budget_s=1))
    venv = model.get_env()
    features = venv.reset()
    controller = RLController(agent_type, policy_weights(model), 10.0, RLOptions(settle=None))
    rng = np.random.default_rng(0)
    for _ in range(20):
        masks = venv.action_masks().copy()
        masks[:, :-1] &= rng.random(masks[:, :-1].shape) < 0.7  # some gated moves too
        expected, _ = model.predict(features, action_masks=masks, deterministic=True)
        states, targets = venv.states_and_targets()
        np.testing.assert_array_equal(controller.act(states, targets, masks), expected)
        features, *_ = venv.step(expected)


def test_untrained_rl_config_refuses_unknown_sim_and_no_budget():
    assert RLConfig(sim="mujoco").sim == "mujoco"
    with pytest.raises(ValueError, match="kinematic, mujoco"):
        RLConfig(sim="isaac")
    with pytest.raises(ValueError, match="budget"):
        RLConfig(budget_s=None, transitions=None)


def test_rl_budget_counts_the_clock_it_names(monkeypatch):
    """A CPU-time budget ends the run by the CPU clock: a clock that jumps 1 s per reading ends a 3 s
    budget after the first rollout, where 3 s of wall time would run many of these tiny rollouts."""
    with pytest.raises(ValueError, match="wall, cpu"):
        RLConfig(budget_clock="sundial")
    readings = iter(range(10**6))
    monkeypatch.setitem(rl_training.BUDGET_CLOCKS, "cpu", lambda: float(next(readings)))
    trained = learn_rl(RLConfig(budget_s=3, budget_clock="cpu", swarms=2, n_agents=3, n_steps=16, batch_size=32,
                                n_epochs=1, seed=2), progress=False)
    assert len(trained.curve) == 1 and trained.env_samples == 2 * 3 * 16


def test_load_any_tells_cml_from_rl_and_refuses_junk(tmp_path):
    cml = default_checkpoint("holonomic", "kinematic")
    assert not isinstance(load_any(cml), RLTrained)
    junk = tmp_path / "junk.safetensors"
    junk.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError):
        load_any(junk)
    with pytest.raises(CheckpointError, match="not an nlswarm RL policy"):
        load_rl(cml)


@pytest.mark.slow
def test_trained_policy_reaches_targets_and_round_trips(tmp_path):
    """A 60 000-sample holonomic run reaches most targets; saved and loaded it acts and evaluates identically."""
    trained = learn_rl(RLConfig(transitions=60_000, budget_s=None, seed=7), progress=False)
    assert trained.env_samples >= 60_000
    result = trained.evaluate(episodes=2, seed=11, max_steps=300)
    assert result.success_rate >= 0.8, result.as_dict()
    path = save_rl(trained, tmp_path / "policy.safetensors")
    assert b"pickle" not in path.read_bytes()[:200] and path.read_bytes()[:8] != b"PK\x03\x04"
    loaded = load_any(path)
    assert isinstance(loaded, RLTrained) and loaded.config == trained.config
    assert loaded.env_samples == trained.env_samples and len(loaded.curve) == len(trained.curve)
    rng = np.random.default_rng(1)
    states = np.column_stack([rng.uniform(-4, 4, (200, 2)), rng.normal(0, 0.5, (200, 2))])
    targets = rng.uniform(-4, 4, (200, 2))
    masks = (rng.random((200, 5)) < 0.8).astype(np.int8)
    np.testing.assert_array_equal(loaded.controller.act(states, targets, masks), trained.controller.act(states, targets, masks))
    again = loaded.evaluate(episodes=2, seed=11, max_steps=300)
    assert again.as_dict() == result.as_dict()


@pytest.mark.slow
def test_cli_rl_train_then_evaluate_and_run_with_the_policy(tmp_path, capsys):
    """``nlswarm rl train`` writes a policy, its curve and plot; evaluate and run take it as --checkpoint."""
    import json

    from nlswarm_mj.app.cli import main

    out, plot, log = tmp_path / "p.safetensors", tmp_path / "curve.png", tmp_path / "train.json"
    assert main(["rl", "train", "--budget-s", "0", "--transitions", "8000", "--out", str(out), "--plot", str(plot),
                 "--json", str(log), "--quiet", "--seed", "4"]) == 0
    assert plot.stat().st_size > 0 and json.loads(log.read_text())["env_samples"] >= 8000
    figures = tmp_path / "eval.json"
    assert main(["evaluate", "--checkpoint", str(out), "--episodes", "1", "--steps", "60", "--json", str(figures)]) == 0
    payload = json.loads(figures.read_text())
    assert payload["controller"] == "rl" and payload["sim"] == "kinematic" and payload["robots"] == 10
    assert main(["evaluate", "--checkpoint", str(out), "--unstick", "5"]) == 2
    assert "RL policy" in capsys.readouterr().err
    code = main(["run", "form a line", "--sim", "kinematic", "--checkpoint", str(out), "--steps", "30",
                 "--no-video", "--no-plot", "--out", str(tmp_path / "run")])
    assert code in (0, 1)  # 1 = formation not reached in 30 periods: no user error
    assert json.loads((tmp_path / "run" / "result.json").read_text())


def test_cli_rl_train_refuses_a_warm_start_it_cannot_use_in_one_line(capsys, tmp_path):
    from nlswarm_mj.app.cli import main

    out = str(tmp_path / "p.safetensors")
    assert main(["rl", "train", "--sim", "kinematic", "--warm-start", "x.safetensors", "--out", out]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--sim mujoco" in err[0]
    assert main(["rl", "train", "--sim", "mujoco", "--warm-start", str(tmp_path / "none.safetensors"), "--out", out]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no such policy" in err[0]
    cml = default_checkpoint("holonomic", "kinematic")
    assert main(["rl", "train", "--sim", "mujoco", "--warm-start", str(cml), "--out", out]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not an nlswarm RL policy" in err[0]


@pytest.mark.slow
def test_sweep_plugin_trains_by_samples_and_evaluates_its_bytes():
    """The sweep's "rl" controller: budget.transitions samples, the checkpoint as bytes, evaluated on the sweep's spec."""
    from types import SimpleNamespace

    from nlswarm_mj.app.sweep_controllers import RLSweepController

    sweep = RLSweepController()
    cell = sweep.train("holonomic", "kinematic", 5, SimpleNamespace(transitions=9000, minibatches=None, shipped=False))
    assert cell.env_samples >= 9000 and cell.checkpoint[:8] != b"PK\x03\x04"
    spec = SimpleNamespace(episodes=1, n_agents=4, max_steps=50, gating=False)
    first = sweep.evaluate(cell, "holonomic", "kinematic", 2, spec)
    assert first.robots == 4 and first.episodes == 1
    assert sweep.evaluate(cell, "holonomic", "kinematic", 2, spec).as_dict() == first.as_dict()
    with pytest.raises(ValueError, match="holonomic"):
        sweep.evaluate(cell, "tank", "kinematic", 2, spec)
