"""The JSON of ``nlswarm evaluate`` and ``nlswarm run`` records the planner options that planned."""

from __future__ import annotations

import json
from dataclasses import asdict, replace
from pathlib import Path

from nlswarm_mj.app import cli, training
from nlswarm_mj.control.controller import PlannerOptions


def _evaluate(tmp_path: Path, *flags: str) -> dict:
    out = tmp_path / "eval.json"
    code = cli.main(["evaluate", "--agent-type", "tank", "--sim", "kinematic", "--episodes", "1", "--agents", "3",
                     "--steps", "15", "--json", str(out), *flags])  # fmt: skip
    assert code == 0
    return json.loads(out.read_text())["planner"]


def test_evaluate_records_the_checkpoints_planner_or_the_papers_with_the_flags_laid_over(tmp_path: Path) -> None:
    shipped = training.load_default("tank", "kinematic").controller.options
    assert _evaluate(tmp_path) == asdict(shipped)
    assert PlannerOptions(**_evaluate(tmp_path, "--paper-planner")) == PlannerOptions.paper()
    assert _evaluate(tmp_path, "--paper-planner", "--unstick", "4") == asdict(replace(PlannerOptions.paper(), unstick=4))


def test_run_records_each_agent_types_planner(tmp_path: Path) -> None:
    out = tmp_path / "run.json"
    code = cli.main(["run", "form a line at the top", "--agents", "6", "--agent-type", "mixed", "--sim", "kinematic",
                     "--steps", "10", "--no-video", "--no-plot", "--json", str(out)])  # fmt: skip
    assert code == cli.EXIT_NOT_REACHED  # 1 s is too short to form: the run says so, and still records
    planner = json.loads(out.read_text())["planner"]
    assert set(planner) == {"holonomic", "tank", "bicycle"}
    for kind, options in planner.items():
        assert PlannerOptions(**options) == training.load_default(kind, "kinematic").controller.options


def test_evaluate_lays_an_edge_margin_over_the_checkpoints_and_refuses_one_outside_half_a_bin(tmp_path: Path,
                                                                                             capsys) -> None:
    shipped = training.load_default("tank", "kinematic").controller.options
    assert _evaluate(tmp_path, "--edge-margin", "0.2") == asdict(replace(shipped, edge_margin=0.2))
    code = cli.main(["evaluate", "--agent-type", "tank", "--sim", "kinematic", "--episodes", "1", "--edge-margin", "0.7"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "edge_margin must be a fraction of a bin in (0, 0.5)" in err[0]


def test_evaluate_lays_a_reverse_angle_over_the_checkpoints_and_refuses_one_ahead_of_the_robot(tmp_path: Path,
                                                                                              capsys) -> None:
    shipped = training.load_default("tank", "kinematic").controller.options
    recorded = _evaluate(tmp_path, "--goal", "bearing", "--reverse-beyond", "135")
    assert recorded == asdict(replace(shipped, goal="bearing", reverse_beyond=135.0))
    code = cli.main(["evaluate", "--agent-type", "bicycle", "--sim", "kinematic", "--episodes", "1",
                     "--reverse-beyond", "45"])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "reverse_beyond must be an angle in [90, 180)" in err[0]
