"""The formation bench counts what it says: reached k/n with its Wilson interval, placed per robot
type over every command's formation robots, the median time of the reached episodes, and the
missed robots by diagnosis; a real kinematic episode is recorded with its misses."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

SPEC = importlib.util.spec_from_file_location("bench_formations", Path(__file__).parents[2] / "bench" / "bench_formations.py")
bench = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(bench)


def _record(reached: bool, time: float | None, tank_placed: int, missed: list[str]) -> dict:
    return {"sim": "kinematic", "swarm": "mixed", "command": "c", "seed": 100, "reached": reached,
            "time_to_formation_s": time, "collisions": 2, "placed": {"holonomic": 4, "tank": tank_placed, "bicycle": 3},
            "targets": {"holonomic": 4, "tank": 3, "bicycle": 3},
            "missed": [{"agent": 1, "type": "tank", "distance_m": 1.0, "reason": r, "detail": ""} for r in missed]}


def test_the_summary_counts_reached_placed_time_and_reasons() -> None:
    episodes = [_record(True, 10.0, 3, []), _record(True, 20.0, 3, []), _record(False, None, 1, ["gated", "stuck"]),
                _record(True, 40.0, 3, [])]  # fmt: skip
    row = bench.summarise(episodes)
    assert (row["reached"], row["episodes"]) == (3, 4)
    lo, hi = row["reached_ci95"]
    assert lo == pytest.approx(0.3006, abs=1e-3) and hi == pytest.approx(0.9544, abs=1e-3)  # Wilson 3/4
    assert row["placed"]["tank"]["placed"] == 10 and row["placed"]["tank"]["targets"] == 12
    assert row["placed"]["holonomic"]["rate"] == 1.0
    assert row["median_time_to_formation_s"] == 20.0 and row["collisions_per_episode"] == 2.0
    assert row["missed"] == {"not stopped": 0, "timed out": 0, "gated": 1, "stuck": 1, "orbiting": 0}
    assert row["missed_by_type"]["tank"]["gated"] == 1 and sum(row["missed_by_type"]["bicycle"].values()) == 0


def test_an_episode_is_run_as_nlswarm_run_and_its_misses_kept() -> None:
    record = bench.episode_record("kinematic", "tank", "form a square in the top left corner", 100)
    assert sum(record["targets"].values()) == 10 and record["targets"]["tank"] == 10
    missed = 10 - record["placed"]["tank"]
    assert record["reached"] == (not record["missed"])
    assert len([m for m in record["missed"] if m["distance_m"] > 0.5]) == missed
