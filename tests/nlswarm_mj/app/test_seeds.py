"""Figures over several seeds: seeds are read as typed, the intervals are the textbook ones, and
evaluate/compare report each seed, the pooled figure, the worst seed and the 95 % interval,
consistent with running each seed alone."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from nlswarm_mj.app import cli, training
from nlswarm_mj.app.compare import CompareConfig, compare, episode_plan, markdown_table
from nlswarm_mj.app.evaluation import evaluate_seeds
from nlswarm_mj.app.seeds import bootstrap_mean, parse_seeds, t_interval, wilson


def test_seeds_are_numbers_and_ranges_and_a_mistake_is_refused() -> None:
    assert parse_seeds(["0", "1", "2"]) == (0, 1, 2)
    assert parse_seeds(["100-104"]) == (100, 101, 102, 103, 104)
    assert parse_seeds(["0,5-6", 9]) == (0, 5, 6, 9)
    for bad, why in ((["4-2"], "runs backwards"), (["x"], "not a whole number"), (["-3"], "not a whole number"),
                     (["1", "0-2"], "given twice"), ([], "no seeds")):  # fmt: skip
        with pytest.raises(ValueError, match=why):
            parse_seeds(bad)


def test_the_intervals_are_wilson_t_and_a_reproducible_bootstrap() -> None:
    assert wilson(0, 10) == (0.0, pytest.approx(0.2775, abs=1e-4))  # Wilson's 0/10
    lo, hi = wilson(95, 100)
    assert lo == pytest.approx(0.8882, abs=1e-4) and hi == pytest.approx(0.9785, abs=1e-4)
    assert wilson(10, 10)[1] == 1.0 and wilson(3, 0) is None
    lo, hi = t_interval([1.0, 2.0, 3.0])  # mean 2, sd 1, t(0.975, 2) = 4.303
    assert (lo, hi) == (pytest.approx(2 - 4.303 / np.sqrt(3), abs=1e-3), pytest.approx(2 + 4.303 / np.sqrt(3), abs=1e-3))
    assert t_interval([1.0]) is None
    groups = [[1.0, 1.2], [1.5], [0.9, 1.1, 1.3]]
    assert bootstrap_mean(groups) == bootstrap_mean(groups)  # fixed rng seed
    lo, hi = bootstrap_mean(groups)
    assert lo <= np.mean(sum(groups, [])) <= hi and lo >= 0.9 and hi <= 1.5


def test_evaluate_over_seeds_pools_the_seeds_and_each_seed_is_its_own_run() -> None:
    trained = training.load_default("holonomic", "kinematic")

    def one(seed: int):
        return trained.evaluate(episodes=2, seed=seed, n_agents=4, max_steps=120)

    runs = evaluate_seeds(one, [100, 101])
    alone = one(101)
    assert runs.per_seed[1].as_dict() == alone.as_dict()
    pooled = runs.pooled
    assert pooled.robots == 16 and pooled.arrived == sum(r.arrived for r in runs.per_seed)
    assert pooled.success_rate == pytest.approx(pooled.arrived / 16)
    ratios = [v for r in runs.per_seed for e in r.samples["ratio"] for v in e]
    assert pooled.path_length_ratio == pytest.approx(np.mean(ratios))
    report = runs.as_dict()
    assert report["seeds"] == [100, 101] and [p["seed"] for p in report["per_seed"]] == [100, 101]
    lo, hi = report["ci95"]["success_rate"]
    assert lo <= pooled.success_rate <= hi
    worst = report["worst_seed"]["mean_final_distance"]
    assert worst["value"] == max(r.mean_final_distance for r in runs.per_seed)
    assert report["ci95"]["methods"]["path_length_ratio"].startswith("student t")


def test_evaluate_cli_seeds_range_matches_the_single_seed_runs(tmp_path: Path, capsys) -> None:
    flags = ["evaluate", "--agent-type", "holonomic", "--sim", "kinematic", "--episodes", "1", "--agents", "3",
             "--steps", "100"]  # fmt: skip
    assert cli.main([*flags, "--seeds", "100-101", "--json", str(tmp_path / "both.json")]) == 0
    printed = capsys.readouterr().out
    assert cli.main([*flags, "--seed", "101", "--json", str(tmp_path / "one.json")]) == 0
    both, one = (json.loads((tmp_path / f"{n}.json").read_text()) for n in ("both", "one"))
    assert both["per_seed"][1] == {"seed": 101, **{k: one[k] for k in one["pooled"]}}
    assert one["seed"] == 101 and one["seeds"] == [101] and one["ci95"]["methods"]["path_length_ratio"].startswith("percentile bootstrap")
    assert both["seed"] is None and both["success_rate"] == both["pooled"]["success_rate"]
    for row in ("100 ", "101 ", "pooled ", "95 % CI ", "worst seed "):
        assert f"\n  {row}" in printed
    assert cli.main([*flags, "--seeds", "3", "99-100"]) == 0  # seeds below 100 were seen while developing
    assert "note: seeds 3, 99 were used while developing (docs/seeds.md)" in capsys.readouterr().out
    with pytest.raises(SystemExit) as refused:
        cli.main([*flags, "--seed", "1", "--seeds", "2"])
    assert refused.value.code == cli.EXIT_USER_ERROR
    assert cli.main([*flags, "--seeds", "5-2"]) == cli.EXIT_USER_ERROR
    assert capsys.readouterr().err.strip().splitlines()[-1].endswith("seed range '5-2' runs backwards; write 2-5")


def test_compare_over_seeds_runs_every_command_from_each_seeds_poses() -> None:
    config = CompareConfig(sims=("kinematic",), seeds=(100, 101), episodes=2, n_agents=4, steps=80,
                           commands=("form a line at the top", "form a square in the center"))  # fmt: skip
    assert episode_plan(config) == [(100, 0), (100, 1), (101, 0), (101, 1)]
    assert episode_plan(CompareConfig(episodes=3)) == [(0, 0), (1, 1), (2, 2)]  # as before: seed e, one each
    (row,) = compare(config)
    assert row.seeds == [100, 101] and [p["episodes"] for p in row.per_seed] == [2, 2]
    assert row.pooled["arrived"] == sum(p["arrived"] for p in row.per_seed) == row.arrived
    assert row.pooled["reached"] == sum(p["reached"] for p in row.per_seed)
    lo, hi = row.ci95["success_rate"]
    assert lo <= row.success_rate <= hi
    table = markdown_table([row])
    assert "| holonomic | kinematic | 100" in table and "| holonomic | kinematic | 101" in table
