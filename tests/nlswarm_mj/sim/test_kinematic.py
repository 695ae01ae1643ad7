"""The kinematic baseline moves as its models say, casts rays correctly and resolves contacts."""

import numpy as np
import pytest

from nlswarm_mj.sim import overlay
from nlswarm_mj.agents import BICYCLE_STEER_ANGLES, SPECS
from nlswarm_mj.sim.backends import make_backend
from nlswarm_mj.sim.backends.kinematic import BICYCLE_ACCEL, KinematicBackend
from nlswarm_mj.sim.world import Obstacle, WorldConfig


def backend(types, poses, **config):
    b = KinematicBackend(WorldConfig(agent_types=tuple(types), **config))
    b.reset(np.random.default_rng(0), np.asarray(poses, dtype=np.float64))
    return b


def run(b, actions, steps):
    for _ in range(steps):
        report = b.step(np.asarray(actions))
    return report


def test_holonomic_translates_without_turning():
    b = backend(["holonomic"] * 4, [[0, 0, 0.3], [2, 0, 0.3], [-2, 0, 0.3], [0, 2, 0.3]])
    run(b, [0, 1, 2, 3], 10)  # up, down, left, right for 1 s at 1 m/s
    np.testing.assert_allclose(
        b.poses(), [[0, 1, 0.3], [2, -1, 0.3], [-3, 0, 0.3], [1, 2, 0.3]], atol=1e-9
    )
    np.testing.assert_allclose(b.observations()[3], [1, 2, 1, 0], atol=1e-6)  # x, y, vx, vy


def test_tank_forward_follows_heading_and_rotate_turns_in_place():
    b = backend(["tank", "tank"], [[0, 0, np.pi / 4], [2, 2, 0.0]])
    run(b, [0, 2], 10)  # forward 1 s; rotate_left 1 s at 2 rad/s
    x, y, theta = b.poses()[0]
    assert (x, y) == pytest.approx(
        (np.sqrt(0.5), np.sqrt(0.5)), abs=1e-9
    ) and theta == pytest.approx(np.pi / 4)
    x, y, theta = b.poses()[1]
    assert (x, y) == pytest.approx((2.0, 2.0), abs=1e-12)
    assert theta == pytest.approx(2.0, abs=1e-9)
    v, omega = b.observations()[1][3:]
    assert v == pytest.approx(0.0, abs=1e-9) and omega == pytest.approx(2.0)


@pytest.mark.parametrize("action", [2, 3, 4, 5])
def test_bicycle_circles_with_radius_wheelbase_over_tan_steer(action):
    b = backend(["bicycle"], [[0.0, 0.0, 0.0]], bicycle_wheelbase=0.35)
    run(b, [action], 20)  # let speed and steering settle
    points = []
    for _ in range(60):
        b.step(np.array([action]))
        points.append(b.poses()[0, :2])
    points = np.array(points)
    # circle through the settled path: least squares on x^2 + y^2 + D x + E y + F = 0
    A = np.column_stack([points, np.ones(len(points))])
    D, E, F = np.linalg.lstsq(A, -(points**2).sum(axis=1), rcond=None)[0]
    radius = np.sqrt(D**2 / 4 + E**2 / 4 - F)
    steer = BICYCLE_STEER_ANGLES[action - 2]
    assert radius == pytest.approx(0.35 / np.tan(abs(steer)), rel=0.01)
    heading = b.poses()[0, 2]
    to_centre = np.array([-D / 2, -E / 2]) - points[-1]
    turning_left = np.cos(heading) * to_centre[1] - np.sin(heading) * to_centre[0] > 0
    assert turning_left == (steer > 0)


def test_bicycle_speed_and_steering_approach_set_points_at_finite_rate():
    b = backend(["bicycle"], [[0.0, 0.0, 0.0]])
    b.step(np.array([2]))  # hard left: steer to +30°, speed to 1 m/s
    *_, steer, v, _omega = b.observations()[0]
    assert v == pytest.approx(BICYCLE_ACCEL * 0.1) and 0 < steer < BICYCLE_STEER_ANGLES[0]
    run(b, [2], 5)
    _, _, _, steer, v, omega = b.observations()[0]
    assert v == pytest.approx(1.0) and steer == pytest.approx(BICYCLE_STEER_ANGLES[0], abs=1e-4)
    assert omega == pytest.approx(1.0 / 0.35 * np.tan(steer), rel=1e-5)


def test_lidar_reads_wall_and_robot_at_known_distances():
    b = backend(["tank", "holonomic"], [[3.5, 0.0, 0.0], [1.0, 0.0, np.pi / 2]])
    ranges = b.lidar()
    assert ranges[0, 0] == pytest.approx(1.5)  # wall at x = 5 ahead
    assert ranges[0, 4] == pytest.approx(3.5 - 1.0 - 0.2)  # the other robot's disc behind
    assert ranges[0, 2] == pytest.approx(3.0)  # nothing within range to the left: the cap
    assert ranges[1, 6] == pytest.approx(
        3.5 - 1.0 - 0.2
    )  # robot 1 faces +y; its ray 6 (-90°) points at +x
    assert ranges[1, 2] == pytest.approx(3.0)  # and its ray 2 (+90°) at -x: nothing within range


