"""The tank detour and settling, driven through the situations they exist for, on the kinematic
simulator with the run's gate (±60°, 0.35 m): a tank whose drive to its target is vetoed by a
parked robot gets there (the shipped planner spins in place behind it); an arrived tank nudged a
few centimetres stays stopped; one pushed out drives back and stops again."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from nlswarm_mj.app import training
from nlswarm_mj.control.controller import CMLController, PlannerOptions
from nlswarm_mj.control.settle import Settle
from nlswarm_mj.sim.env import parallel_env

STOP = 4  # the tank's env actions: forward, backward, rotate_left, rotate_right, stop


def _controller(**changes) -> CMLController:
    """The shipped tank map planning with its shipped options, ``changes`` applied."""
    trained = training.load_default("tank", "kinematic")
    return trained.with_options(dataclasses.replace(trained.controller.options, **changes)).controller


def _drive(controller: CMLController, poses, targets, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Run the gated kinematic swarm from ``poses``; returns the final states and each period's actions."""
    env = parallel_env(agent_types="tank", backend="kinematic", n_agents=len(poses), gating=True,
                       clearance=0.35, gate_cone=math.radians(60), max_cycles=10**6)
    targets = np.asarray(targets, dtype=np.float64)
    try:
        obs, infos = env.reset(seed=0, options={"poses": np.asarray(poses, dtype=np.float64)})
        env.set_targets(targets)
        names, actions = env.possible_agents, []
        for _ in range(steps):
            states = np.stack([obs[n] for n in names]).astype(np.float64)
            masks = np.stack([infos[n]["action_mask"] for n in names])
            actions.append(controller.act(states, targets, masks))
            obs, _, _, _, infos = env.step(dict(zip(names, actions[-1].tolist())))
        return np.stack([obs[n] for n in names]).astype(np.float64), np.array(actions)
    finally:
        env.close()


@pytest.mark.parametrize("offset", [0.0, 0.1])
def test_a_tank_gated_by_a_parked_robot_goes_around_it_to_its_target(offset: float) -> None:
    # tank 0 drives east to (2, y); tank 1 is parked at its own target right on the way
    poses, targets = [[-2.0, offset, 0.0], [0.0, 0.0, 0.0]], [[2.0, offset], [0.0, 0.0]]
    states, actions = _drive(_controller(detour=True, settle=0.4), poses, targets, 300)
    assert np.hypot(*(states[0, :2] - targets[0])) <= 0.5
    assert (actions[-50:, 0] == STOP).all()  # and it stays there
    assert np.hypot(*(states[1, :2] - targets[1])) <= 0.1  # the parked one was not pushed away
    # the shipped planner without the detour spins behind the parked robot (the paper's failure)
    states, actions = _drive(_controller(detour=False, settle=None), poses, targets, 300)
    assert np.hypot(*(states[0, :2] - targets[0])) > 1.5 and (actions[-50:, 0] != STOP).all()


def test_a_detour_needs_four_heading_bins_and_the_hold() -> None:
    with pytest.raises(ValueError, match="detour needs"):
        _controller(detour=True, hold=False)


def test_an_arrived_tank_nudged_a_few_centimetres_stays_stopped() -> None:
    target = np.array([[1.02, 0.25]])  # just inside its cell (x from 1.0 to 1.5)
    settled, plain = _controller(settle=0.4), _controller(settle=None)
    for controller in (settled, plain):
        assert controller.act([[1.05, 0.25, 0.0]], target, None).tolist() == [STOP]  # arrived in the cell
    nudged = [[0.98, 0.25, 0.0]]  # 4 cm off the target, across the cell edge
    assert settled.act(nudged, target, None).tolist() == [STOP]
    assert plain.act(nudged, target, None).tolist() != [STOP]  # by cell: not arrived, it turns to get back


