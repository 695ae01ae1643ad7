"""The kinematic bicycle controllers (10 m flat, 25 m hierarchical) close in inside the goal cell as the
MuJoCo bicycle does: one that arrived by its cell 0.52 m from its target (just outside the 0.5 m success
radius, the mixed 60-in-25 m swarm's usual miss) now drives up to it and stays stopped; without
``close_in`` it never moved."""

from __future__ import annotations

import dataclasses

import pytest

from nlswarm_mj.app import training
from nlswarm_mj.control.bicycle_close_in import STOP

SUCCESS_RADIUS = 0.5  # nlswarm evaluate's: one cell
ARENAS = (10.0, 25.0)
"""The arenas a kinematic bicycle controller is shipped for (the 25 m one is hierarchical)."""


def _shipped(arena: float, **changes):
    """The shipped kinematic bicycle controller for ``arena`` planning with its own options, ``changes`` applied."""
    trained = training.load_default("bicycle", "kinematic", arena_size=arena)
    return trained.with_options(dataclasses.replace(trained.controller.options, **changes)).controller


@pytest.mark.parametrize("arena", ARENAS)
def test_the_kinematic_bicycles_ship_close_in(arena) -> None:
    options = _shipped(arena).options
    assert (options.close_in, options.arrive_stalled, options.settle, options.approach) == (0.4, None, 0.4, True)


@pytest.mark.parametrize("arena", ARENAS)
@pytest.mark.parametrize("theta", [0.1, 1.67, 3.24, 4.81])
def test_a_bicycle_stopped_half_a_metre_off_in_its_goal_cell_reaches_its_target(arena, theta, drive) -> None:
    pose, target = [0.45, 0.40, theta], [0.05, 0.07]  # both in cell [0, 0.5]², 0.52 m apart
    distance, actions = drive(_shipped(arena, close_in=None), pose, target, steps=60, arena_size=arena)
    assert distance > SUCCESS_RADIUS and (actions == STOP).all()  # arrived by its cell: never moved
    distance, actions = drive(_shipped(arena), pose, target, steps=150, arena_size=arena)
    assert distance <= 0.45 and (actions[-50:] == STOP).all()
