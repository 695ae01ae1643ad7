"""The comparison runs the same commands and seeds on both simulators, each with its own
controller, and reports them side by side (JSON, markdown, figure)."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.image
import matplotlib.pyplot as plt
import numpy as np
import pytest

from nlswarm_mj.app import cli, training
from nlswarm_mj.app.compare import (
    CompareConfig,
    Row,
    compare,
    compare_figure,
    draw_compare,
    markdown_table,
)


@pytest.mark.slow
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
    for row in rows:  # measured: every robot placed on both, 0.20 m and 0.21 m from its target
        assert row.success_rate >= 0.9 and row.reached_rate >= 0.5, row.per_episode
        assert row.mean_final_distance <= 0.5
    table = markdown_table(rows)
    lines = table.strip().splitlines()
    assert len(lines) == 4 and lines[2].startswith("| holonomic | mujoco |")
    assert f"{100 * physics.success_rate:.1f} %" in lines[2]


def test_the_figure_draws_one_bar_per_simulator_holding_its_rows_figures(tmp_path: Path) -> None:
    rows = [_row_of(sim, success, formation, wall) for sim, success, formation, wall in
            (("mujoco", 0.957, 9.3, 2.98), ("kinematic", 0.979, None, 1.5))]  # fmt: skip
    figure = draw_compare(rows)
    axes = figure.axes
    plt.close(figure)
    success, formation, wall = ([[bar.get_height() for bar in bars] for bars in ax.containers]
                                for ax in axes)  # fmt: skip
    assert success == [pytest.approx([95.7]), pytest.approx([97.9])]
    assert formation[0] == pytest.approx([9.3]) and np.isnan(formation[1][0])  # never formed: no bar
    assert wall == [pytest.approx([2.98]), pytest.approx([1.5])]
    assert [t.get_text() for t in axes[0].get_legend().get_texts()] == ["mujoco", "kinematic"]
    assert [t.get_text() for t in axes[0].get_xticklabels()] == ["holonomic"]
    image = matplotlib.image.imread(compare_figure(rows, tmp_path / "compare.png"))
    assert image.shape[1] > image.shape[0] > 200 and image.std() > 0.01  # three panels, drawn


def _row_of(sim: str, success: float, formation: float | None, wall: float) -> Row:
    return Row(agent_type="holonomic", sim=sim, checkpoint="c", episodes=1, success_rate=success,
               reached_rate=1.0, mean_final_distance=0.3, mean_time_to_formation_s=formation,
               collisions_per_episode=0.0, wall_s_per_episode=wall)  # fmt: skip


@pytest.mark.slow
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
    assert matplotlib.image.imread(out["plot"]).std() > 0.01  # a drawn PNG, not a blank one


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