def test_an_arrived_robot_stays_within_the_margin_of_where_it_arrived_and_no_farther() -> None:
    from nlswarm_mj.control.piece import Period

    def period(x: float) -> Period:
        return Period(states=np.array([[x, 0.0, 0.0]]), targets=np.array([[0.0, 0.0]]), nodes=np.array([0]),
                      action_mask=None, has_target=np.array([True]), arrived=np.array([False]),
                      actions=np.array([STOP]), coasting=np.array([False]))

    settle = Settle(radius=0.3, margin=0.05)
    arrivals = []
    for x in (0.6, 0.29, 0.34, 0.36, 0.33):  # arrives at 0.29 m, so it stays so up to 0.35 m
        p = period(x)
        settle.start(p)
        arrivals.append(bool(p.arrived[0]))
    assert arrivals == [False, True, True, False, False]  # pushed to 0.36 m it is active again


def test_an_arrived_tank_pushed_out_drives_back_and_stops_again() -> None:
    controller = _controller(settle=0.4, detour=True)
    target = [[1.25, 0.25]]
    assert controller.act([[1.3, 0.3, 0.0]], np.array(target), None).tolist() == [STOP]
    # pushed a metre away (the controller keeps its memory): it re-enters and settles
    states, actions = _drive(controller, [[0.25, 0.25, 0.0]], target, 150)
    assert (actions[:5, 0] != STOP).any()
    assert np.hypot(*(states[0, :2] - target[0])) <= 0.5 and (actions[-20:, 0] == STOP).all()


def test_settle_and_detour_are_saved_planner_options() -> None:
    options = PlannerOptions(hold=True, detour=True, settle=0.4)
    assert dataclasses.asdict(options)["settle"] == 0.4
    with pytest.raises(ValueError, match="settle"):
        PlannerOptions(settle=0.0)


def test_a_tank_walled_off_by_two_parked_robots_goes_around_them_instead_of_circling_a_cell_corner() -> None:
    # formation bench, seed 24, "form a circle around agent 1": tank 8 (at (-0.41, -1.64), facing east) has
    # its target 2 m north, behind parked robots 0 and 9 (0.9 m apart: the gate lets no tank between them).
    # The follower used to count a leg in cells entered, so beside the cell corner at (0, -2) every 0.1 m
    # drive across an edge was a leg and it turned toward the wall again: it circled that corner until the
    # command ended. With legs in metres and the obstacle lost after three free turns, it goes around.
    parked = [[-0.5, -0.94], [0.7, 0.06], [-0.05, 1.28], [1.51, -1.27], [0.85, 1.9], [1.99, -0.85],
              [2.06, 0.01], [1.98, 1.25], [-0.41, -1.64], [0.37, -1.19]]
    targets = [[-0.6, -0.69], [np.nan, np.nan], [-0.26, 1.21], [1.22, -1.35], [0.7, 1.56], [2.0, -0.69],
               [2.18, 0.32], [1.67, 1.21], [-0.77, 0.32], [0.19, -1.35]]
    poses = [[x, y, 0.0] for x, y in parked]
    states, actions = _drive(_controller(), poses, targets, 450)
    assert np.hypot(*(states[8, :2] - targets[8])) <= 0.5 and (actions[-20:, 8] == STOP).all()
    others = [i for i in range(10) if i not in (1, 8)]
    start = np.array(parked)[others]
    assert (np.hypot(*(states[others, :2] - start).T) <= 0.15).all()  # the parked robots were not pushed away



def test_a_tank_that_spins_on_the_spot_beside_a_parked_robot_detours_and_the_formation_forms() -> None:
    # formation bench, seed 22 (a development seed), "form a circle around agent 1": from period ~450 tank 8
    # (at (-3.6, -0.9), its target 1.5 m north-west, robot 0 parked north of it) turned left and right on
    # the spot to the end: eq. 5's best action was a turn, never the vetoed drive, so no detour started.
    # A full turn on the spot far from the target now counts as a hit on the blocked way the CML likes best.
    from nlswarm_mj.app.pipeline import RunConfig, run_commands
    from nlswarm_mj.app.sequence import parse_sequence

    text = "form a circle around agent 1"
    result = run_commands(text, parse_sequence(text), RunConfig(agent_type="tank", sim="kinematic", seed=22))
    assert result.segments[0].reached
    assert np.nanmax(result.segments[0].final_distances) <= 0.5
