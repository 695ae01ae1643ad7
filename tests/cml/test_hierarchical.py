"""The hierarchical CML's lattice and coarse plan, on random walks over a grid of cells."""

from __future__ import annotations

import numpy as np
import pytest

from cml.hierarchical import DIRECTIONS, HierarchicalCML, RegionLattice, train_coarse
from cml.graphs import grid_world
from cml.train import TrainConfig, random_walks

def test_block_must_tile_the_arena() -> None:
    with pytest.raises(ValueError, match="blocks that do: \\[1, 2, 4, 5, 10, 20\\]"):
        RegionLattice(side=20, per_cell=1, block=3)


def test_region_crossings_and_window_placements_keep_the_moves() -> None:
    lattice = RegionLattice(side=20, per_cell=4, block=5)
    # cell (4, 2) -> (5, 2) crosses from region 0 east into region 1; (1, 1) -> (1, 2) stays in region 0
    nodes = np.array([(2 * 20 + 4) * 4 + 3, (1 * 20 + 1) * 4 + 1])
    next_nodes = np.array([(2 * 20 + 5) * 4 + 3, (2 * 20 + 1) * 4 + 2])
    regions, directions, next_regions = lattice.region_transitions(nodes, next_nodes)
    assert (regions.tolist(), directions.tolist(), next_regions.tolist()) == ([0], [0], [1])
    start, end, kept = lattice.window_transitions(np.repeat(nodes, 50), np.repeat(next_nodes, 50), seed=0)
    assert kept.all()
    width = lattice.width
    s_cell, e_cell = start // 4, end // 4
    step = np.stack([e_cell % width - s_cell % width, e_cell // width - s_cell // width], axis=1)
    assert step[:50].tolist() == [[1, 0]] * 50 and step[50:].tolist() == [[0, 1]] * 50
    assert (start % 4).tolist() == [3] * 50 + [1] * 50 and (end % 4).tolist() == [3] * 50 + [2] * 50
    assert len(set(s_cell[:50].tolist())) > 10  # placed all over the window, not in one spot


def test_the_coarse_plan_leads_every_region_to_its_goal_region() -> None:
    lattice = RegionLattice(side=30, per_cell=1, block=5)
    nodes, _, next_nodes = random_walks(grid_world(30, 30), 100, 100, seed=0)
    coarse, edges, log = train_coarse(lattice, nodes, next_nodes,
                                      TrainConfig(batch_size=64, n_minibatches=1000, eval_every=250, dim=128,
                                                  lr_q=0.3, lr_v=0.3, seed=0))
    assert log.eval_metrics[-1]["success_rate"] == 1.0
    hcml = HierarchicalCML(lattice, coarse, _untrained_window_map(lattice), edges)
    n = lattice.n_regions
    here, goal = np.repeat(np.arange(n), n), np.tile(np.arange(n), n)
    for _ in range(2 * lattice.regions_per_side):
        here = hcml.next_regions(here, goal)
    assert (here == goal).all()


def _untrained_window_map(lattice: RegionLattice):
    return TrainConfig(dim=128, seed=0).new_model(lattice.n_window_nodes, len(DIRECTIONS))
