"""Closing in inside the goal cell (bicycles): the paths of the motions, the choice among them, and the
shipped MuJoCo bicycle on both simulators — stopped 0.5-0.7 m from its target (in its cell, or circling it
with the wheel hard over) it now ends within 0.4 m and stays stopped; without the piece it did not."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from nlswarm_mj.agents import BICYCLE_STEER_ANGLES, BICYCLE_WHEELBASE
from nlswarm_mj.app import training
from nlswarm_mj.control.bicycle_close_in import BACKWARD, FORWARD, STEERS, STOP, BicycleCloseIn, motion_paths
from nlswarm_mj.control.controller import CMLController
from nlswarm_mj.control.piece import Period
from nlswarm_mj.sim.env import parallel_env

HARD_LEFT, HARD_RIGHT = STEERS[0], STEERS[-1]
R_HARD = BICYCLE_WHEELBASE / np.tan(BICYCLE_STEER_ANGLES[0])
SUCCESS_RADIUS = 0.5  # nlswarm evaluate's: one cell
BEFORE = {"close_in": None}
"""The MuJoCo bicycle's arrival before: settling and approach only."""


def test_each_motion_s_path_passes_the_target_where_the_geometry_says() -> None:
    closest, travel = motion_paths(np.array([[1.0, 0.0], [R_HARD, R_HARD], [-0.5, 0.3]]))
    assert closest[0, FORWARD] == pytest.approx(0.0) and travel[0, FORWARD] == pytest.approx(1.0)
    assert closest[0, BACKWARD] == pytest.approx(1.0)  # straight ahead: reversing only gets farther
    # a quarter of the hard-left circle ends at (r, r)
    assert closest[1, HARD_LEFT] == pytest.approx(0.0, abs=1e-12)
    assert travel[1, HARD_LEFT] == pytest.approx(np.pi / 2 * R_HARD)
    assert closest[1, HARD_RIGHT] > 0.5
    assert closest[2, BACKWARD] == pytest.approx(0.3) and travel[2, BACKWARD] == pytest.approx(0.5)


def _period(x: float, y: float, theta: float, mask=None, arrived=True) -> Period:
    """One bicycle at (x, y) facing ``theta``, its target at the origin."""
    return Period(states=np.array([[x, y, theta, 0.0, 0.0, 0.0]]), targets=np.zeros((1, 2)),
                  nodes=np.zeros(1, dtype=np.int64), action_mask=None if mask is None else np.array([mask]),
                  has_target=np.array([True]), arrived=np.array([arrived]), actions=np.array([STOP]),
                  coasting=np.array([False]))


def _act(piece: BicycleCloseIn, *args, **kwargs) -> int:
    period = _period(*args, **kwargs)
    piece.start(period)
    return int(period.actions[0])


def test_an_arrived_bicycle_takes_the_arc_through_its_target_or_reverses_to_make_room() -> None:
    # the target a quarter of the hard-left circle ahead: steer hard left
    assert _act(BicycleCloseIn(0.4), -R_HARD, -R_HARD, 0.0) == HARD_LEFT
    # the target square to its left, 0.52 m: no arc passes within 0.2 m, nor a straight line: reverse
    assert _act(BicycleCloseIn(0.4), 0.0, -0.52, 0.0) == BACKWARD
    # the same with the reverse vetoed: no forward path passes near, so it waits
    assert _act(BicycleCloseIn(0.4), 0.0, -0.52, 0.0, mask=[1, 0, 1, 1, 1, 1, 1]) == STOP
    # behind-left: a reverse first rather than most of the hard-left circle (which passes 0.1 m off) ...
    assert _act(BicycleCloseIn(0.4), 0.5, -0.6, 0.0) == BACKWARD
    # ... but the long way round where the reverse is vetoed
    assert _act(BicycleCloseIn(0.4), 0.5, -0.6, 0.0, mask=[1, 0, 1, 1, 1, 1, 1]) == HARD_LEFT
    # behind-left 0.61 m aside, the reverse vetoed (dev seed 76, by a wall): the hard-left circle passes 0.39 m
    # off, within the radius, where it stops; it had waited there for good
    assert _act(BicycleCloseIn(0.4), 0.21, -0.61, 0.0, mask=[1, 0, 1, 1, 1, 1, 1]) == HARD_LEFT


