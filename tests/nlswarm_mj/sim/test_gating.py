"""Lidar gating from the simulators' real rangefinders (both backends) and the rule itself."""

import numpy as np
import pytest

import nlswarm_mj
from nlswarm_mj.agents import SPECS
from nlswarm_mj.sim.gating import LidarGate, action_mask

BACKENDS = ["kinematic", "mujoco"]


def by_name(agent_type, mask):
    """The mask as {action name: 0/1}, so assertions read as the actions they are about."""
    return dict(zip(SPECS[agent_type].actions, np.asarray(mask).tolist(), strict=True))


def still_actions(agent_type):
    """Actions that move nothing (rotations in place, a stop action if the type has one)."""
    return [a for a in SPECS[agent_type].actions if a.startswith("rotate") or a == "stop"]


def reset_at(backend, agent_type, pose, clearance=0.5):
    env = nlswarm_mj.parallel_env(
        agent_types=agent_type, n_agents=1, backend=backend, clearance=clearance
    )
    _, infos = env.reset(options={"poses": [pose]})
    return env, by_name(agent_type, infos["agent_0"]["action_mask"])


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("agent_type", ["tank", "bicycle"])
def test_facing_a_wall_reads_its_distance_and_forbids_driving_into_it(backend, agent_type):
    env, mask = reset_at(backend, agent_type, [4.4, 0.0, 0.0])  # wall face at x = 5, 0.6 m ahead
    assert env.backend.lidar()[0, 0] == pytest.approx(0.6, abs=0.02)
    assert mask["forward"] == 0 and mask["backward"] == 1
    if agent_type == "bicycle":  # every steering primitive also drives forward into the wall
        assert all(v == 0 for k, v in mask.items() if k.startswith("steer"))
    assert all(mask[a] == 1 for a in still_actions(agent_type))  # always permitted
    env.close()


@pytest.mark.parametrize("backend", BACKENDS)
def test_holonomic_mask_maps_world_directions_through_the_heading(backend):
    # Wall to the east (world +x), robot heading +y: the wall lies in its body frame at -90°.
    env, mask = reset_at(backend, "holonomic", [4.5, 0.0, np.pi / 2])
    assert env.backend.lidar()[0, 6] == pytest.approx(0.5, abs=0.02)
    assert mask["right"] == 0  # into the wall
    assert mask["up"] == mask["down"] == mask["left"] == 1
    env.close()


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("agent_type", ["holonomic", "tank", "bicycle"])
def test_nothing_is_masked_in_open_space(backend, agent_type):
    env, mask = reset_at(backend, agent_type, [0.0, 0.0, 0.7])
    assert all(m == 1 for m in mask.values())
    env.close()


@pytest.mark.parametrize("backend", BACKENDS)
def test_another_robot_ahead_is_gated(backend):
    env = nlswarm_mj.parallel_env(agent_types="tank", n_agents=2, backend=backend)
    _, infos = env.reset(
        options={"poses": [[0.0, 0.0, 0.0], [0.6, 0.0, np.pi]]}
    )  # face to face, 0.2 m gap
    for agent in ("agent_0", "agent_1"):
        mask = by_name("tank", infos[agent]["action_mask"])
        assert mask["forward"] == 0 and mask["backward"] == 1
        assert mask["rotate_left"] == mask["rotate_right"] == 1
    env.close()


def test_clearance_is_the_gap_beyond_the_robot_radius():
    ranges = np.full(8, 3.0)
    ranges[0] = 0.65  # 0.45 m gap in front of a 0.2 m robot
    assert action_mask("tank", ranges, 0.0, clearance=0.5, agent_radius=0.2)[0] == 0
    assert action_mask("tank", ranges, 0.0, clearance=0.4, agent_radius=0.2)[0] == 1


def test_bicycle_steering_primitives_look_along_their_arcs():
    ranges = np.full(8, 3.0)
    ranges[1] = 0.4  # something close at +45° (front left)
    mask = by_name("bicycle", action_mask("bicycle", ranges, 0.0, clearance=0.5))
    assert mask["steer_hard_left"] == 0 and mask["steer_left"] == 0  # they steer towards it
    assert mask["steer_right"] == mask["steer_hard_right"] == mask["backward"] == 1
    assert mask["forward"] == 0  # straight ahead: the 45° ray is inside the ±45° cone


def test_boxed_in_robot_keeps_its_least_bad_actions():
    ranges = np.array([0.3, 0.3, 0.3, 0.3, 0.3, 0.55, 0.6, 0.55])  # all close; least so around -90°
    mask = by_name("holonomic", action_mask("holonomic", ranges, 0.0, clearance=0.5))
    # stop, and the least-bad motion "down" (world -y = body -90° at heading 0): a way out
    assert mask == {"up": 0, "down": 1, "left": 0, "right": 0, "stop": 1}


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
