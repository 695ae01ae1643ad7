"""Hysteresis at bin edges: a robot a little across a cell or heading-bin edge keeps its held motion."""

import dataclasses

import numpy as np
import pytest

from nlswarm_mj.app import training
from nlswarm_mj.control.controller import CMLController, PlannerOptions
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.control.edge_margin import EdgeMargin
from nlswarm_mj.control.hold import Hold

BIN = 2 * np.pi / 8


def test_near_is_within_the_margin_of_the_nodes_cell_and_heading_bin() -> None:
    d = Discretiser("bicycle", 10.0, 0.5, n_headings=8)
    margin = EdgeMargin(d, 0.2)  # 0.1 m, 9 degrees
    node = d.node([0.25, 0.25, 0.0])  # cell [0, 0.5) x [0, 0.5), heading bin 0 = [-22.5, 22.5) degrees
    states = np.array([
        [0.25, 0.25, 0.0],  # inside
        [0.58, 0.25, 0.0],  # 0.08 m past the right edge
        [0.62, 0.25, 0.0],  # 0.12 m past it
        [0.25, -0.09, 0.0],  # 0.09 m below
        [0.25, 0.25, BIN / 2 + 0.1],  # 0.1 rad into the next heading bin (margin 0.157)
        [0.25, 0.25, -BIN / 2 - 0.2],  # 0.2 rad into the previous one
        [0.58, 0.58, BIN / 2 + 0.1],  # past two edges and a bin edge, each within the margin
    ])
    nodes = np.full(len(states), node)
    assert margin.near(states, nodes, d.nodes(states)).tolist() == [True, True, False, True, True, False, True]
    assert margin.near(states[:1], np.array([-1]), d.nodes(states[:1])).tolist() == [False]  # no node yet


def test_the_outermost_cells_reach_beyond_the_arena() -> None:
    d = Discretiser("tank", 4.0, 0.5, n_headings=4)
    margin = EdgeMargin(d, 0.1)
    corner = d.node([-1.9, -1.9, 0.0])
    outside = np.array([[-2.3, -2.2, 0.0]])  # the discretiser clamps it into the corner cell
    assert d.nodes(outside).tolist() == [corner]
    assert margin.near(outside, np.array([corner]), d.nodes(outside)).tolist() == [True]


@pytest.mark.parametrize("fraction", [0.0, 0.5, -0.1])
def test_a_margin_is_a_fraction_of_a_bin_below_one_half(fraction: float) -> None:
    with pytest.raises(ValueError, match="fraction of a bin"):
        PlannerOptions(hold=True, edge_margin=fraction)
    with pytest.raises(ValueError, match="fraction of a bin"):
        EdgeMargin(Discretiser("tank", 4.0, 0.5, n_headings=4), fraction)


def _decisions(controller: CMLController, states: np.ndarray, target: np.ndarray) -> list[bool]:
    """Which periods the hold made the robot ask the CML, fed ``states`` one period at a time."""
    hold = next(p for p in controller.pieces if isinstance(p, Hold))
    controller.reset()
    asked = []
    for s in states:
        controller.act(s[None], target[None])
        asked.append(bool(hold.scheduled[0]))
    return asked


def test_a_bicycle_driving_along_a_heading_bin_edge_does_not_decide_again_every_period() -> None:
    """The MuJoCo bicycle's heading jiggles by a degree or so: along a bin edge its node flips every period."""
    trained = training.load_default("bicycle", "mujoco")
    options = dataclasses.replace(trained.controller.options, edge_margin=None)
    periods = 12
    x = 0.05 + 0.04 * np.arange(periods)  # within one cell column: [0, 0.5)
    heading = BIN / 2 + np.where(np.arange(periods) % 2 == 0, 0.02, -0.02)  # across the 22.5 degree edge
    states = np.column_stack([x, np.full(periods, 0.25), heading, np.zeros(periods), np.ones(periods),
                              np.zeros(periods)])
    target = np.array([3.0, 1.5])
    d = trained.controller.discretiser
    assert len(set(d.nodes(states).tolist())) == 2  # two nodes, the robot swaps between them every period
    at_edge = _decisions(trained.with_options(options).controller, states, target)
    with_margin = _decisions(trained.with_options(dataclasses.replace(options, edge_margin=0.2)).controller,
                             states, target)
    assert sum(at_edge) == periods  # the hold ends at every flip
    assert sum(with_margin) == 1  # decided once, at the start, and held on
