"""The standing-robots path-length reference: shortest paths around the other robots' starts."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cml.graphs import grid_world
from nlswarm_mj.app import cli, training
from nlswarm_mj.app.standing_robots import blocked_radius, standing_robot_steps

WIDTH = 9
GRID = grid_world(WIDTH, WIDTH).table
CELL = 0.5
NODE_XY = np.array([((n % WIDTH + 0.5) * CELL, (n // WIDTH + 0.5) * CELL) for n in range(WIDTH * WIDTH)])


def _node(ix: int, iy: int) -> int:
    return iy * WIDTH + ix


def test_the_blocked_radius_is_where_the_gate_keeps_two_robots_apart() -> None:
    assert blocked_radius(0.2, 0.35) == pytest.approx(0.75)


def test_a_robot_standing_on_the_straight_way_makes_the_reference_go_around_it() -> None:
    # robot 0 from (0, 4) to (8, 4); robot 1 stands at (4, 4): the straight 8 steps pass through it
    starts = np.array([NODE_XY[_node(0, 4)], NODE_XY[_node(4, 4)]])
    steps, cut_off = standing_robot_steps(GRID, NODE_XY, starts, np.array([0]), np.array([_node(0, 4)]),
                                          np.array([[_node(8, 4)]]), radius=0.75)
    # cells within 0.75 m of (4, 4): the centre and its 4 neighbours (0.5 m) and diagonals (0.71 m)
    assert not cut_off[0] and steps[0] == 8 + 4  # two rows up (or down) and back
    alone, _ = standing_robot_steps(GRID, NODE_XY, starts[:1], np.array([0]), np.array([_node(0, 4)]),
                                    np.array([[_node(8, 4)]]), radius=0.75)
    assert alone[0] == 8  # its own start blocks nothing


def test_the_goal_and_start_are_kept_and_a_goal_cut_off_falls_back_to_the_empty_arena() -> None:
    # robot 1 stands beside robot 0's goal: the goal stays reachable through the kept goal node
    starts = np.array([NODE_XY[_node(0, 0)], NODE_XY[_node(5, 0)]])
    steps, cut_off = standing_robot_steps(GRID, NODE_XY, starts, np.array([0]), np.array([_node(0, 0)]),
                                          np.array([[_node(4, 0)]]), radius=0.6)
    assert not cut_off[0] and steps[0] == 4  # (4, 0) lies 0.5 m from robot 1's start, and is kept
    # a goal in a corner walled in by three standing robots: no standing path, the empty-arena steps stand in
    walls = np.array([NODE_XY[_node(0, 0)], NODE_XY[_node(7, 0)], NODE_XY[_node(8, 1)], NODE_XY[_node(7, 1)]])
    steps, cut_off = standing_robot_steps(GRID, NODE_XY, walls, np.array([0]), np.array([_node(0, 0)]),
                                          np.array([[_node(8, 0)]]), radius=0.3)
    assert cut_off[0] and steps[0] == 8


def test_gated_evaluate_reports_both_references_and_the_standing_one_is_never_shorter(tmp_path: Path) -> None:
    trained = training.load_default("holonomic", "kinematic")
    world = {"backend": "kinematic", "clearance": 0.35}
    result = trained.evaluate(episodes=2, seed=7, n_agents=6, max_steps=300, gating=True, world=world)
    assert result.blocked_radius_m == pytest.approx(0.75)
    plain = [v for e in result.samples["ratio"] for v in e]
    standing = [v for e in result.samples["ratio_standing"] for v in e]
    assert len(plain) == len(standing) > 0
    assert all(s <= p + 1e-12 for s, p in zip(standing, plain))  # the reference only gets longer
    assert result.path_length_ratio_standing == pytest.approx(np.mean(standing))
    ungated = trained.evaluate(episodes=1, seed=7, n_agents=3, max_steps=50)
    assert ungated.path_length_ratio_standing is None and ungated.blocked_radius_m is None
    out = tmp_path / "gated.json"
    assert cli.main(["evaluate", "--agent-type", "holonomic", "--sim", "kinematic", "--episodes", "1", "--agents", "4",
                     "--steps", "200", "--seeds", "7-8", "--gating", "--clearance", "0.35", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert "2 x robot radius + gate clearance" in report["path_length_ratio_standing_reference"]
    assert [row["blocked_radius_m"] for row in report["per_seed"]] == [0.75, 0.75]
    measured = [row["path_length_ratio_standing"] for row in report["per_seed"]]
    assert report["worst_seed"]["path_length_ratio_standing"]["value"] == max(v for v in measured if v is not None)
