"""The trained CML reaches its goals on small graphs with paths close to the shortest (BFS)."""

import pytest
import torch

from cml.graphs import grid_world, random_graph_world, rollout
from cml.planner import Planner
from cml.reference import RandomPolicy, ShortestPathPolicy
from cml.replay import ReplayBuffer
from cml.train import TrainConfig, random_pairs, random_walks, train


def trained(world, seed: int, batch_size: int = 32, epochs: int = 10):
    """The paper notebook's recipe: 200 random walks of 31 steps, 10 epochs."""
    buffer = ReplayBuffer(10_000, seed=seed)
    buffer.add(*random_walks(world, 200, 31, seed=seed))
    n = epochs * len(buffer) // batch_size
    config = TrainConfig(
        batch_size=batch_size, n_minibatches=n, eval_every=n, patience=0, seed=seed
    )
    model = config.new_model(world.n_states, world.n_actions)
    train(model, buffer, lambda m: {"mean_final_distance": 0.0}, config, progress=False)
    return model


def measure(world, act, n_pairs: int, seed: int, max_steps: int):
    starts, goals = random_pairs(world, n_pairs, seed=seed)
    result = rollout(world, act, starts, goals, max_steps)
    shortest = ShortestPathPolicy(world.table).distances(starts, goals)
    ok = result.reached
    return ok.mean(), result.steps[ok].sum() / shortest[ok].sum()


@pytest.fixture(scope="module")
def grid_model():
    world = grid_world(8, 8)
    return world, trained(world, seed=0)


@pytest.mark.slow
def test_cml_reaches_every_goal_on_an_8x8_grid_with_near_shortest_paths(grid_model):
    world, model = grid_model
    success, ratio = measure(
        world, lambda n, g, m: model.act(n, g[:, 0], m), 500, seed=1, max_steps=40
    )
    assert success == 1.0
    assert ratio <= 1.10


@pytest.mark.slow
def test_shortest_path_policy_scores_ratio_one_and_the_cml_beats_a_random_walk(grid_model):
    world, model = grid_model
    bfs = ShortestPathPolicy(world.table)
    success, ratio = measure(world, bfs.act, 200, seed=1, max_steps=40)
    assert success == 1.0 and ratio == 1.0
    # the same 200 pairs: the learned map must do far better than wandering (measured 1.0 vs 0.275)
    cml, _ = measure(world, lambda n, g, m: model.act(n, g[:, 0], m), 200, seed=1, max_steps=40)
    wander, _ = measure(world, RandomPolicy(seed=0).act, 200, seed=1, max_steps=40)
    assert cml >= wander + 0.5, (cml, wander)


@pytest.mark.slow
@pytest.mark.parametrize(("graph_seed", "revisit_memory"), [(0, 0), (2, 8)])
def test_cml_on_random_32_node_graphs_like_the_paper(graph_seed, revisit_memory):
    world = random_graph_world(32, 3.0, seed=graph_seed)
    model = trained(world, seed=graph_seed)
    planner = Planner(model, revisit_memory=revisit_memory)
    success, ratio = measure(
        world, lambda n, g, m: planner.act(n, g[:, 0], m), 500, seed=1, max_steps=60
    )
    assert success >= 0.98
    assert ratio <= 1.10


def test_training_with_the_same_seed_gives_identical_weights():
    world = grid_world(5, 5)
    a, b = trained(world, seed=3, epochs=1), trained(world, seed=3, epochs=1)
    assert torch.equal(a.W_q, b.W_q) and torch.equal(a.W_v, b.W_v)
    c = trained(world, seed=4, epochs=1)
    assert not torch.equal(a.W_q, c.W_q)
