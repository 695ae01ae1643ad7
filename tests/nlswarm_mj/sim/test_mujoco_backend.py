"""The MuJoCo backend moves each robot as its kinematics say, reads real rangefinders, reports
collisions and divergence, and renders a labelled top-down frame. All asserted from physics state."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nlswarm_mj.agents import BICYCLE_STEER_ANGLES, SPECS
from nlswarm_mj.sim.backends.mujoco_backend import MujocoBackend
from nlswarm_mj.sim.world import Obstacle, WorldConfig
from nlswarm_mj.sim.overlay import AGENT_COLORS, TOP_VIEW_MARGIN, world_to_pixel


def _backend(*types: str, **kwargs) -> MujocoBackend:
    return MujocoBackend(WorldConfig(tuple(types), **kwargs))


def _drive(backend: MujocoBackend, action: int, seconds: float) -> np.ndarray:
    """Hold ``action`` for every agent; return the K×N×3 poses after each control step."""
    n = backend.config.n_agents
    out = []
    for _ in range(round(seconds / backend.config.control_dt)):
        backend.step(np.full(n, action, dtype=np.int64))
        out.append(backend.poses().copy())
    return np.array(out)


def _angle_diff(a: float, b: float) -> float:
    return (a - b + math.pi) % (2 * math.pi) - math.pi


@pytest.mark.parametrize(
    ("action", "direction"), [(0, (0, 1)), (1, (0, -1)), (2, (-1, 0)), (3, (1, 0))]
)
def test_holonomic_translates_without_turning(action: int, direction: tuple[int, int]) -> None:
    backend = _backend("holonomic")
    backend.reset(np.random.default_rng(0), poses=np.array([[0.0, 0.0, 0.6]]))
    poses = _drive(backend, action, 2.0)
    moved = poses[-1, 0, :2]
    assert abs(_angle_diff(poses[-1, 0, 2], 0.6)) < math.radians(2)
    along = float(moved @ np.array(direction))
    assert along == pytest.approx(2.0 * backend.config.holonomic_speed, rel=0.05)
    assert np.linalg.norm(moved - along * np.array(direction)) < 0.02
    obs = backend.observations()[0]  # x, y, vx, vy
    np.testing.assert_allclose(
        obs[2:], np.array(direction) * backend.config.holonomic_speed, atol=0.05
    )


@pytest.mark.parametrize("heading", [0.0, 2.2])
def test_tank_forward_moves_along_its_heading(heading: float) -> None:
    backend = _backend("tank")
    backend.reset(np.random.default_rng(0), poses=np.array([[-1.0, -1.0, heading]]))
    poses = _drive(backend, SPECS["tank"].actions.index("forward"), 2.0)
    step = poses[-1, 0, :2] - np.array([-1.0, -1.0])
    assert abs(_angle_diff(math.atan2(step[1], step[0]), heading)) < math.radians(3)
    assert np.linalg.norm(step) == pytest.approx(2.0 * backend.config.tank_speed, rel=0.15)
    *_, v, omega = backend.observations()[0]
    assert v == pytest.approx(backend.config.tank_speed, rel=0.15)
    assert abs(omega) < 0.1


@pytest.mark.parametrize(("action", "sign"), [(2, 1.0), (3, -1.0)])
def test_tank_rotate_turns_in_place(action: int, sign: float) -> None:
    backend = _backend("tank")
    backend.reset(np.random.default_rng(0), poses=np.array([[0.5, 0.5, 0.0]]))
    poses = _drive(backend, action, 1.0)
    turned = np.unwrap(np.concatenate([[0.0], poses[:, 0, 2]]))[-1]
    assert turned == pytest.approx(sign * backend.config.tank_turn_rate * 1.0, rel=0.15)
    assert np.linalg.norm(poses[:, 0, :2] - 0.5, axis=1).max() < 0.03
    assert backend.observations()[0][4] == pytest.approx(
        sign * backend.config.tank_turn_rate, rel=0.1
    )


def _fit_circle(xy: np.ndarray) -> float:
    a = np.column_stack([2 * xy, np.ones(len(xy))])
    (cx, cy, c), *_ = np.linalg.lstsq(a, (xy**2).sum(axis=1), rcond=None)
    return float(np.sqrt(c + cx**2 + cy**2))


@pytest.mark.parametrize("action", [2, 5])
def test_bicycle_drives_a_circle_of_radius_wheelbase_over_tan_steer(action: int) -> None:
    backend = _backend("bicycle")
    backend.reset(np.random.default_rng(0), poses=np.array([[0.0, 0.0, 0.0]]))
    poses = _drive(backend, action, 3.0)
    steer = BICYCLE_STEER_ANGLES[action - 2]
    expected = backend.config.bicycle_wheelbase / math.tan(abs(steer))
    assert _fit_circle(poses[5:, 0, :2]) == pytest.approx(expected, rel=0.25)
    turned = np.unwrap(np.concatenate([[0.0], poses[:, 0, 2]]))[-1]
    assert math.copysign(1.0, turned) == math.copysign(1.0, steer)  # left steering turns left
    assert backend.observations()[0][3] == pytest.approx(
        steer, abs=0.05
    )  # the steering hinge angle


def test_bicycle_forward_and_backward_drive_straight() -> None:
    backend = _backend("bicycle")
    backend.reset(np.random.default_rng(0), poses=np.array([[0.0, 0.0, math.pi / 2]]))
    fwd = _drive(backend, 0, 1.5)[-1, 0]
    assert (
        fwd[1] == pytest.approx(1.5 * backend.config.bicycle_speed, rel=0.2) and abs(fwd[0]) < 0.05
    )
    back = _drive(backend, 1, 3.0)[-1, 0]
    assert back[1] < -0.8 and abs(back[0]) < 0.15


@pytest.mark.parametrize("agent_type", ["holonomic", "tank", "bicycle"])
def test_rangefinder_reads_the_distance_to_a_wall_it_faces(agent_type: str) -> None:
    backend = _backend(agent_type, lidar_rays=8)
    half = backend.config.arena_size / 2
    backend.reset(np.random.default_rng(0), poses=np.array([[half - 1.3, 0.0, 0.0]]))
    ranges = backend.lidar()[0]
    assert ranges[0] == pytest.approx(1.3, abs=0.03)  # ray 0 along the heading, from the centre
    assert ranges[4] == backend.config.lidar_range  # facing away: nothing within range
    backend.reset(np.random.default_rng(0), poses=np.array([[0.0, half - 0.8, math.pi / 2]]))
    assert backend.lidar()[0][0] == pytest.approx(0.8, abs=0.03)


@pytest.mark.parametrize("rays", [6, 12])
@pytest.mark.parametrize("agent_type", ["holonomic", "tank", "bicycle"])
def test_another_ray_count_gives_that_many_rays_reading_the_walls_of_a_corner(
    agent_type: str, rays: int
) -> None:
    backend = _backend(agent_type, lidar_rays=rays)
    half, cutoff = backend.config.arena_size / 2, backend.config.lidar_range
    east, north = 1.3, 0.9  # gaps from the robot's centre to the east and north walls
    backend.reset(np.random.default_rng(0), poses=np.array([[half - east, half - north, 0.0]]))
    ranges = backend.lidar()
    assert backend.model.nsensor == rays and ranges.shape == (1, rays)
    angles = 2 * math.pi * np.arange(rays) / rays
    with np.errstate(divide="ignore"):
        to_east = np.where(np.cos(angles) > 1e-9, east / np.cos(angles), np.inf)
        to_north = np.where(np.sin(angles) > 1e-9, north / np.sin(angles), np.inf)
    expected = np.minimum(np.minimum(to_east, to_north), cutoff)
    np.testing.assert_allclose(ranges[0], expected, atol=0.005)


def test_rangefinder_sees_other_robots_but_not_itself() -> None:
    backend = _backend("tank", "bicycle", "holonomic")
    r = backend.config.agent_radius
    backend.reset(
        np.random.default_rng(0),
        poses=np.array([[0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [0.0, -1.0, 0.0]]),
    )
    ranges = backend.lidar()
    assert ranges[0, 0] == pytest.approx(1.5 - r, abs=0.03)  # tank sees the bicycle's hull ahead
    assert ranges[0, 6] == pytest.approx(
        1.0 - r, abs=0.03
    )  # ray 6 of 8 points to -y: the holonomic
    assert ranges[1, 4] == pytest.approx(1.5 - r, abs=0.03)  # bicycle sees the tank behind it
    assert np.all(ranges > r)  # no ray hits its own wheels or hull


def test_obstacle_is_seen_and_counts_as_a_collision() -> None:
    backend = _backend("holonomic", obstacles=(Obstacle(2.0, 0.0, 0.3, 0.3),))
    backend.reset(np.random.default_rng(0), poses=np.array([[0.5, 0.0, 0.0]]))
    assert backend.lidar()[0, 0] == pytest.approx(2.0 - 0.3 - 0.5, abs=0.03)
    hits = [
        backend.step(np.array([3])).collisions[0] for _ in range(15)
    ]  # "right" = +x, into the box
    assert hits[0] == 0 and max(hits) == 1


@pytest.mark.parametrize("agent_type", ["holonomic", "tank", "bicycle"])
def test_collision_is_reported_when_driving_into_a_wall(agent_type: str) -> None:
    backend = _backend(agent_type)
    half = backend.config.arena_size / 2
    backend.reset(np.random.default_rng(0), poses=np.array([[half - 0.8, 0.0, 0.0]]))
    forward = 3 if agent_type == "holonomic" else 0
    hits = [int(backend.step(np.array([forward])).collisions[0]) for _ in range(15)]
    assert hits[0] == 0  # open space first: wheels on the floor are no collision
    assert sum(hits) >= 3
    assert backend.poses()[0, 0] < half - backend.config.agent_radius + 0.02  # the wall stops it


def test_robots_touching_each_other_both_report_a_collision() -> None:
    backend = _backend("holonomic", "holonomic", "holonomic")
    backend.reset(
        np.random.default_rng(0),
        poses=np.array([[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0], [0.0, 3.0, 0.0]]),
    )
    report = backend.step(np.array([3, 2, 0]))  # 0 moves right, 1 left: they meet; 2 moves up alone
    for _ in range(5):
        report = backend.step(np.array([3, 2, 0]))
    assert report.collisions.tolist() == [1, 1, 0]


def test_random_reset_is_seeded_non_overlapping_and_clear_of_obstacles() -> None:
    obstacles = (Obstacle(0.0, 0.0, 1.0, 1.0),)
    backend = _backend(*(["tank", "bicycle", "holonomic"] * 5), obstacles=obstacles)
    backend.reset(np.random.default_rng(7))
    first = backend.poses()
    backend.reset(np.random.default_rng(7))
    np.testing.assert_array_equal(backend.poses(), first)
    xy = first[:, :2]
    gaps = np.linalg.norm(xy[:, None] - xy[None], axis=2) + np.eye(len(xy)) * 99
    assert gaps.min() > 2 * backend.config.agent_radius
    assert np.all(np.abs(xy).max(axis=1) > 1.0 + backend.config.agent_radius)
    assert np.all(np.abs(xy) < backend.config.arena_size / 2 - backend.config.agent_radius)
    assert not backend.data.qvel.any()  # zero velocities after reset


def test_observations_follow_table_one() -> None:
    backend = _backend("holonomic", "tank", "bicycle")
    obs = backend.observations()
    for o, t in zip(obs, backend.config.agent_types):
        assert o.dtype == np.float32 and o.shape == (len(SPECS[t].observation),)
    np.testing.assert_allclose([o[:2] for o in obs], backend.poses()[:, :2], atol=1e-6)


def test_bad_input_is_refused_clearly() -> None:
    backend = _backend("tank", "bicycle")
    with pytest.raises(ValueError, match="outside 0..4"):
        backend.step(np.array([5, 0]))
    with pytest.raises(ValueError, match="one per agent"):
        backend.step(np.array([0]))
    with pytest.raises(ValueError, match="2×3"):
        backend.reset(np.random.default_rng(0), poses=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="inside the arena"):
        backend.reset(np.random.default_rng(0), poses=np.array([[0.0, 0.0, 0.0], [6.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="could not place"):
        _backend(*["holonomic"] * 40, arena_size=2.0).reset(np.random.default_rng(0))


def test_divergence_is_reported_and_stepping_stops_until_reset() -> None:
    backend = _backend("tank", "holonomic")
    backend.data.qvel[0] = np.nan
    report = backend.step(np.array([0, 0]))
    assert report.diverged and report.warnings
    again = backend.step(np.array([0, 0]))
    assert again.diverged and "reset" in again.warnings[0]
    backend.reset(np.random.default_rng(0))
    assert not backend.step(np.array([0, 0])).diverged


def test_render_shows_each_agent_in_its_type_colour_with_overlays() -> None:
    backend = _backend("holonomic", "tank", "bicycle")
    poses = np.array([[-2.0, 2.0, 0.0], [2.0, 2.0, 0.0], [0.0, -2.0, 0.0]])
    backend.reset(np.random.default_rng(0), poses=poses)
    frame = backend.render(320, 240)
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    px = world_to_pixel(poses[:, :2], backend.config.arena_size, 320, 240, TOP_VIEW_MARGIN)
    for (x, y), t in zip(px, backend.config.agent_types):
        patch = (
            frame[int(y) - 3 : int(y) + 4, int(x) + 2 : int(x) + 4].reshape(-1, 3).astype(int)
        )  # beside the label
        colour = patch[np.argmax(patch.max(axis=1) - patch.min(axis=1))]
        assert np.argmax(colour) == np.argmax(AGENT_COLORS[t]), (t, colour)
    targets = np.array([[3.0, -3.0], [np.nan, np.nan], [-3.0, -3.0]])
    with_marks = backend.render(320, 240, targets=targets, trails=[poses[:, :2]] * 3)
    assert np.abs(with_marks.astype(int) - frame).sum() > 0
    tx, ty = world_to_pixel(targets[0], backend.config.arena_size, 320, 240, TOP_VIEW_MARGIN)
    assert tuple(with_marks[int(ty), int(tx)]) != tuple(frame[int(ty), int(tx)])
    backend.close()
