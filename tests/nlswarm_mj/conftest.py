"""Fixtures shared by the control and app tests of the hierarchical controller.

``grid_hierarchy`` is a hierarchical CML of a 20 m holonomic arena (0.5 m cells, regions of 5 × 5
cells) whose two maps are learned, with the paper's rules, from random walks on the arena's cell
grid (``cml.graphs.grid_world``: the holonomic robot's moves up, down, left, right): quick to
train, and the same kind of transitions a kinematic exploration yields in an open arena.
"""

from __future__ import annotations

from dataclasses import replace

import pytest

from cml.graphs import GraphWorld, grid_world
from cml.hierarchical import HierarchicalCML, RegionLattice, train_coarse, transition_buffer
from cml.reference import graph_from_transitions
from cml.train import TrainConfig, graph_evaluator, random_walks, train

ARENA = 20.0
SIDE = 40


@pytest.fixture(scope="session")
def grid_hierarchy() -> HierarchicalCML:
    lattice = RegionLattice(side=SIDE, per_cell=1, block=5)
    nodes, actions, next_nodes = random_walks(grid_world(SIDE, SIDE), 200, 100, seed=0)
    config = TrainConfig(batch_size=128, n_minibatches=600, eval_every=600, dim=128, lr_q=0.3, lr_v=0.3, seed=0)
    coarse, edges, _ = train_coarse(lattice, nodes, next_nodes, replace(config, n_minibatches=300, eval_every=300))
    start, end, kept = lattice.window_transitions(nodes, next_nodes, seed=0)
    fine = config.new_model(lattice.n_window_nodes, 4)
    window = GraphWorld(graph_from_transitions(start, actions[kept], end, lattice.n_window_nodes, 4))
    train(fine, transition_buffer(start, actions[kept], end, 0), graph_evaluator(window, 32, 40, seed=1), config,
          progress=False)
    return HierarchicalCML(lattice, coarse, fine, edges)
