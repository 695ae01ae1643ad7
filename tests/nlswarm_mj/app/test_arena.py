"""--arena: a controller covers the arena it was trained for; another arena is refused with the
command that trains one, and a controller trained for a small arena drives a swarm there."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from nlswarm_mj.app import cli, training

SMALL_ARENA = 6.0


@pytest.fixture(scope="module")
def small_arena_checkpoint(tmp_path_factory) -> Path:
    """A holonomic controller for a 6 m arena, trained as ``nlswarm train --arena 6`` would (the
    shipped recipe and planner, exploration scaled to the area)."""
    recipe = training.shipped_recipe("holonomic", "kinematic")
    config = replace(recipe, arena_size=SMALL_ARENA, eval_agents=4, eval_steps=120,
                     **training.arena_exploration(recipe, SMALL_ARENA))
    path = tmp_path_factory.mktemp("arena") / "holonomic-6m.safetensors"
    training.save(training.learn(config, progress=False), path)
    return path


def test_a_flat_maps_exploration_scales_with_the_arena_area():
    recipe = training.shipped_recipe("tank", "kinematic")
    assert training.arena_exploration(recipe, 10.0) == {"n_transitions": recipe.n_transitions,
                                                        "explore_agents": recipe.explore_agents}
    assert training.arena_exploration(recipe, 30.0) == {"n_transitions": 9 * recipe.n_transitions,
                                                        "explore_agents": 9 * recipe.explore_agents}


def test_train_starts_from_the_shipped_recipe(tmp_path):
    args = cli.build_parser("train").parse_args(["train", "--agent-type", "tank", "--sim", "kinematic", "--arena", "20",
                                                 "--hierarchical", "--lr", "0.2"])
    config = cli._train_config(args)
    shipped = training.load_default("tank", "kinematic")
    assert config.coding == shipped.config.coding == "heading" and config.observation == shipped.config.observation
    assert config.planner == shipped.controller.options and config.lr == 0.2 and config.arena_size == 20.0
    assert config.n_transitions == shipped.config.n_transitions  # a hierarchical map explores as on 10 m


def test_default_checkpoints_are_per_arena():
    assert training.default_checkpoint("tank", "mujoco").name == "tank-mujoco.safetensors"
    assert training.default_checkpoint("tank", "mujoco", 30.0).name == "tank-mujoco-arena30m.safetensors"
    assert training.default_checkpoint("tank", "mujoco", 12.5).name == "tank-mujoco-arena12.5m.safetensors"


def test_an_arena_without_a_controller_is_refused_with_the_command_that_trains_one(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(training, "CHECKPOINT_DIR", tmp_path)  # nothing trained for 30 m there
    code = cli.main(["run", "form a circle around the center", "--arena", "30", "--agents", "100",
                     "--sim", "kinematic", "--no-video", "--no-plot", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == cli.EXIT_USER_ERROR
    assert "in a 30 m arena" in err and "nlswarm train --agent-type holonomic --sim kinematic --arena 30" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("side", ["0", "-3", "nan", "ten"])
def test_a_bad_arena_side_is_one_line(capsys, side):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["evaluate", "--arena", side])
    assert exit_.value.code == cli.EXIT_USER_ERROR
    assert "--arena" in capsys.readouterr().err


def test_a_checkpoint_for_another_arena_is_refused(capsys):
    shipped = str(training.default_checkpoint("holonomic", "kinematic"))
    assert cli.main(["evaluate", "--checkpoint", shipped, "--arena", "20", "--episodes", "1"]) == cli.EXIT_USER_ERROR
    err = capsys.readouterr().err
    assert "covers a 10 m arena, not --arena 20" in err and "--arena 20" in err.split("with:")[-1]


@pytest.mark.slow
def test_a_controller_for_a_small_arena_drives_a_formation_there(small_arena_checkpoint, tmp_path, capsys):
    out = tmp_path / "run.json"
    code = cli.main(["run", "form a line at the top", "--arena", str(SMALL_ARENA), "--agents", "5",
                     "--sim", "kinematic", "--checkpoint", str(small_arena_checkpoint), "--steps", "400",
                     "--no-video", "--no-plot", "--json", str(out)])
    assert code == 0, capsys.readouterr()
    result = json.loads(out.read_text())
    assert result["config"]["arena_size"] == SMALL_ARENA
    assert all(segment["reached"] for segment in result["segments"])
    # the line at the top of a 6 m arena: near y = 3 m less the wall margin, inside the walls
    ys = [y for _, y in result["final_positions"]]
    assert 1.5 < min(ys) and max(ys) < SMALL_ARENA / 2

    evaluated = tmp_path / "eval.json"
    assert cli.main(["evaluate", "--checkpoint", str(small_arena_checkpoint), "--sim", "kinematic",
                     "--episodes", "2", "--agents", "5", "--seed", "7", "--json", str(evaluated)]) == 0
    figures = json.loads(evaluated.read_text())
    assert figures["arena_size"] == SMALL_ARENA and figures["success_rate"] >= 0.8


@pytest.mark.slow
def test_nlswarm_train_hierarchical_gives_a_controller_that_forms_a_swarm_in_a_20m_arena(tmp_path, capsys):
    """``nlswarm train --arena 20 --hierarchical`` (a small budget), then ``nlswarm run --arena 20`` with it."""
    path = tmp_path / "holonomic-20m.safetensors"
    assert cli.main(["train", "--agent-type", "holonomic", "--sim", "kinematic", "--arena", "20", "--hierarchical",
                     "--seed", "3", "--transitions", "12000", "--minibatches", "1000", "--dim", "256",
                     "--out", str(path), "--quiet"]) == 0
    out = tmp_path / "run.json"
    code = cli.main(["run", "form a square around the center", "--arena", "20", "--agents", "12", "--sim", "kinematic",
                     "--checkpoint", str(path), "--steps", "1200", "--no-video", "--no-plot", "--json", str(out)])
    assert code == 0, capsys.readouterr()
    result = json.loads(out.read_text())
    assert result["config"]["arena_size"] == 20.0 and all(s["reached"] for s in result["segments"])
