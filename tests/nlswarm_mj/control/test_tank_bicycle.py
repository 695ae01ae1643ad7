"""Tank and bicycle robots reach their targets with the shipped CML controllers, and the
planner mechanisms that made them work behave as documented."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from cml import CognitiveMapLearner, Planner
from cml.population import PopulationCML
from nlswarm_mj.app import training
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.control.factored_observation import factored_features
from nlswarm_mj.control.node_hold import ALIGN_TOLERANCE, NodeHold


@pytest.mark.slow
def test_shipped_kinematic_tank_controller_reaches_targets_on_short_paths() -> None:
    trained = training.load_default("tank", "kinematic")
    result = trained.evaluate(episodes=2, seed=11, n_agents=5, max_steps=400)
    assert result.success_rate >= 0.8  # 100 pairs with `nlswarm evaluate`: 100 %
    assert result.path_length_ratio is not None and result.path_length_ratio < 1.6  # 100 pairs: 1.22


@pytest.mark.slow
def test_shipped_kinematic_bicycle_controller_reaches_targets() -> None:
    trained = training.load_default("bicycle", "kinematic")
    result = trained.evaluate(episodes=2, seed=11, n_agents=5, max_steps=400)
    assert result.success_rate >= 0.8  # 100 pairs with `nlswarm evaluate`: 99 %
    assert result.path_length_ratio is not None and result.path_length_ratio < 3.0  # 100 pairs: 1.56


@pytest.mark.slow
def test_shipped_tank_controller_drives_mujoco_tanks_to_their_targets() -> None:
    trained = training.load_default("tank", "mujoco")
    result = trained.evaluate(episodes=1, seed=5, n_agents=5, max_steps=400)
    assert result.success_rate >= 0.8  # 100 pairs with `nlswarm evaluate`: 100 %
    assert result.path_length_ratio is not None and result.path_length_ratio < 1.8  # 100 pairs: 1.34


def test_goal_set_scores_the_nearest_member_not_the_mean() -> None:
    # a 1-D chain 0..4 with actions +1 / -1; the goal set {0, 4} has its mean at node 2
    model = CognitiveMapLearner(5, 2, dim=2, seed=0, normalise_actions=False)
    model.W_q = torch.tensor([[0.0, 1.0, 2.0, 3.0, 4.0], [0.0, 0.0, 0.0, 0.0, 0.0]])
    model.W_v = torch.tensor([[1.0, -1.0], [0.0, 0.0]])
    planner = Planner(model, lookahead=1)
    goal_set = model.W_q[:, [0, 4]].T[None]  # (1, 2, dim)
    assert planner.act([3], goal_set).tolist() == [0]  # towards 4, the nearer member
    assert planner.act([1], goal_set).tolist() == [1]  # towards 0
    mean_goal = model.W_q[:, [0, 4]].mean(dim=1)[None]
    assert planner.act([3], mean_goal).tolist() == [1]  # the mean pulls it back to node 2
    with pytest.raises(ValueError, match="goal sets must have shape"):
        planner.act([3], torch.zeros(1, 2, 3))


def test_population_cml_learns_one_vector_per_factor_and_plans_as_a_plain_cml() -> None:
    disc = Discretiser("tank", 4.0, 1.0, n_headings=4)
    features = factored_features(disc)
    assert features.shape == (4 + 4 + 4, disc.n_nodes) and (features.sum(axis=0) == 3).all()
    # transitions: "east" in heading 0 moves one column, everywhere
    nodes = np.array([disc.node([x - 1.5, y - 1.5, 0.0]) for x in range(3) for y in range(4)])
    nexts = np.array([disc.node([x - 0.5, y - 1.5, 0.0]) for x in range(3) for y in range(4)])
    model = PopulationCML(features, 1, dim=64, lr_q=0.3, lr_v=0.3, seed=0)
    errors = [model.update(nodes, np.zeros(len(nodes), dtype=np.int64), nexts) for _ in range(300)]
    assert errors[-1] < 0.05 * errors[0]
    plain = CognitiveMapLearner(disc.n_nodes, 1, dim=64, seed=1)
    plain.load_state_dict(model.state_dict())  # what a checkpoint stores: W_q = W_f F and W_v
    predicted = plain.predict(nodes, np.zeros(len(nodes), dtype=np.int64))
    assert torch.allclose(predicted, plain.embed(nexts), atol=0.1 * float(predicted.norm(dim=1).mean()))


def test_node_hold_keeps_an_action_until_the_node_changes_and_aligns_turns() -> None:
    hold = NodeHold(n_headings=8, rotations=(2, 3), align=True)
    targets = np.array([[1.0, 1.0]])
    first = hold.due(np.array([7]), np.array([[0.0, 0.0, 0.0]]), targets, None)
    assert first.tolist() == [True]
    hold.record(np.array([0]), np.array([7]), np.array([2]), targets)  # start turning left
    assert hold.due(np.array([7]), np.array([[0.0, 0.0, 0.2]]), targets, None).tolist() == [False]
    # the turn entered the next bin at its edge (0.45 rad, centre 0.785): keep turning
    hold.record(np.array([], dtype=np.int64), np.array([], dtype=np.int64), np.array([], dtype=np.int64), targets[:0])
    assert hold.due(np.array([8]), np.array([[0.0, 0.0, 0.45]]), targets, None).tolist() == [False]
    hold.record(np.array([], dtype=np.int64), np.array([], dtype=np.int64), np.array([], dtype=np.int64), targets[:0])
    centre = np.pi / 4 - 0.5 * ALIGN_TOLERANCE
    assert hold.due(np.array([8]), np.array([[0.0, 0.0, centre]]), targets, None).tolist() == [True]
    # a mask that forbids the held action forces a decision
    masked = np.array([[1, 1, 0, 1, 1]])
    assert hold.due(np.array([8]), np.array([[0.0, 0.0, 0.5]]), targets, masked).tolist() == [True]


def test_node_hold_ignores_a_target_that_jiggles_and_redecides_when_it_moves() -> None:
    # formation targets follow their object robot, which the physics moves by millimetres
    hold = NodeHold(n_headings=4)
    state = np.array([[0.0, 0.0, 0.0]])
    hold.due(np.array([3]), state, np.array([[2.0, 2.0]]), None)
    hold.record(np.array([0]), np.array([3]), np.array([0]), np.array([[2.0, 2.0]]))
    moved = state + [[0.05, 0.0, 0.0]]  # driving on within the node
    assert hold.due(np.array([3]), moved, np.array([[2.003, 1.998]]), None).tolist() == [False]
    assert hold.due(np.array([3]), moved + [[0.05, 0, 0]], np.array([[2.3, 2.0]]), None).tolist() == [True]


def test_aligned_exploration_records_clean_drives_and_turns() -> None:
    from nlswarm_mj.control.action_coding import ActionCoding
    from nlswarm_mj.sim.env import parallel_env
    from nlswarm_mj.app.exploration import explore

    disc = Discretiser("tank", 4.0, 0.5, n_headings=4)
    env = parallel_env(agent_types="tank", backend="kinematic", arena_size=4.0, n_agents=4, gating=False)
    data = explore(env, ActionCoding("heading", disc), 600, seed=3, align=True)
    env.close()
    assert len(data) == 600 and (data.nodes != data.next_nodes).all()
    heading = lambda nodes: nodes % disc.n_headings  # noqa: E731
    cell = lambda nodes: nodes // disc.n_headings  # noqa: E731
    drive = data.actions <= 1  # forward, backward: started from a bin centre, they keep the heading bin
    assert (heading(data.nodes[drive]) == heading(data.next_nodes[drive])).all()
    turn = ~drive  # turns in place keep the cell, unless a neighbour pushed the robot meanwhile
    assert (cell(data.nodes[turn]) == cell(data.next_nodes[turn])).mean() > 0.95


def test_a_robot_entering_its_goal_cell_coasts_while_it_closes_in() -> None:
    hold = NodeHold(n_headings=4)
    targets = np.array([[0.3, 0.0]])
    hold.due(np.array([1]), np.array([[-0.5, 0.0, 0.0]]), targets, None)
    hold.record(np.array([0]), np.array([1]), np.array([0]), targets)
    arrived = np.array([True])
    hold.due(np.array([2]), np.array([[0.0, 0.0, 0.0]]), targets, None)
    assert hold.coasting(np.array([[0.0, 0.0, 0.0]]), targets, arrived).tolist() == [True]  # 0.5 -> 0.3 m
    assert hold.coasting(np.array([[0.2, 0.0, 0.0]]), targets, arrived).tolist() == [True]  # 0.3 -> 0.1 m
    assert hold.coasting(np.array([[0.4, 0.0, 0.0]]), targets, arrived).tolist() == [False]  # passed it


@pytest.mark.parametrize("commit", [False, True])
def test_a_committed_tank_drives_each_axis_once_instead_of_zig_zagging(commit) -> None:
    # Euclidean latent distance favours the axis with the larger offset, so without ``commit`` a
    # tank turns whenever that changes; committed, it drives on while the drive still closes in.
    from dataclasses import replace

    from nlswarm_mj.sim.env import parallel_env
    from nlswarm_mj.app.evaluation import stack_masks

    trained = training.load_default("tank", "kinematic")
    controller = trained.with_options(replace(trained.controller.options, commit=commit)).controller
    env = parallel_env(agent_types="tank", n_agents=1, backend="kinematic", gating=False, max_cycles=400)
    turns = []
    for start, target in (((-3.75, -3.75, 0.0), (1.25, 3.25)), ((-2.75, 3.75, 0.0), (3.25, -1.25))):
        obs, infos = env.reset(seed=0, options={"poses": np.array([start])})
        env.set_targets(np.array([target]))
        controller.reset()
        state, count, previous = np.stack(list(obs.values())), 0, None
        for _ in range(400):
            action = int(controller.act(state, np.array([target]), stack_masks(infos, env.possible_agents))[0])
            count += action in (2, 3) and previous not in (2, 3)  # a new turn manoeuvre
            previous = action
            obs, _, _, _, infos = env.step({env.possible_agents[0]: action})
            state = np.stack(list(obs.values()))
            if action == 4:  # stop: arrived
                break
        assert np.hypot(*(state[0, :2] - target)) <= 0.5
        turns.append(count)
    env.close()
    if commit:
        assert max(turns) <= 2  # face the first axis (if needed), turn once onto the second
    else:
        assert min(turns) >= 4  # the zig-zag that commit removes (5 and 8 turns measured)


def test_encoded_cml_learns_the_mean_step_of_each_action_and_keeps_its_encoding() -> None:
    from cml.encoded import EncodedCML
    from nlswarm_mj.control.pose_observation import pose_features

    disc = Discretiser("bicycle", 4.0, 0.5, n_headings=8)
    features = pose_features(disc, heading_weight=2.0)
    east = disc.node([0.25, 0.25, 0.0])
    assert features[:2, east].tolist() == [0.5, 0.5]  # the centre, in cells
    north_east = disc.node([0.25, 0.25, np.pi / 4])
    assert np.linalg.norm(features[2:, east] - features[2:, north_east]) == pytest.approx(2.0)
    model = EncodedCML(features, 2, dim=32, lr_v=0.3, seed=0)
    encoding = model.W_q.clone()
    # action 0 from east: 3 times one cell east, once one cell north-east (noise); action 1 unseen
    start = np.full(4, east)
    ends = np.array([disc.node([0.75, 0.25, 0.0])] * 3 + [disc.node([0.75, 0.75, 0.0])])
    for _ in range(200):
        model.update(start, np.zeros(4, dtype=np.int64), ends)
    assert torch.equal(model.W_q, encoding)  # eq. 4 is not applied
    mean_step = (model.W_q[:, ends] - model.W_q[:, start]).mean(dim=1)
    torch.testing.assert_close(model.W_v[:, 0], mean_step, atol=1e-4, rtol=1e-4)
    assert float(model.W_v[:, 1].norm()) == 0.0  # never seen: predicted to do nothing
    # the encoding is an isometry of the pose code: latent distances are distances in cells
    assert float((model.W_q[:, ends[0]] - model.W_q[:, east]).norm()) == pytest.approx(1.0, abs=1e-5)
    with pytest.raises(ValueError, match="heading_weight"):
        pose_features(disc, heading_weight=0.0)


def test_bearing_goal_faces_the_target_until_the_robot_is_in_its_cell() -> None:
    from nlswarm_mj.control.action_coding import ActionCoding
    from nlswarm_mj.control.controller import CMLController, PlannerOptions

    disc = Discretiser("bicycle", 4.0, 0.5, n_headings=8)
    model = CognitiveMapLearner(disc.n_nodes, 6 * 8, dim=16, seed=0)
    controller = CMLController(model, ActionCoding("heading", disc), PlannerOptions(goal="bearing"))
    states = np.array([[-1.25, -1.25, 0.0, 0.0], [1.1, 1.1, 3.0, 0.0]])
    targets = np.array([[-1.25, 1.25], [1.2, 1.2]])  # due north of robot 0; robot 1 is in its target's cell
    goals = controller.goal_states(states, targets)
    facing_north = model.embed(disc.nodes([[-1.25, 1.25, np.pi / 2]]))[0]
    own_heading = model.embed(disc.nodes([[1.2, 1.2, 3.0]]))[0]
    torch.testing.assert_close(goals[0], facing_north)
    torch.testing.assert_close(goals[1], own_heading)
