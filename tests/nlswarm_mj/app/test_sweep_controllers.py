"""The sweep's CML entry trains a cell the way the shipped checkpoint was made, and plans as it does.

A cell that measures another planner, or a map trained another way, would not measure the shipped
controller: every (type, simulator) cell's last stage must plan with the shipped checkpoint's
options (settle, approach, close_in, ...), and the MuJoCo tank, shipped as the kinematic map
fine-tuned on MuJoCo, must be trained in those two stages.
"""

from __future__ import annotations

import pytest

from nlswarm_mj.agents import AGENT_TYPES
from nlswarm_mj.app import training
from nlswarm_mj.app.sweep_controllers import CMLSweepController, TrainBudget
from nlswarm_mj.sim.backends import BACKENDS


@pytest.mark.parametrize("sim", tuple(BACKENDS))
@pytest.mark.parametrize("agent_type", AGENT_TYPES)
def test_a_cell_plans_with_the_shipped_checkpoints_options(agent_type: str, sim: str) -> None:
    shipped = training.load_default(agent_type, sim)
    recipe = CMLSweepController().recipe(agent_type, sim, 90, TrainBudget())
    assert recipe.planner == shipped.controller.options
    assert (recipe.sim, recipe.seed, recipe.lr, recipe.n_minibatches) == (sim, 90, shipped.config.lr,
                                                                          shipped.config.n_minibatches)


def test_the_mujoco_tank_cell_fine_tunes_a_kinematic_map_as_the_shipped_one_was_made() -> None:
    budget = TrainBudget(transitions=500)
    kinematic, mujoco = CMLSweepController().stages("tank", "mujoco", 7, budget)
    assert kinematic == CMLSweepController().recipe("tank", "kinematic", 7, budget)
    assert (kinematic.sim, mujoco.sim) == ("kinematic", "mujoco")
    assert kinematic.warm_start is None and mujoco.warm_start is None  # the cell sets it to its own stage
    assert (kinematic.n_transitions, mujoco.n_transitions, mujoco.seed) == (500, 500, 7)
    shipped = training.load_default("tank", "mujoco").config
    assert shipped.warm_start.endswith("tank-kinematic.safetensors") and mujoco.lr == shipped.lr


@pytest.mark.parametrize(("agent_type", "sim"), [("holonomic", "mujoco"), ("bicycle", "mujoco"),
                                                 ("tank", "kinematic")])
def test_a_shipped_checkpoint_trained_from_random_weights_is_one_stage(agent_type: str, sim: str) -> None:
    assert training.load_default(agent_type, sim).config.warm_start is None
    (stage,) = CMLSweepController().stages(agent_type, sim, 3, TrainBudget())
    assert stage.sim == sim
