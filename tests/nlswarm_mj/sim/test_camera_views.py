"""The two views of the MuJoCo render: the perspective one shows the robots' bodies where its
projection puts them, with shadows, and its marks land on them; the kinematic one refuses it."""

import numpy as np
import pytest

from nlswarm_mj.sim.backends.kinematic import KinematicBackend
from nlswarm_mj.sim.backends.mujoco_backend import _SUN_DIR, MujocoBackend
from nlswarm_mj.sim.overlay import AGENT_COLORS
from nlswarm_mj.sim.world import WorldConfig

TYPES = ("holonomic", "tank", "bicycle")
POSES = np.array([[-2.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, -2.0, 0.0]])


@pytest.fixture(scope="module")
def backend():
    b = MujocoBackend(WorldConfig(TYPES))
    b.reset(np.random.default_rng(0), poses=POSES)
    yield b
    b.close()


def test_perspective_frame_is_a_real_picture_unlike_the_top_one(backend):
    top = backend.render(320, 240)
    side = backend.render(320, 240, camera="perspective")
    assert side.shape == top.shape == (240, 320, 3)
    assert np.abs(side.astype(int) - top).mean() > 10
    assert side.std() > 10 and len(np.unique(side.reshape(-1, 3), axis=0)) > 200


def test_each_robot_body_is_where_the_perspective_projection_puts_it(backend):
    side = backend.render(320, 240, camera="perspective").astype(int)
    project = backend.projection(320, 240, "perspective")
    for (x, y, _), kind in zip(POSES, TYPES):
        col, row = project([x - 0.1, y, 0.08]).astype(int)  # the body's side, left of the label
        patch = side[row - 1 : row + 2, col - 1 : col + 2].reshape(-1, 3)
        colour = patch[np.argmax(patch.max(axis=1) - patch.min(axis=1))]
        assert np.argmax(colour) == np.argmax(AGENT_COLORS[kind]), (kind, colour)


def test_robots_cast_shadows_the_perspective_camera_sees(backend):
    side = backend.render(320, 240, camera="perspective").astype(int)
    project = backend.projection(320, 240, "perspective")
    away = _SUN_DIR[:2] / np.linalg.norm(_SUN_DIR[:2])
    across = np.array([away[1], -away[0]])
    for x, y, _ in POSES:
        shaded = project(np.array([x, y]) + 0.26 * away).astype(int)
        lit = project(np.array([x, y]) + 0.45 * across).astype(int)
        assert side[shaded[1], shaded[0]].sum() < 0.8 * side[lit[1], lit[0]].sum()


def test_target_marks_are_projected_onto_the_floor(backend):
    targets = np.array([[3.0, -3.0], [np.nan, np.nan], [-3.0, -3.0]])
    plain = backend.render(320, 240, camera="perspective")
    marked = backend.render(320, 240, targets=targets, camera="perspective")
    project = backend.projection(320, 240, "perspective")
    for target, kind in zip(targets[[0, 2]], ("holonomic", "bicycle")):
        col, row = project(target).round().astype(int)
        assert tuple(marked[row, col]) == AGENT_COLORS[kind]
        assert tuple(plain[row, col]) != AGENT_COLORS[kind]


def test_unknown_camera_and_kinematic_perspective_are_refused(backend):
    with pytest.raises(ValueError, match="unknown camera"):
        backend.render(320, 240, camera="fisheye")
    kinematic = KinematicBackend(WorldConfig(TYPES))
    with pytest.raises(ValueError, match="only the top view"):
        kinematic.render(320, 240, camera="perspective")
