"""Planner options: plain = the paper's CML; lookahead helps a heading-conditioned lattice; loops are broken."""

import numpy as np
import pytest

from cml.graphs import HeadingLattice, rollout
from cml.model import CognitiveMapLearner
from cml.planner import Planner, action_successors
from cml.reference import ShortestPathPolicy
from cml.replay import ReplayBuffer
from cml.train import TrainConfig, random_walks, train


def test_plain_planner_is_exactly_the_papers_act():
    model = CognitiveMapLearner(40, 6, dim=32, seed=0)
    rng = np.random.default_rng(1)
    nodes, goals = rng.integers(40, size=(2, 300))
    mask = (rng.random((300, 6)) < 0.6).astype(np.int8)
    mask[np.arange(300), rng.integers(6, size=300)] = 1
    assert np.array_equal(Planner(model).act(nodes, goals, mask), model.act(nodes, goals, mask))


def test_lookahead_never_picks_a_masked_first_action():
    model = CognitiveMapLearner(40, 6, dim=32, seed=0)
    rng = np.random.default_rng(2)
    nodes, goals = rng.integers(40, size=(2, 300))
    mask = np.zeros((300, 6), dtype=np.int8)
    mask[np.arange(300), rng.integers(6, size=300)] = 1  # exactly one permitted action each
    chosen = Planner(model, lookahead=3).act(nodes, goals, mask)
    assert mask[np.arange(300), chosen].all()


def test_revisit_memory_rules_out_the_action_already_taken_at_a_node_until_the_goal_changes():
    model = CognitiveMapLearner(10, 4, dim=16, seed=0)
    planner = Planner(model, revisit_memory=4)
    first = planner.act([3], [7])
    second = planner.act([3], [7])  # back at node 3 with the same goal: a different action
    assert second[0] != first[0]
    third = planner.act([3], [8])  # new goal: memory cleared, the greedy choice again
    assert third[0] == model.act([3], [8])[0]
    planner.act([3], [8])
    planner.reset()
    assert planner.act([3], [8])[0] == third[0]
    with pytest.raises(ValueError, match="lookahead must be >= 1"):
        Planner(model, lookahead=0)


def test_revisit_memory_follows_agent_ids_when_only_some_agents_are_asked():
    model = CognitiveMapLearner(10, 4, dim=16, seed=0)
    planner = Planner(model, revisit_memory=4)
    first = planner.act([3, 5], [7, 1], agents=[0, 1])
    again = planner.act([3], [7], agents=[0])  # agent 0 alone: its own memory, a new action
    assert again[0] != first[0]
    fresh = planner.act([3], [7], agents=[2])  # agent 2 never was at node 3
    assert fresh[0] == first[0]
    planner.reset([0])
    assert planner.act([3], [7], agents=[0])[0] == first[0]
    with pytest.raises(ValueError, match="distinct ids"):
        planner.act([3, 4], [7, 7], agents=[1, 1])


def test_action_successors_recovers_the_heading_structure_of_the_codes():
    lattice = HeadingLattice(4, 4, 4)
    data = random_walks(lattice.world, 100, 30, seed=0)
    follows = action_successors(*data, lattice.world.n_actions)
    heading_of = np.arange(16) // 4
    move_of = np.arange(16) % 4
    heading_after = (heading_of + np.select([move_of == 2, move_of == 3], [1, -1], 0)) % 4
    expected = heading_after[:, None] == heading_of[None, :]
    assert not (follows & ~expected).any()  # never an impossible sequence
    assert follows.sum() >= 0.9 * expected.sum()  # nearly all possible ones seen


def test_action_successors_with_a_threshold_ignore_rare_outcomes():
    # action 0 leads to node 1 (where only action 1 is used) 19 times and once to node 2 (action 2)
    nodes = np.array([0] * 20 + [1, 2])
    actions = np.array([0] * 20 + [1, 2])
    next_nodes = np.array([1] * 19 + [2] + [0, 0])
    every = action_successors(nodes, actions, next_nodes, 3)
    assert every[0].tolist() == [False, True, True]
    assert action_successors(nodes, actions, next_nodes, 3, min_fraction=0.1)[0].tolist() == [False, True, False]
    with pytest.raises(ValueError, match="min_fraction"):
        action_successors(nodes, actions, next_nodes, 3, min_fraction=1.0)


@pytest.fixture(scope="module")
def lattice_run():
    lattice = HeadingLattice(6, 6, 4, heading_conditioned=True)
    world = lattice.world
    data = random_walks(world, 200, 31, seed=0)
    buffer = ReplayBuffer(10_000, seed=0)
    buffer.add(*data)
    n = 10 * len(buffer) // 32
    config = TrainConfig(batch_size=32, n_minibatches=n, eval_every=n, patience=0, seed=0)
    model = config.new_model(world.n_states, world.n_actions)
    train(model, buffer, lambda m: {"mean_final_distance": 0.0}, config, progress=False)
    rng = np.random.default_rng(3)
    starts, cells = rng.integers(world.n_states, size=400), rng.integers(36, size=400)
    goals = lattice.cell_nodes(cells)
    keep = ~(goals == starts[:, None]).any(axis=1)
    return lattice, model, action_successors(*data, world.n_actions), starts[keep], goals[keep]


def success_rate(lattice_run, lookahead: int) -> float:
    lattice, model, successors, starts, goals = lattice_run
    planner = Planner(model, lookahead=lookahead, successors=successors)
    act = lambda n, g, m: planner.act(n, model.goal_embedding(g), m)
    result = rollout(lattice.world, act, starts, goals, max_steps=100)
    shortest = ShortestPathPolicy(lattice.world.table).distances(starts, goals)
    ok = result.reached
    assert result.steps[ok].sum() / shortest[ok].sum() <= 1.35
    return float(ok.mean())


@pytest.mark.slow
def test_two_step_lookahead_beats_greedy_on_a_heading_lattice(lattice_run):
    # Measured (6x6x4 lattice, 200 walks of 31 steps, 10 epochs, seed 0): greedy 0.964, k=2 0.997.
    # The same starts and goals both ways: lookahead must win by more than a couple of pairs.
    greedy, lookahead = success_rate(lattice_run, 1), success_rate(lattice_run, 2)
    assert lookahead >= greedy + 0.02, (greedy, lookahead)
    assert lookahead >= 0.98


def test_lookahead_scores_equal_brute_force_latent_rollouts():
    model = CognitiveMapLearner(30, 5, dim=24, seed=5, normalise_actions=False)
    rng = np.random.default_rng(4)
    nodes, goals = rng.integers(30, size=(2, 50))
    chosen = Planner(model, lookahead=2).act(nodes, goals)
    s, goal = model.embed(nodes).numpy(), model.embed(goals).numpy()
    v = model.W_v.numpy().T  # (n_actions, dim)
    for b in range(50):
        best = [
            max(
                max(
                    -np.sum((goal[b] - s[b] - v[a1]) ** 2),
                    -np.sum((goal[b] - s[b] - v[a1] - v[a2]) ** 2),
                )
                for a2 in range(5)
            )
            for a1 in range(5)
        ]
        assert chosen[b] == int(np.argmax(best))
