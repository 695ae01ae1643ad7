"""The paper's figures from the project's own runs: Fig. 2 paths, Fig. 3 training, Fig. 4 gating."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.image
import matplotlib.pyplot as plt
import numpy as np
import pytest

from cml.train import TrainLog
from nlswarm_mj.app import cli
from nlswarm_mj.app.figures import (
    draw_paths,
    load_training_log,
    paths_figure,
    paths_title,
    training_figure,
    training_log_path,
)
from nlswarm_mj.app.pipeline import RunConfig, run


def _png_ok(path: Path) -> np.ndarray:
    image = matplotlib.image.imread(path)
    assert image.ndim == 3 and image.shape[0] > 200 and image.std() > 0.01
    return image


def test_paths_figure_draws_every_robot_and_leaves_no_temp_file(tmp_path: Path) -> None:
    result = run("form a triangle at the top left", RunConfig(sim="kinematic", steps=40))
    path = paths_figure(result, tmp_path / "fig2.png")
    _png_ok(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig2.png"]


def test_training_figure_is_titled_and_refuses_empty_logs(tmp_path: Path) -> None:
    log = TrainLog(config={}, prediction_error=[1.0, 0.6, 0.3, 0.2], eval_minibatch=[2, 4],
                   eval_distance=[2.0, 0.5], best_minibatch=4, best_distance=0.5)  # fmt: skip
    _png_ok(training_figure(log, tmp_path / "fig3.png", title="CML training"))
    with pytest.raises(ValueError, match="no minibatches"):
        training_figure(TrainLog(config={}), tmp_path / "empty.png", title="x")
    with pytest.raises(ValueError, match="must end in"):
        training_figure(log, tmp_path / "fig3.jpg", title="x")


def test_training_log_lives_beside_its_checkpoint(tmp_path: Path) -> None:
    log = training_log_path("a/holonomic-mujoco.safetensors")
    assert log == Path("a/holonomic-mujoco.log.json")
    with pytest.raises(FileNotFoundError, match="nlswarm train .* --log"):
        load_training_log(tmp_path / "none.log.json")
    (tmp_path / "bad.log.json").write_text("[1, 2]")
    with pytest.raises(ValueError, match="not a training log"):
        load_training_log(tmp_path / "bad.log.json")


@pytest.mark.slow
def test_figures_command_writes_fig_2_3_and_4(tmp_path: Path) -> None:
    log = TrainLog(config={}, prediction_error=[1.0, 0.5, 0.25], eval_minibatch=[3],
                   eval_distance=[0.4], best_minibatch=3, best_distance=0.4)  # fmt: skip
    log.save(tmp_path / "train.log.json")
    out = tmp_path / "figs"
    code = cli.main(["figures", "--out", str(out), "--sim", "kinematic", "--steps", "300",
                     "--log", str(tmp_path / "train.log.json")])  # fmt: skip
    assert code == 0
    summary = json.loads((out / "figures.json").read_text())
    for name in ("fig2_paths.png", "fig3_training.png", "fig4_gated.png"):
        _png_ok(out / name)
    assert summary["fig4"]["config"]["gating"] is True and summary["fig4"]["config"]["obstacles"]
    assert summary["fig2"]["text"] == "form a circle around agent 1"


def test_the_paths_title_names_episode_length_and_time_to_formation_apart() -> None:
    reached = run("form a triangle at the top right", RunConfig(sim="kinematic", steps=300))
    assert reached.last.reached_at is not None
    title = paths_title(reached)
    assert f"formation reached at {reached.last.reached_at * reached.control_dt:.1f} s; " in title
    assert title.endswith(f"episode {reached.steps * reached.control_dt:.1f} s") and "after" not in title
    short = run("form a triangle at the top right", RunConfig(sim="kinematic", steps=20))
    assert paths_title(short).endswith("formation not reached; episode 2.0 s")


def test_the_paths_legend_lies_below_the_arena_not_on_it() -> None:
    fig, ax = plt.subplots(constrained_layout=True)
    draw_paths(ax, run("form a triangle at the top right", RunConfig(sim="kinematic", steps=20)))
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    assert ax.get_legend().get_window_extent(renderer).y1 <= ax.get_window_extent(renderer).y0
    plt.close(fig)