def test_within_the_radius_or_not_arrived_it_leaves_the_bicycle_alone() -> None:
    assert _act(BicycleCloseIn(0.4), 0.3, 0.0, np.pi) == STOP
    period = _period(0.0, -0.52, 0.0, arrived=False)
    BicycleCloseIn(0.4).start(period)
    assert (int(period.actions[0]), bool(period.arrived[0])) == (STOP, False)


def test_a_reversing_bicycle_stays_arrived_beyond_the_settle_radius_until_its_patience_ends() -> None:
    piece = BicycleCloseIn(0.4, patience=3)
    assert _act(piece, 0.0, -0.52, 0.0) == BACKWARD
    for _ in range(2):  # reversed 0.6 m off: not arrived by any other rule, still the piece's
        period = _period(-0.3, -0.52, 0.0, arrived=False)
        piece.start(period)
        assert bool(period.arrived[0]) and int(period.actions[0]) != STOP
    period = _period(-0.3, -0.52, 0.0, arrived=False)
    piece.start(period)  # patience spent: the planner has it back
    assert not period.arrived[0]


def test_a_bicycle_that_turned_a_full_circle_near_its_target_without_getting_closer_has_arrived() -> None:
    piece = BicycleCloseIn(0.4)
    for k in range(40):  # 0.65 m round the target, heading tangent, 9° a period: a full circle in 40 periods
        angle = 2 * np.pi * k / 40
        period = _period(0.65 * np.cos(angle), 0.65 * np.sin(angle), angle + np.pi / 2, arrived=False)
        piece.start(period)
        assert not period.arrived[0]  # not before the circle is complete
    for k in (40, 41):  # back at the start and one step on: 360° and 369° turned, no closer
        angle = 2 * np.pi * k / 40
        period = _period(0.65 * np.cos(angle), 0.65 * np.sin(angle), angle + np.pi / 2, arrived=False)
        piece.start(period)
    assert period.arrived[0] and int(period.actions[0]) != STOP


def test_a_bicycle_whose_patience_is_spent_is_not_held_arrived_by_its_laps() -> None:
    # MuJoCo development seed 97, "form a star in the center": a bicycle circled its target, closed in until its
    # patience ran out, and then stood still 1.14 m off, every motion permitted, to the end of the command: its
    # laps kept it arrived, and an arrived bicycle whose patience is spent is moved by nobody
    piece = BicycleCloseIn(0.4, patience=3)
    for k in range(42):  # 0.65 m round the target, as above: a full circle, then arrived by its laps
        angle = 2 * np.pi * k / 40
        period = _period(0.65 * np.cos(angle), 0.65 * np.sin(angle), angle + np.pi / 2, arrived=False)
        piece.start(period)
    assert period.arrived[0]
    for _ in range(3):  # its patience: three periods of closing in that bring it no closer (the gate holds it)
        period = _period(1.0, 0.0, np.pi / 2, arrived=False)
        piece.start(period)
    period = _period(1.0, 0.0, np.pi / 2, arrived=False)
    piece.start(period)
    assert not period.arrived[0]  # the planner has it back


def test_a_parked_bicycle_pushed_off_its_point_is_left_to_the_planner() -> None:
    piece = BicycleCloseIn(0.4)
    for k in range(60):  # pushed sideways from 0.2 to 0.8 m, its heading unchanged
        period = _period(0.2 + 0.01 * k, 0.0, np.pi / 2, arrived=False)
        piece.start(period)
        assert not period.arrived[0]


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ValueError, match="bicycle close_in"):
        BicycleCloseIn(0.4, aim=0.5)


def _controller(**changes) -> CMLController:
    """The shipped MuJoCo bicycle map planning with its shipped options, ``changes`` applied."""
    trained = training.load_default("bicycle", "mujoco")
    return trained.with_options(dataclasses.replace(trained.controller.options, **changes)).controller


