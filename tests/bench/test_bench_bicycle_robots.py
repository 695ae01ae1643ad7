"""The per-robot bicycle bench records the very episodes ``nlswarm evaluate`` measures: the same
success rate and the same path-length ratio on the same seed, robot by robot pooled."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from nlswarm_mj.app import training

SPEC = importlib.util.spec_from_file_location("bench_bicycle_robots",
                                              Path(__file__).parents[2] / "bench" / "bench_bicycle_robots.py")
bench = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(bench)


def test_the_records_pool_to_evaluates_figures_on_the_same_seed() -> None:
    trained = training.load_default("bicycle", "kinematic")
    records = bench.robot_records(trained, seed=7, episodes=1)
    result = trained.evaluate(episodes=1, seed=7, n_agents=bench.N_AGENTS, max_steps=bench.MAX_STEPS)
    assert len(records) == result.robots == bench.N_AGENTS
    assert np.mean([r["success"] for r in records]) == result.success_rate
    ratios = [r["ratio"] for r in records if r["ratio"] is not None]
    assert result.path_length_ratio is not None and np.mean(ratios) == pytest.approx(result.path_length_ratio, rel=1e-12)
    assert [r["final_distance_m"] for r in records] == pytest.approx(result.samples["final_distance"][0], abs=1e-12)
    for r in records:  # the split hops are parts of the hops the ratio counts
        assert 0 <= r["cell_hops"] <= r["hops"] and 0 <= r["flicker_hops"] <= max(r["hops"] - 1, 0)


def test_the_hop_split_counts_cell_changes_and_returns() -> None:
    # 8 nodes per cell: 0 -> 1 (heading) -> 0 (back: flicker) -> 9 (next cell) -> 1 (back to cell 0)
    assert bench.hop_split([0, 1, 0, 9, 1], 8, [bench.BACKWARD, 0, bench.BACKWARD]) == {
        "cell_hops": 2, "flicker_hops": 1, "reverse_periods": 2}
