"""The comparison runs the same commands and seeds on both simulators, each with its own
controller, and reports them side by side (JSON, markdown, figure)."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.image
import pytest

from nlswarm_mj.app import cli, training
from nlswarm_mj.app.compare import CompareConfig, compare, compare_figure, markdown_table


def test_both_simulators_run_the_same_episodes_with_their_own_controllers(tmp_path: Path) -> None:
    config = CompareConfig(
        episodes=2, commands=("form a circle around agent 1", "form a line at the top"), steps=400
    )
    rows = compare(config)
    assert [(r.agent_type, r.sim) for r in rows] == [("holonomic", "mujoco"),
                                                     ("holonomic", "kinematic")]  # fmt: skip
    physics, kinematic = rows
    assert physics.checkpoint == str(training.default_checkpoint("holonomic", "mujoco"))
    assert kinematic.checkpoint == str(training.default_checkpoint("holonomic", "kinematic"))
    same = [(e["text"], e["seed"]) for e in physics.per_episode]
    assert same == [(e["text"], e["seed"]) for e in kinematic.per_episode]
    assert same == [("form a circle around agent 1", 0), ("form a line at the top", 1)]
    for row in rows:
        assert 0.0 <= row.success_rate <= 1.0 and row.wall_s_per_episode > 0
        assert row.mean_final_distance >= 0
    table = markdown_table(rows)
    lines = table.strip().splitlines()
    assert len(lines) == 4 and lines[2].startswith("| holonomic | mujoco |")
    figure = compare_figure(rows, tmp_path / "compare.png")
    assert matplotlib.image.imread(figure).shape[2] in (3, 4)


def test_compare_cli_writes_json_markdown_and_plot(tmp_path: Path) -> None:
    out = {name: tmp_path / f"c.{suffix}" for name, suffix in
           (("json", "json"), ("markdown", "md"), ("plot", "png"))}  # fmt: skip
    code = cli.main(["compare", "--sims", "kinematic", "--episodes", "1", "--steps", "200",
                     "--json", str(out["json"]), "--markdown", str(out["markdown"]),
                     "--plot", str(out["plot"])])  # fmt: skip
    assert code == 0
    data = json.loads(out["json"].read_text())
    assert [row["sim"] for row in data["rows"]] == ["kinematic"]
    assert out["markdown"].read_text().startswith("| agent type | simulator |")
    assert out["plot"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_compare_refuses_unknown_names() -> None:
    with pytest.raises(ValueError, match="unknown simulator 'bullet'"):
        CompareConfig(sims=("bullet",))
    with pytest.raises(ValueError, match="unknown agent type 'drone'"):
        CompareConfig(agent_types=("drone",))


def test_an_episode_whose_object_found_no_room_counts_as_failed_robots():
    from nlswarm_mj.app.compare import FailedEpisode, _row

    row = _row("tank", "mujoco", "ckpt", [FailedEpisode("circle around agent 1", 3, 9, "no room")])
    assert row.episodes == 1 and row.success_rate == 0.0 and row.reached_rate == 0.0
    assert row.per_episode == [{"text": "circle around agent 1", "seed": 3, "success_rate": 0.0,
                                "reached": False, "error": "no room"}]  # fmt: skip
