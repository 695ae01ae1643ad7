"""Training, checkpoints and success of the hierarchical controller on the kinematic simulator."""

from __future__ import annotations

import numpy as np
import pytest

from cml.checkpoint import CheckpointError
from nlswarm_mj.app.hierarchical_training import (HierarchyConfig, TrainedHierarchical, learn_hierarchical,
                                                  load_controller, load_hierarchical, save_hierarchical)
from nlswarm_mj.app.training import LearnConfig, Trained, default_checkpoint
from nlswarm_mj.control.controller import PlannerOptions
from nlswarm_mj.control.hierarchical_controller import HierarchicalController

SHIPPED_HOLONOMIC = PlannerOptions(readout="interpolated", arrive_radius=0.25, unstick=10, detour=True)


def grid_trained(hcml) -> TrainedHierarchical:
    config = HierarchyConfig(learn=LearnConfig(arena_size=20.0, planner=SHIPPED_HOLONOMIC))
    controller = HierarchicalController(hcml, config.learn.discretiser(), "plain", SHIPPED_HOLONOMIC)
    graph = np.full((config.learn.discretiser().n_nodes, 4), -1, dtype=np.int64)
    return TrainedHierarchical(controller, config.learn, graph, hierarchy=config)


def test_a_checkpoint_round_trip_gives_identical_actions(grid_hierarchy, tmp_path) -> None:
    trained = grid_trained(grid_hierarchy)
    path = save_hierarchical(trained, tmp_path / "h.safetensors")
    loaded = load_hierarchical(path, arena_size=20.0)
    rng = np.random.default_rng(0)
    states = np.zeros((200, 4))
    states[:, :2] = rng.uniform(-9.8, 9.8, size=(200, 2))
    targets = rng.uniform(-9.5, 9.5, size=(200, 2))
    targets[::17] = np.nan  # no target: stop
    masks = np.ones((200, 5), dtype=np.int8)
    masks[::3, rng.integers(4)] = 0  # some moves gated
    for _ in range(3):  # memory of the pieces (unstick, detour) too
        a, b = trained.controller.act(states, targets, masks), loaded.controller.act(states, targets, masks)
        assert a.tolist() == b.tolist()
        states[:, :2] += 0.2 * np.sign(rng.standard_normal((200, 2)))
    assert loaded.hierarchy == trained.hierarchy and loaded.controller.options == SHIPPED_HOLONOMIC


def test_a_checkpoint_refuses_another_arena_and_another_kind(grid_hierarchy, tmp_path) -> None:
    path = save_hierarchical(grid_trained(grid_hierarchy), tmp_path / "h.safetensors")
    with pytest.raises(CheckpointError, match="trained for a 20 m arena, not 30 m"):
        load_hierarchical(path, arena_size=30.0)
    flat = default_checkpoint("holonomic", "kinematic")
    with pytest.raises(CheckpointError, match="not a hierarchical"):
        load_hierarchical(flat)
    with pytest.raises(CheckpointError, match="trained for a 10 m arena, not 30 m"):
        load_controller(flat, arena_size=30.0)


def test_load_controller_reads_either_kind(grid_hierarchy, tmp_path) -> None:
    path = save_hierarchical(grid_trained(grid_hierarchy), tmp_path / "h.safetensors")
    assert isinstance(load_controller(path, arena_size=20.0), TrainedHierarchical)
    flat = load_controller(default_checkpoint("holonomic", "kinematic"), arena_size=10.0)
    assert type(flat) is Trained and flat.config.arena_size == 10.0


def test_a_block_that_does_not_tile_the_arena_is_refused_before_exploring() -> None:
    with pytest.raises(ValueError, match="does not tile 40 cells"):
        learn_hierarchical(HierarchyConfig(learn=LearnConfig(arena_size=20.0), block=3), progress=False)


@pytest.mark.slow
def test_a_small_hierarchical_controller_reaches_its_targets_in_a_20m_arena() -> None:
    learn = LearnConfig(arena_size=20.0, seed=3, n_transitions=12000, n_minibatches=1000, eval_every=500,
                        eval_episodes=1, dim=256, planner=SHIPPED_HOLONOMIC)
    trained = learn_hierarchical(HierarchyConfig(learn=learn, coarse_minibatches=600, coarse_dim=128), progress=False)
    result = trained.evaluate(episodes=2, seed=11, max_steps=800)
    assert result.success_rate >= 0.95, result.as_dict()
    assert result.path_length_ratio is not None and result.path_length_ratio < 1.3
