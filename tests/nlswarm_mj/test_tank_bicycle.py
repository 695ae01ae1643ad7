"""Tank and bicycle robots reach their targets with the shipped CML controllers (issue 6), and the
planner mechanisms that made them work behave as documented."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from cml import CognitiveMapLearner, Planner
from cml.population import PopulationCML
from nlswarm_mj import training
from nlswarm_mj.discretise import Discretiser
from nlswarm_mj.factored_observation import factored_features
from nlswarm_mj.node_hold import ALIGN_TOLERANCE, NodeHold


def test_shipped_kinematic_tank_controller_reaches_targets_on_short_paths() -> None:
    trained = training.load_default("tank", "kinematic")
    result = trained.evaluate(episodes=2, seed=11, n_agents=5, max_steps=400)
    assert result.success_rate >= 0.8  # 100 pairs with `nlswarm evaluate`: 100 %
    assert result.path_length_ratio is not None and result.path_length_ratio < 1.6  # 100 pairs: 1.22


def test_shipped_kinematic_bicycle_controller_gets_some_robots_to_their_targets() -> None:
    # a regression guard, not the target: the bicycle CML reaches ~30 % (bench/results/issue6.md)
    trained = training.load_default("bicycle", "kinematic")
    result = trained.evaluate(episodes=2, seed=11, n_agents=5, max_steps=400)
    assert result.success_rate >= 0.2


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


def test_aligned_exploration_records_clean_drives_and_turns() -> None:
    from nlswarm_mj.action_coding import ActionCoding
    from nlswarm_mj.env import parallel_env
    from nlswarm_mj.exploration import explore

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

    from nlswarm_mj.env import parallel_env
    from nlswarm_mj.evaluation import _masks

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
            action = int(controller.act(state, np.array([target]), _masks(infos, env.possible_agents))[0])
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
