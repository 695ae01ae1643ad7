"""The shipped bicycles' arrival (settle 0.4 m and approach, ``PlannerOptions``), driven through the
situations it exists for on the kinematic simulator: a bicycle that enters its goal cell at the far
side of it, or passes its target in the neighbouring cell, stops within the success radius (0.5 m)
and stays stopped; the options shipped before stopped on entering the cell 0.7-0.8 m away or
circled the target without stopping."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from nlswarm_mj.agents import SPECS
from nlswarm_mj.app import training
from nlswarm_mj.control.controller import CMLController

STOP = SPECS["bicycle"].actions.index("stop")
SUCCESS_RADIUS = 0.5  # nlswarm evaluate's: one cell
BEFORE = {"settle": None, "approach": False, "close_in": None}
"""The arrival of the bicycle checkpoints before: stop on entering the target's cell (no closing in either)."""


def _controller(sim: str = "kinematic", **changes) -> CMLController:
    """A shipped bicycle map planning with its shipped options, ``changes`` applied."""
    trained = training.load_default("bicycle", sim)
    return trained.with_options(dataclasses.replace(trained.controller.options, **changes)).controller


@pytest.mark.parametrize("sim", ["kinematic", "mujoco"])
def test_both_bicycle_checkpoints_ship_settling_and_approach(sim: str) -> None:
    options = _controller(sim).options
    assert (options.settle, options.approach, options.arrive_radius) == (0.4, True, None)


@pytest.mark.parametrize("pose, target", [
    ([-2.49, 2.07, -0.83], [-0.95, 1.61]),  # enters the goal cell at its far side
    ([-1.50, -2.61, -1.93], [-1.76, -4.34]),  # passes the target outside its cell, then circles
])
def test_a_bicycle_stops_within_the_success_radius_where_it_stopped_outside_before(pose, target, drive) -> None:
    distance, actions = drive(_controller(), pose, target)
    assert distance <= SUCCESS_RADIUS - 0.1
    assert (actions[-100:] == STOP).all()  # stopped within 10 s and stays stopped
    distance, actions = drive(_controller(**BEFORE), pose, target)
    assert distance > SUCCESS_RADIUS + 0.1 and not (actions[-20:] == STOP).all()
