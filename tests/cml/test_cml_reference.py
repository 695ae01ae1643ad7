"""Reference planners: the graph the data revealed, BFS distances, the shortest-path policy."""

import numpy as np

from cml.graphs import HeadingLattice, grid_world, random_graph_world
from cml.reference import ShortestPathPolicy, graph_from_transitions, shortest_path_lengths
from cml.train import random_walks


def test_graph_from_transitions_takes_the_majority_next_node():
    table = graph_from_transitions(
        [0, 0, 0, 1, 1], [1, 1, 1, 0, 0], [2, 3, 2, 0, 2], n_states=4, n_actions=2
    )
    assert table.tolist() == [[-1, 2], [0, -1], [-1, -1], [-1, -1]]  # tie 0/2 -> lower index


def test_random_walks_reveal_the_grid_and_bfs_equals_manhattan_distance():
    world = grid_world(5, 4)
    data = random_walks(world, 300, 40, seed=0)
    assert np.array_equal(
        graph_from_transitions(*data, world.n_states, world.n_actions), world.table
    )
    d = shortest_path_lengths(world.table)
    x, y = np.arange(20) % 5, np.arange(20) // 5
    assert np.array_equal(d, np.abs(x[:, None] - x[None]) + np.abs(y[:, None] - y[None]))


def test_shortest_path_policy_follows_bfs_to_goal_sets():
    lattice = HeadingLattice(5, 5, 4)
    policy = ShortestPathPolicy(lattice.world.table)
    starts = np.arange(lattice.world.n_states)
    goals = lattice.cell_nodes(np.full(len(starts), 12))
    d = policy.distances(starts, goals)
    nxt = lattice.world.step(starts, policy.act(starts, goals, lattice.world.mask(starts)))
    away = d > 0
    assert np.array_equal(policy.distances(nxt, goals)[away], d[away] - 1)
    all_pairs = shortest_path_lengths(lattice.world.table)
    assert np.array_equal(d, all_pairs[:, goals[0]].min(axis=1))


def test_random_graphs_are_connected_and_per_edge_coded():
    world = random_graph_world(32, 3.0, seed=5)
    assert np.isfinite(shortest_path_lengths(world.table)).all()
    assert ((world.table >= 0).sum(axis=0) == 1).all()  # each code is one edge at one node
    assert world.n_actions == 2 * 48
