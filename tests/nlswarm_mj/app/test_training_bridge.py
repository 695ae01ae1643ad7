"""The bridge between simulators and the CML: exploration, controller, training, checkpoints.

A 4 m arena (8 × 8 cells) keeps training to seconds, so these tests learn for real.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import torch

import nlswarm_mj
from cml.checkpoint import CheckpointError
from nlswarm_mj.app import cli, training
from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.control.controller import CMLController, PlannerOptions
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.app.exploration import explore

SMALL = dict(
    agent_type="holonomic", sim="kinematic", arena_size=4.0, explore_agents=6, n_transitions=3000,
    n_minibatches=1500, eval_every=500, batch_size=64, eval_agents=4, eval_steps=120,
)


@pytest.fixture(scope="module")
def trained() -> training.Trained:
    return training.learn(training.LearnConfig(**SMALL, seed=3), progress=False)


def test_exploration_records_only_moves_between_nodes():
    disc = Discretiser("tank", 4.0)
    coding = ActionCoding("heading", disc)
    env = nlswarm_mj.parallel_env(agent_types="tank", n_agents=4, backend="kinematic", arena_size=4.0,
                                  gating=False, max_cycles=300)
    data = explore(env, coding, 500, seed=0)
    assert len(data) == 500
    assert (data.nodes != data.next_nodes).all()
    assert set(np.unique(data.actions)) <= set(range(coding.n_motion))  # never stop
    # a rotation changes the heading bin, not the cell
    rotations = data.actions >= 2
    assert rotations.any()
    cells = lambda n: n // disc.n_headings  # noqa: E731
    assert (cells(data.nodes[rotations]) == cells(data.next_nodes[rotations])).mean() > 0.9
    env.close()


def test_heading_codes_permit_only_the_current_heading_block():
    disc = Discretiser("tank", 4.0, n_headings=8)
    coding = ActionCoding("heading", disc)
    node = disc.node([0.1, 0.1, np.pi / 2])  # heading bin 2
    env_mask = np.array([[0, 1, 1, 1, 1]], dtype=np.int8)  # forward gated
    mask = coding.code_mask([node], env_mask)[0]
    assert mask.sum() == 3 and mask[2 * 4:3 * 4].tolist() == [False, True, True, True]
    assert coding.actions(np.flatnonzero(mask)).tolist() == [1, 2, 3]


def test_trained_holonomic_controller_reaches_random_targets(trained):
    result = trained.evaluate(episodes=3, seed=11, n_agents=4, max_steps=150)
    assert result.success_rate >= 0.9
    assert result.path_length_ratio is not None and result.path_length_ratio <= 1.3
    assert result.mean_final_distance < 0.5


def test_controller_stops_without_target_and_at_its_goal_cell(trained):
    c = trained.controller
    states = np.array([[0.3, 0.3, 0.0, 0.0], [0.3, 0.3, 0.0, 0.0], [-1.6, -1.6, 0.0, 0.0]])
    targets = np.array([[np.nan, np.nan], [0.4, 0.45], [1.6, 1.6]])
    actions = c.act(states, targets)
    assert actions[0] == c.stop_action and actions[1] == c.stop_action
    assert actions[2] in (0, 3)  # up or right: toward the top-right target


def test_controller_never_picks_a_gated_action(trained):
    c = trained.controller
    states = np.array([[-1.6, -1.6, 0.0, 0.0]] * 2)
    targets = np.array([[1.6, -1.6], [1.6, -1.6]])  # straight to the right
    free = c.act(states, targets)
    assert free.tolist() == [3, 3]
    gated = c.act(states, targets, np.array([[1, 1, 1, 0, 1], [1, 1, 1, 0, 1]], dtype=np.int8))
    assert (gated != 3).all() and (gated != c.stop_action).all()


def test_checkpoint_round_trip_plans_the_same(trained, tmp_path):
    path = training.save(trained, tmp_path / "holo.safetensors")
    again = training.load(path)
    rng = np.random.default_rng(0)
    states = np.c_[rng.uniform(-1.9, 1.9, (20, 2)), np.zeros((20, 2))]
    targets = rng.uniform(-1.9, 1.9, (20, 2))
    assert (again.controller.act(states, targets) == trained.controller.act(states, targets)).all()
    assert again.config == trained.config
    np.testing.assert_array_equal(again.graph, trained.graph)


def test_a_corrupt_checkpoint_is_refused_clearly(trained, tmp_path):
    path = training.save(trained, tmp_path / "holo.safetensors")
    path.write_bytes(path.read_bytes()[:1000])
    with pytest.raises(CheckpointError):
        training.load(path)


def test_a_missing_default_checkpoint_says_how_to_train_one(tmp_path, monkeypatch):
    monkeypatch.setattr(training, "CHECKPOINT_DIR", tmp_path)
    with pytest.raises(FileNotFoundError, match="nlswarm train --agent-type bicycle --sim kinematic"):
        training.load_default("bicycle", "kinematic")


@pytest.mark.slow
def test_training_is_reproducible():
    cfg = training.LearnConfig(**{**SMALL, "n_minibatches": 300, "eval_every": 300}, seed=5)
    a = training.learn(cfg, progress=False).controller.model
    b = training.learn(cfg, progress=False).controller.model
    assert torch.equal(a.W_q, b.W_q) and torch.equal(a.W_v, b.W_v)


def test_mismatched_model_and_discretiser_are_refused(trained):
    coding = ActionCoding("heading", Discretiser("tank", 4.0))
    with pytest.raises(ValueError, match="discretiser and 'heading' coding need"):
        CMLController(trained.controller.model, coding, PlannerOptions())
    with pytest.raises(ValueError, match="unknown goal mode"):
        PlannerOptions(goal="anywhere")


@pytest.mark.slow
def test_warm_start_begins_from_the_checkpoint_and_refuses_other_settings(trained, tmp_path):
    path = training.save(trained, tmp_path / "holo.safetensors")
    # a vanishing λ keeps the starting weights: what comes out is what the checkpoint held
    cfg = training.LearnConfig(**{**SMALL, "n_minibatches": 20, "eval_every": 20}, seed=4, lr=1e-9,
                               warm_start=str(path))
    started = training.learn(cfg, progress=False).controller.model
    torch.testing.assert_close(started.W_q, trained.controller.model.W_q)
    torch.testing.assert_close(started.W_v, trained.controller.model.W_v)
    cold = training.learn(training.LearnConfig(**{**SMALL, "n_minibatches": 20, "eval_every": 20}, seed=4, lr=1e-9),
                          progress=False).controller.model
    assert not torch.allclose(cold.W_q, trained.controller.model.W_q)
    other = training.LearnConfig(**{**SMALL, "dim": 64}, seed=4, warm_start=str(path))
    with pytest.raises(CheckpointError, match="other settings.*'dim': \\(512, 64\\)"):
        training.learn(other, progress=False)


def test_a_pose_code_warm_start_must_share_the_heading_weight(tmp_path):
    # the heading weight fixes a pose code's W_q: starting from another one would plan on a map
    # whose encoding the checkpoint's metadata no longer describes
    pose = dict(SMALL, agent_type="bicycle", coding="heading", observation="pose", n_transitions=400,
                n_minibatches=20, eval_every=20, eval_steps=20, dim=64)
    path = training.save(training.learn(training.LearnConfig(**pose, heading_weight=2.0), progress=False),
                         tmp_path / "bicycle.safetensors")
    other = training.LearnConfig(**pose, heading_weight=2.5, warm_start=str(path))
    with pytest.raises(CheckpointError, match="'heading_weight': \\(2.0, 2.5\\)"):
        training.learn(other, progress=False)


def test_set_planner_rewrites_only_the_planner_options(trained, tmp_path):
    path = training.save(trained, tmp_path / "holo.safetensors")
    training.set_planner(path, PlannerOptions(lookahead=2, revisit_memory=4))
    again = training.load(path)
    assert again.controller.options == PlannerOptions(lookahead=2, revisit_memory=4)
    assert torch.equal(again.controller.model.W_q, trained.controller.model.W_q)
    np.testing.assert_array_equal(again.graph, trained.graph)


@pytest.mark.slow
def test_evaluate_drives_a_kinematic_map_on_mujoco_when_asked(trained, tmp_path, capsys):
    path = str(training.save(trained, tmp_path / "holo.safetensors"))
    out = tmp_path / "eval.json"
    assert cli.main(["evaluate", "--checkpoint", path, "--sim", "mujoco", "--episodes", "2", "--agents", "4",
                     "--steps", "150", "--seed", "11", "--json", str(out)]) == 0
    figures = json.loads(out.read_text())
    assert (figures["sim"], figures["trained_on"]) == ("mujoco", "kinematic")
    assert figures["success_rate"] >= 0.75  # the kinematic map carries over to wheel-ground physics
    assert "holonomic on mujoco" in capsys.readouterr().out
    # the robot type is the checkpoint's: asking for another is a user error, not a silent switch
    assert cli.main(["evaluate", "--checkpoint", path, "--agent-type", "tank", "--episodes", "1"]) == 2
    assert "is for holonomic robots, not --agent-type tank" in capsys.readouterr().err


def test_set_planner_rewrites_a_hierarchical_checkpoints_fine_level_options(tmp_path):
    from nlswarm_mj.app.hierarchical_training import load_controller

    shipped = training.default_checkpoint("tank", "kinematic", 25.0)
    path = tmp_path / "tank-25m.safetensors"
    path.write_bytes(shipped.read_bytes())
    before = load_controller(path)
    options = replace(before.controller.options, close_in=None, settle=0.3)
    training.set_planner(path, options)
    again = load_controller(path)
    assert again.controller.options == options
    assert torch.equal(again.controller.hcml.fine.W_q, before.controller.hcml.fine.W_q)
