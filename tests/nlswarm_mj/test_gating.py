"""Lidar gating from the simulators' real rangefinders (both backends) and the rule itself."""

import numpy as np
import pytest

import nlswarm_mj
from nlswarm_mj.gating import LidarGate, action_mask

BACKENDS = ["kinematic", "mujoco"]


def reset_at(backend, agent_type, pose, clearance=0.5):
    env = nlswarm_mj.parallel_env(
        agent_types=agent_type, n_agents=1, backend=backend, clearance=clearance
    )
    _, infos = env.reset(options={"poses": [pose]})
    return env, infos["agent_0"]["action_mask"].tolist()


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("agent_type", ["tank", "bicycle"])
def test_facing_a_wall_reads_its_distance_and_forbids_driving_into_it(backend, agent_type):
    env, mask = reset_at(backend, agent_type, [4.4, 0.0, 0.0])  # wall face at x = 5, 0.6 m ahead
    assert env.backend.lidar()[0, 0] == pytest.approx(0.6, abs=0.02)
    assert mask[0] == 0 and mask[1] == 1  # forward forbidden, backward free
    if agent_type == "tank":
        assert mask[2:] == [1, 1]  # rotations in place are always permitted
    env.close()


@pytest.mark.parametrize("backend", BACKENDS)
def test_holonomic_mask_maps_world_directions_through_the_heading(backend):
    # Wall to the east (world +x), robot heading +y: the wall lies in its body frame at -90°.
    env, mask = reset_at(backend, "holonomic", [4.5, 0.0, np.pi / 2])
    assert env.backend.lidar()[0, 6] == pytest.approx(0.5, abs=0.02)
    assert mask == [1, 1, 1, 0]  # up, down, left permitted; right (into the wall) forbidden
    env.close()


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("agent_type", ["holonomic", "tank", "bicycle"])
def test_nothing_is_masked_in_open_space(backend, agent_type):
    env, mask = reset_at(backend, agent_type, [0.0, 0.0, 0.7])
    assert all(m == 1 for m in mask)
    env.close()


@pytest.mark.parametrize("backend", BACKENDS)
def test_another_robot_ahead_is_gated(backend):
    env = nlswarm_mj.parallel_env(agent_types="tank", n_agents=2, backend=backend)
    _, infos = env.reset(
        options={"poses": [[0.0, 0.0, 0.0], [0.6, 0.0, np.pi]]}
    )  # face to face, 0.2 m gap
    assert infos["agent_0"]["action_mask"].tolist() == [0, 1, 1, 1]
    assert infos["agent_1"]["action_mask"].tolist() == [0, 1, 1, 1]
    env.close()


def test_clearance_is_the_gap_beyond_the_robot_radius():
    ranges = np.full(8, 3.0)
    ranges[0] = 0.65  # 0.45 m gap in front of a 0.2 m robot
    assert action_mask("tank", ranges, 0.0, clearance=0.5, agent_radius=0.2)[0] == 0
    assert action_mask("tank", ranges, 0.0, clearance=0.4, agent_radius=0.2)[0] == 1


def test_bicycle_steering_primitives_look_along_their_arcs():
    ranges = np.full(8, 3.0)
    ranges[1] = 0.4  # something close at +45° (front left)
    mask = action_mask("bicycle", ranges, 0.0, clearance=0.5).tolist()
    assert mask[2] == 0 and mask[3] == 0  # hard left and left steer towards it
    assert mask[4] == 1 and mask[5] == 1 and mask[1] == 1  # right turns and backward do not
    assert mask[0] == 0  # straight ahead: the 45° ray is inside the ±45° cone


def test_boxed_in_robot_keeps_its_least_bad_actions():
    ranges = np.array([0.3, 0.3, 0.3, 0.3, 0.3, 0.55, 0.6, 0.55])  # all close; least so around -90°
    mask = action_mask("holonomic", ranges, 0.0, clearance=0.5).tolist()
    assert mask == [0, 1, 0, 0]  # only "down" (world -y = body -90° at heading 0), never all zeros


def test_vectorised_masks_match_single_robot_masks():
    rng = np.random.default_rng(0)
    types = ["holonomic", "tank", "bicycle", "tank", "holonomic"]
    lidar = rng.uniform(0.2, 3.0, size=(5, 12))
    headings = rng.uniform(-np.pi, np.pi, size=5)
    gate = LidarGate(types, 12, clearance=0.5)
    masks = gate.masks(lidar, headings)
    for i, t in enumerate(types):
        k = gate.n_actions[i]
        np.testing.assert_array_equal(
            masks[i, :k], action_mask(t, lidar[i], headings[i], clearance=0.5)
        )
        assert not masks[i, k:].any()


def test_bad_gate_arguments_are_refused():
    with pytest.raises(ValueError, match="clearance must be >= 0"):
        LidarGate(["tank"], 8, clearance=-0.1)
    with pytest.raises(ValueError, match="unknown agent type"):
        LidarGate(["boat"], 8, clearance=0.5)
    with pytest.raises(ValueError, match="need lidar of shape"):
        LidarGate(["tank"], 8, clearance=0.5).masks(np.ones((1, 6)), np.zeros(1))
    with pytest.raises(ValueError, match="clearance must be in"):
        nlswarm_mj.env(backend="kinematic", clearance=2.9)