def test_the_mujoco_bicycle_ships_close_in() -> None:
    options = _controller().options
    assert (options.close_in, options.arrive_stalled, options.settle, options.approach) == (0.4, None, 0.4, True)


@pytest.mark.parametrize("sim", ["kinematic", "mujoco"])
@pytest.mark.parametrize("theta", [0.1, 1.67, 3.24, 4.81])
def test_a_bicycle_stopped_half_a_metre_off_in_its_goal_cell_now_reaches_its_target(sim, theta, drive) -> None:
    pose, target = [0.45, 0.37, theta], [0.05, 0.05]  # both in cell [0, 0.5]², 0.51 m apart
    distance, actions = drive(_controller(**BEFORE), pose, target, steps=60, sim=sim)
    assert distance > SUCCESS_RADIUS and (actions == STOP).all()  # arrived by its cell: never moved
    distance, actions = drive(_controller(), pose, target, steps=150, sim=sim)
    assert distance <= 0.45 and (actions[-50:] == STOP).all()


@pytest.mark.parametrize("sim", ["kinematic", "mujoco"])
def test_a_bicycle_that_circled_its_target_with_the_wheel_hard_over_now_stops_there(sim, drive) -> None:
    # from a MuJoCo formation (dev seed 76): the CML holds steer-hard-right round the target 0.6-0.7 m off
    pose, target = [-3.97, -1.48, 0.32], [-3.88, -2.15]
    distance, actions = drive(_controller(**BEFORE), pose, target, steps=300, sim=sim)
    assert distance > SUCCESS_RADIUS and not (actions[-50:] == STOP).all()
    distance, actions = drive(_controller(), pose, target, steps=300, sim=sim)
    assert distance <= 0.45 and (actions[-50:] == STOP).all()


def test_a_bicycle_arrived_by_its_laps_farther_than_the_reach_drives_at_its_target_rather_than_away() -> None:
    # MuJoCo development seed 85 (episode 3, robot 8): arrived by circling 0.8-1.2 m off, the piece found no path
    # through the target within its 1.0 m reach and reversed, which only took it farther: out to the leash, driven
    # back in by the planner, reversed again, for its 15 s of patience; it entered its goal cell 29.7 times the
    # shortest path late. Its target straight ahead 1.15 m, or 1.14 m off 47° to its right:
    assert _act(BicycleCloseIn(0.4), 0.0, 1.15, -np.pi / 2) == FORWARD
    assert _act(BicycleCloseIn(0.4), -0.78, 0.83, 0.0) in (FORWARD, *STEERS)
    # within the reach a reverse still makes room for an arc (the target square to its left, above)
    assert _act(BicycleCloseIn(0.4), 0.0, -0.52, 0.0) == BACKWARD


@pytest.mark.parametrize("sim", ["kinematic", "mujoco"])
def test_a_bicycle_closing_in_from_beyond_the_reach_gets_there_in_a_few_periods(sim) -> None:
    # the piece alone drives the simulated bicycle, held arrived (as its laps hold it): from 1.15 m, the target 47°
    # to its right, it stops within the radius; it used to reverse away from the target until its patience ran out
    piece = BicycleCloseIn(0.4)
    env = parallel_env(agent_types="bicycle", backend=sim, n_agents=1, gating=False, max_cycles=10**6)
    target = np.array([[0.0, 0.0]])
    try:
        obs, infos = env.reset(seed=0, options={"poses": np.array([[-0.78, 0.83, 0.0]])})
        env.set_targets(target)
        name, actions = env.possible_agents[0], []
        for _ in range(150):
            state = obs[name][None].astype(np.float64)
            period = Period(states=state, targets=target, nodes=np.zeros(1, dtype=np.int64),
                            action_mask=infos[name]["action_mask"][None], has_target=np.array([True]),
                            arrived=np.array([True]), actions=np.array([STOP]), coasting=np.array([False]))
            piece.start(period)
            actions.append(int(period.actions[0]))
            obs, _, _, _, infos = env.step({name: actions[-1]})
        distance = float(np.hypot(*obs[name][:2]))
    finally:
        env.close()
    assert distance <= 0.4 and actions.count(BACKWARD) == 0 and actions.index(STOP) < 40
