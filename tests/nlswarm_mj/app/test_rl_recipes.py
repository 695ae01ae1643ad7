"""Per-type RL recipes: each robot type trains with its own tuned settings unless told otherwise."""

from __future__ import annotations

import json
from dataclasses import fields
from types import SimpleNamespace

import torch

from nlswarm_mj.agents import AGENT_TYPES
from nlswarm_mj.app.rl_checkpoint import load_rl
from nlswarm_mj.app.rl_training import RECIPES, RLConfig

torch.set_num_threads(1)


def test_each_type_gets_its_recipe_over_the_defaults_and_explicit_settings_win():
    defaults = RLConfig()
    for agent_type in AGENT_TYPES:
        config = RLConfig.for_type(agent_type)
        assert config.agent_type == agent_type
        for f in fields(RLConfig):
            if f.name == "agent_type":
                continue
            expected = RECIPES[agent_type].get(f.name, getattr(defaults, f.name))
            assert getattr(config, f.name) == expected, (agent_type, f.name)
        assert RLConfig.for_type(agent_type, lr=5e-5, seed=9).lr == 5e-5
    assert set(RECIPES) == set(AGENT_TYPES)


def test_cli_rl_train_trains_the_types_recipe_and_a_flag_overrides_it(tmp_path):
    from nlswarm_mj.app.cli import main

    out, log = tmp_path / "b.safetensors", tmp_path / "b.json"
    small = ["--budget-s", "0", "--transitions", "1", "--swarms", "2"]  # one rollout of 2 swarms
    assert main(["rl", "train", "--agent-type", "bicycle", *small, "--out", str(out), "--json", str(log), "--quiet"]) == 0
    recipe = RLConfig.for_type("bicycle", budget_s=None, transitions=1, swarms=2)
    assert json.loads(log.read_text())["config"] == recipe.to_dict()
    assert load_rl(out).config == recipe
    assert main(["rl", "train", "--agent-type", "bicycle", *small, "--out", str(out), "--lr", "2e-4", "--quiet"]) == 0
    assert load_rl(out).config == RLConfig.for_type("bicycle", budget_s=None, transitions=1, swarms=2, lr=2e-4)


def test_sweep_cell_trains_the_types_recipe():
    from nlswarm_mj.app.sweep_controllers import RLSweepController

    cell = RLSweepController().train("bicycle", "kinematic", 5,
                                     SimpleNamespace(transitions=1, minibatches=None, shipped=False))
    assert cell.details["config"] == RLConfig.for_type("bicycle", seed=5, budget_s=None, transitions=1).to_dict()