def test_lidar_hits_a_box_obstacle_face_and_misses_beside_it():
    b = backend(["holonomic"], [[0.0, 0.0, 0.0]], obstacles=(Obstacle(0.0, 2.0, 0.5, 0.25),))
    ranges = b.lidar()
    assert ranges[0, 2] == pytest.approx(1.75)  # ray at +90° meets the face y = 1.75
    assert ranges[0, 1] == pytest.approx(3.0)  # ray at +45° passes the box's corner (0.5, 1.75)


def test_driving_into_a_wall_stops_at_the_wall_and_reports_collisions():
    b = backend(["holonomic", "tank"], [[4.0, 0.0, 0.0], [0.0, -4.0, -np.pi / 2]])
    report = run(b, [3, 0], 20)
    assert b.poses()[0, 0] == pytest.approx(5.0 - 0.2)
    assert b.poses()[1, 1] == pytest.approx(-5.0 + 0.2)
    assert report.collisions.tolist() == [1, 1] and not report.diverged
    vx = b.observations()[0][2]
    assert vx == pytest.approx(0.0, abs=1e-9)  # blocked: measured velocity is what it really moved


def test_robots_do_not_pass_through_each_other_or_obstacles():
    b = backend(
        ["holonomic", "holonomic"],
        [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        obstacles=(Obstacle(0.0, 2.0),),
    )
    run(b, [3, 2], 30)  # drive at each other for 3 s
    gap = np.linalg.norm(b.poses()[0, :2] - b.poses()[1, :2])
    assert gap >= 2 * 0.2 - 0.11  # at most one period of closing before the push-back
    assert b.poses()[0, 0] < b.poses()[1, 0]
    b.reset(np.random.default_rng(0), np.array([[0.0, 1.0, 0.0], [3.0, 0.0, 0.0]]))
    run(b, [0, 0], 20)  # robot 0 drives up into the box (y from 1.7 to 2.3)
    assert b.poses()[0, 1] == pytest.approx(1.7 - 0.2)


def test_random_reset_is_seeded_and_free():
    cfg = WorldConfig(agent_types=("tank",) * 30, obstacles=(Obstacle(0, 0, 1.0, 1.0),))
    a, b = KinematicBackend(cfg), KinematicBackend(cfg)
    a.reset(np.random.default_rng(5))
    b.reset(np.random.default_rng(5))
    np.testing.assert_array_equal(a.poses(), b.poses())
    xy = a.poses()[:, :2]
    d = np.linalg.norm(xy[:, None] - xy[None], axis=2) + np.eye(30) * 10
    assert d.min() >= 0.4 and (np.abs(xy) > 1.2).any(axis=1).all()


def test_render_draws_robots_in_their_type_colour_where_they_are():
    b = backend(["holonomic", "tank", "bicycle"], [[-3, 0, 0], [0, 0, 0], [3, 0, 0]])
    frame = b.render(320, 240, targets=np.array([[0.0, 3.0], [np.nan, np.nan], [np.nan, np.nan]]))
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    for (x, y), t in zip([(-3, 0), (0, 0), (3, 0)], ["holonomic", "tank", "bicycle"]):
        col, row = overlay.world_to_pixel(
            [x - 0.12, y], 10.0, 320, 240, overlay.TOP_VIEW_MARGIN
        )  # beside label, behind heading mark
        assert tuple(frame[int(row), int(col)]) == overlay.AGENT_COLORS[t]
    col, row = overlay.world_to_pixel([0.0, 3.0], 10.0, 320, 240, overlay.TOP_VIEW_MARGIN)
    assert tuple(frame[int(row), int(col)]) == overlay.AGENT_COLORS["holonomic"]  # target cross


def test_make_backend_builds_kinematic_and_refuses_unknown():
    cfg = WorldConfig(agent_types=("tank",))
    assert isinstance(make_backend(cfg, "kinematic"), KinematicBackend)
    with pytest.raises(ValueError, match="unknown backend 'ode'"):
        make_backend(cfg, "ode")


def test_step_refuses_out_of_range_actions():
    b = backend(["tank", "bicycle"], [[0, 0, 0], [1, 1, 0]])
    n = len(SPECS["tank"].actions)
    with pytest.raises(ValueError, match=rf"action {n} is not in 0..{n - 1} for agent 0"):
        b.step(np.array([n, 0]))


def test_stop_holds_position_and_the_bicycle_brakes_at_its_finite_rate():
    types = ["holonomic", "tank", "bicycle"]
    stop = [SPECS[t].actions.index("stop") for t in types]
    b = backend(types, [[-3, 0, 0], [0, 0, 0], [3, 0, 0]])
    run(b, [3, 0, 0], 10)  # all drive right / forward at 1 m/s
    before = b.poses()
    b.step(np.array(stop))
    assert b.observations()[2][4] == pytest.approx(1.0 - BICYCLE_ACCEL * 0.1)  # still rolling
    run(b, stop, 5)
    after = b.poses()
    np.testing.assert_allclose(after[:2], before[:2], atol=1e-12)  # holonomic and tank stop dead
    assert 0.0 < after[2, 0] - before[2, 0] < 0.2  # the bicycle coasts to a halt
    assert b.observations()[2][4] == 0.0
