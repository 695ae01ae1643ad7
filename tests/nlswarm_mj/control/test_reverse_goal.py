"""Backing up to a target behind: goal 'bearing' with the heading away from a target far off the robot's heading."""

import dataclasses
import math

import numpy as np
import pytest

from nlswarm_mj.app import training
from nlswarm_mj.control.controller import PlannerOptions
from nlswarm_mj.control.reverse_goal import goal_headings


def _poses(heading: float, bearings_deg: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """A robot at the origin facing ``heading`` and a target 2 m off at each bearing from that heading."""
    angles = heading + np.radians(bearings_deg)
    states = np.tile([0.0, 0.0, heading, 0.0, 0.0, 0.0], (len(angles), 1))
    return states, 2.0 * np.column_stack([np.cos(angles), np.sin(angles)])


def _wrapped(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def test_a_target_beyond_the_angle_gets_the_heading_away_from_it_and_the_others_the_heading_towards_it() -> None:
    heading = 2.8  # near the wrap at +-pi
    bearings = [0.0, 60.0, -100.0, 130.0, -150.0, 179.0]
    states, targets = _poses(heading, bearings)
    towards = np.arctan2(targets[:, 1], targets[:, 0])
    np.testing.assert_allclose(goal_headings(states, targets, None), towards)
    got = goal_headings(states, targets, math.radians(120.0))
    behind = np.abs(bearings) > 120.0
    np.testing.assert_allclose(_wrapped(got[~behind] - towards[~behind]), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(_wrapped(got[behind] - towards[behind])), np.pi, atol=1e-12)
    assert np.all((got >= -np.pi) & (got < np.pi))
    # backing up along the goal heading: it is within 180 - 120 = 60 degrees of the robot's own
    assert np.all(np.abs(_wrapped(got[behind] - heading)) < math.radians(60.0))


@pytest.mark.parametrize(("angle", "goal"), [(80.0, "bearing"), (180.0, "bearing"), (135.0, "cell")])
def test_the_angle_is_one_behind_the_robot_with_goal_bearing(angle: float, goal: str) -> None:
    with pytest.raises(ValueError, match="reverse_beyond must be an angle in"):
        PlannerOptions(goal=goal, reverse_beyond=angle)


def test_the_goal_state_of_a_robot_with_its_target_behind_is_the_node_facing_away() -> None:
    """With the one-hot read-out s* is W_q of one node: the target's cell and the goal heading's bin."""
    trained = training.load_default("bicycle", "mujoco")
    options = dataclasses.replace(trained.controller.options, reverse_beyond=135.0, reverse_within=None)
    c = trained.with_options(options).controller
    plain = trained.with_options(dataclasses.replace(options, reverse_beyond=None)).controller
    d = c.discretiser
    states, targets = _poses(0.0, [170.0, 20.0])
    goals = np.asarray(c.goal_states(states, targets))
    at_target = np.column_stack([targets, np.radians([-10.0, 20.0]), np.zeros((2, 3))])  # away from the 1st, towards the 2nd
    np.testing.assert_allclose(goals, np.asarray(c.latent_states(at_target)))
    facing = at_target.copy()
    facing[0, 2] = math.radians(170.0)
    assert d.nodes(at_target)[0] != d.nodes(facing)[0]  # not goal 'bearing''s node
    np.testing.assert_allclose(np.asarray(plain.goal_states(states, targets))[0],
                               np.asarray(c.latent_states(facing))[0])


def test_with_a_distance_only_the_targets_behind_within_it_get_the_heading_away() -> None:
    states, targets = _poses(0.0, [170.0, 170.0, 10.0])
    targets[1] *= 2.0  # 4 m off, the others 2 m
    towards = np.arctan2(targets[:, 1], targets[:, 0])
    got = goal_headings(states, targets, math.radians(135.0), reverse_within=2.5)
    np.testing.assert_allclose(np.abs(_wrapped(got - towards)), [np.pi, 0.0, 0.0], atol=1e-12)


@pytest.mark.parametrize(("within", "beyond"), [(0.0, 135.0), (2.0, None)])
def test_the_distance_is_positive_and_needs_the_angle(within: float, beyond: float | None) -> None:
    with pytest.raises(ValueError, match="reverse_within must be > 0 m with reverse_beyond"):
        PlannerOptions(goal="bearing", reverse_beyond=beyond, reverse_within=within)


def _hops_to_goal_cell(trained: training.Trained, pose: list[float], target: list[float]) -> tuple[int, float]:
    """A lone MuJoCo bicycle's node changes until it enters its target's cell (at most 150 periods), and the
    shortest path's on the graph its training data revealed: what ``nlswarm evaluate``'s path-length ratio counts."""
    from cml.reference import shortest_path_lengths
    from nlswarm_mj.sim.env import parallel_env

    c = trained.controller
    env = parallel_env(**trained.config.env_kwargs(), n_agents=1, gating=False, max_cycles=150)
    try:
        obs, _ = env.reset(seed=0, options={"poses": np.array([pose])})
        goal = np.array([target])
        env.set_targets(goal)
        c.reset()
        states = np.stack(list(obs.values())).astype(np.float64)
        node, goals = c.discretiser.nodes(states), c.goal_nodes(goal)
        start, hops = node.copy(), 0
        for _ in range(150):
            if np.isin(node, goals).any():
                break
            obs, *_ = env.step(dict(zip(env.possible_agents, c.act(states, goal).tolist())))
            states = np.stack(list(obs.values())).astype(np.float64)
            new = c.discretiser.nodes(states)
            hops, node = hops + int(new[0] != node[0]), new
        assert np.isin(node, goals).any(), "never entered its goal cell"
    finally:
        env.close()
    return hops, float(shortest_path_lengths(trained.graph, start)[0, goals[0]].min())


@pytest.mark.parametrize(("bearing_deg", "distance"), [(175.0, 0.8), (-165.0, 1.2)])
def test_a_mujoco_bicycle_backs_into_a_goal_cell_just_behind_it_instead_of_turning_round(bearing_deg: float,
                                                                                         distance: float) -> None:
    """The shipped controller. Goal 'bearing' made it turn round on a 0.6 m steering circle: about 20 node changes
    for a shortest path of 2-3 backward hops (dev seeds 78-79: the robots with their target behind within 2.5 m
    averaged a ratio of 4.6); with the heading away it backs straight in."""
    shipped = training.load_default("bicycle", "mujoco")
    facing = dataclasses.replace(shipped.controller.options, reverse_beyond=None, reverse_within=None)
    heading, b = 0.3, 0.3 + math.radians(bearing_deg)
    pose = [0.1, 0.2, heading]
    target = [0.1 + distance * math.cos(b), 0.2 + distance * math.sin(b)]
    turned, shortest = _hops_to_goal_cell(shipped.with_options(facing), pose, target)
    backed, same = _hops_to_goal_cell(shipped, pose, target)
    assert same == shortest <= 3
    assert turned >= 4 * shortest  # the U-turn
    assert backed <= shortest + 1
