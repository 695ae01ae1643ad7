"""The tank detour's latent distance of a cell, kept per (cell, goal) on an edge board, equals the one computed."""

from __future__ import annotations

import numpy as np

from cml.edge.model import EdgeCML
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.control.hold import Hold
from nlswarm_mj.control.latent_goal import LatentGoal
from nlswarm_mj.control.tank_detour import TankDetour


def _detour(model) -> TankDetour:
    d = Discretiser("tank", 10.0, 0.5, n_headings=4)
    return TankDetour(Hold(d, align=True), LatentGoal(model, d, "nearest", "cell"), None, None, None, 4)


def test_kept_cell_distances_equal_the_computed_ones_batch_by_batch() -> None:
    rng = np.random.default_rng(2)
    model = EdgeCML(rng.normal(0, 1, (16, 1600)).astype(np.float32), rng.normal(0, 1, (16, 16)).astype(np.float32))
    detour = _detour(model)
    assert detour._kept_distances is not None  # read-only numpy matrices: kept
    goal_pool = np.moveaxis(model.W_q[:, rng.integers(0, 1600, (6, 4))], 0, -1).copy()
    cell_pool = rng.integers(0, 5, 6)
    computed = []
    detour._nearest_distance = lambda cells, goals, run=detour._nearest_distance: computed.append(len(cells)) or run(
        cells, goals)
    for _ in range(50):
        pick = rng.integers(0, 6, rng.integers(1, 4))
        cells, goals = cell_pool[pick], goal_pool[pick]
        every = model.W_q[:, (cells[:, None] * 4 + np.arange(4)).reshape(-1)].T.reshape(len(cells), 4, 1, -1)
        want = np.sqrt(((every - goals[:, None]) ** 2).sum(axis=3)).min(axis=(1, 2))
        np.testing.assert_array_equal(detour._cell_distance(cells, goals), want)
    assert sum(computed) <= 6 + 3  # each (cell, goal) computed about once
    detour.reset()
    detour._cell_distance(cell_pool[:1], goal_pool[:1])
    assert computed[-1] == 1  # a new episode computes again


def test_writable_matrices_are_not_kept() -> None:
    """Matrices that may learn (the app's torch CML, here a writable array) are computed every time."""
    class Learning:
        W_q = np.ones((4, 1600), dtype=np.float32)
    assert _detour(Learning())._kept_distances is None
