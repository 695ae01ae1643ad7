"""The batched-env bench refuses clearly (exit 2) without VMAS or MPE, and its table divides by the best VMAS row."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

SPEC = importlib.util.spec_from_file_location(
    "bench_batched_env", Path(__file__).parents[2] / "bench" / "bench_batched_env.py"
)
bench = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(bench)


def test_without_vmas_or_mpe2_it_says_so_and_exits_2(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "vmas", None)  # importing it now raises ImportError
    monkeypatch.setitem(sys.modules, "mpe2", None)
    code = bench.main(["--json", str(tmp_path / "r.json"), "--md", str(tmp_path / "r.md")])
    assert code == bench.EXIT_MISSING == 2
    assert "missing vmas, mpe2: install the bench extra" in capsys.readouterr().err
    assert not (tmp_path / "r.json").exists()


def test_the_table_gives_each_row_as_a_multiple_of_the_fastest_vmas_row():
    rows = [
        {"name": "nlswarm batched, B=1024", "simulator": "nlswarm batched", "envs": 1024, "agent_steps_per_s": 500_000.0},
        {"name": "VMAS a", "simulator": "VMAS navigation", "envs": 1024, "agent_steps_per_s": 20_000.0},
        {"name": "VMAS b", "simulator": "VMAS navigation", "envs": 1024, "agent_steps_per_s": 25_000.0},
    ]
    lines = bench._table(rows, "cpu").splitlines()
    assert lines[2] == "| nlswarm batched, B=1024 | 1024 | 500,000 | 20.00 |"
    assert lines[3].endswith("| 0.80 |") and lines[4].endswith("| 1.00 |")
