"""The whole pipeline end to end: real parser, task controller, shipped CML checkpoints, simulators.

"form a circle around agent 1" with 10 holonomic robots must reach its formation (>= 90 % of the
robots within one cell of their targets) on MuJoCo and on the kinematic baseline, and the video
must decode to one frame per control period plus the start. Sequences hold each formation in
turn; user mistakes end as one line and exit code 2.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import imageio.v2 as imageio
import matplotlib.pyplot as plt
import numpy as np
import pytest

from nlswarm_mj.app import cli, training
from nlswarm_mj.app.figures import draw_paths
from nlswarm_mj.app.pipeline import RunConfig, run
from tasks.room import room_for
from nlswarm_mj.app.sequence import parse_sequence, run_sequence, split_commands
from tasks import Command, FormationConfig, formation_targets

os.environ.setdefault("MUJOCO_GL", "egl")


def _run_cli(tmp_path: Path, sim: str) -> tuple[dict, Path]:
    video, plot, out = tmp_path / "episode.mp4", tmp_path / "paths.png", tmp_path / "result.json"
    code = cli.main(["run", "form a circle around agent 1", "--agents", "10", "--sim", sim,
                     "--video", str(video), "--plot", str(plot), "--json", str(out)])  # fmt: skip
    assert code == 0
    return json.loads(out.read_text()), video


@pytest.mark.slow
@pytest.mark.parametrize("sim", ["mujoco", "kinematic"])
def test_circle_around_agent_1_is_reached_and_filmed(tmp_path: Path, sim: str) -> None:
    result, video = _run_cli(tmp_path, sim)
    assert result["command"] == {"shape": "circle", "preposition": "around", "object": "agent 1"}
    assert result["checkpoints"]["holonomic"] == str(training.default_checkpoint("holonomic", sim))
    assert result["success_rate"] >= 0.9, result["segments"][0]["final_distances"]
    assert result["segments"][0]["final_distances"][1] is None  # agent 1 is the object: no target
    assert result["mean_final_distance"] <= result["success_radius"]
    with imageio.get_reader(video) as reader:
        frames = [frame for frame in reader]
    assert len(frames) == result["steps"] + 1 == result["frames"]
    assert frames[0].shape == (480, 480, 3)
    assert frames[0].std() > 5  # a picture, not a blank frame
    assert imageio.imread(tmp_path / "paths.png").std() > 5  # a drawn PNG (its content: below)
    assert {"command", "success_rate", "mean_final_distance", "steps", "collisions",
            "wall_s"} <= set(result)  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize(("sim", "seed"), [("kinematic", 0), ("mujoco", 2)])
def test_a_mixed_swarm_forms_a_circle_around_agent_1(sim: str, seed: int) -> None:
    # holonomic, tank and bicycle robots in turn, each with its shipped controller, gating on
    #; measured 9/9 robots placed on both (bench/results/mixed-circle-*.json)
    result = run("form a circle around agent 1", RunConfig(agent_type="mixed", sim=sim, seed=seed, steps=600))
    segment = result.last
    placed = np.isfinite(segment.final_distances) & (segment.final_distances <= 0.5)
    assert placed.sum() >= 8, segment.final_distances
    assert {"tank", "bicycle"} <= {t for t, ok in zip(result.agent_types, placed) if ok}


def test_the_paths_plot_draws_each_robots_path_from_its_start_to_its_target() -> None:
    result = run("form a triangle at the top left", RunConfig(sim="kinematic", steps=40))
    figure, ax = plt.subplots()
    draw_paths(ax, result)
    plt.close(figure)
    lines = [line.get_xydata() for line in ax.lines]
    # one line per robot: every recorded position, in order
    for path in result.paths:
        assert sum(len(xy) == len(path) and np.allclose(xy, path) for xy in lines) == 1
    def marked(marker: str) -> np.ndarray:  # the legend's own entries hold no data
        return np.array([xy[0] for line, xy in zip(ax.lines, lines) if line.get_marker() == marker
                         and len(xy)])  # fmt: skip

    starts, stars = marked("s"), marked("*")
    np.testing.assert_allclose(starts, result.paths[:, 0])
    targets = result.last.formation.targets
    np.testing.assert_allclose(stars, targets[np.isfinite(targets).all(axis=1)])
    assert result.paths[:, -1, 1].mean() > result.paths[:, 0, 1].mean()  # it drew a drive topward


def test_same_seed_same_episode() -> None:
    config = RunConfig(sim="kinematic", steps=60)
    first, second = run("form a square in the center", config), run("square in the centre", config)
    assert np.array_equal(first.paths, second.paths)
    assert first.last.command == second.last.command


def test_a_sequence_holds_each_formation_in_turn() -> None:
    text = "form a square in the center, then a circle around agent 3"
    result = run_sequence(text, RunConfig(sim="kinematic", steps=400, seed=1))
    first, second = result.segments
    assert first.command == Command("square", "at", "center")
    assert second.command == Command("circle", "around", "agent 3")
    assert second.start_step == first.steps
    assert result.steps == first.steps + second.steps
    for segment in result.segments:  # each formation was formed before the next began
        assert segment.mean_final_distance <= segment.success_radius, segment.final_distances
    # the second formation was laid out around where agent 3 ended the first
    assert np.allclose(second.formation.centre, result.paths[3, -1], atol=0.5)


def test_split_commands_on_ordering_words_semicolons_and_sentences() -> None:
    assert split_commands("form a line at the top, then a circle around agent 3") == [
        "form a line at the top", "a circle around agent 3"]  # fmt: skip
    assert split_commands("a square; a star. After that a line and then a hexagon") == [
        "a square", "a star", "a line", "a hexagon"]  # fmt: skip
    assert split_commands("Form a circle around agent 1") == ["Form a circle around agent 1"]
    assert split_commands("athens then") == ["athens"]  # whole words only


def test_parse_sequence_borrows_the_shape_but_refuses_nonsense() -> None:
    commands = parse_sequence("form a circle around agent 1, then around agent 4")
    assert commands == [
        Command("circle", "around", "agent 1"), Command("circle", "around", "agent 4")]  # fmt: skip
    with pytest.raises(ValueError, match=r"command 2 of 2 \('jump'\)"):
        parse_sequence("form a circle around agent 1, then jump")
    with pytest.raises(ValueError, match="no command"):
        parse_sequence(" then ; ")


def test_room_for_moves_an_object_agent_off_the_wall_only_when_needed() -> None:
    config = FormationConfig()
    positions = np.array([[0.0, 0.0], [-4.3, -4.5], [1.0, 1.0], [2.0, -1.0], [-1.0, 2.0]])
    circle = Command("circle", "around", "agent 1")
    point = room_for(circle, positions, config)
    assert point is not None and np.linalg.norm(point) < np.linalg.norm(positions[1])
    moved = positions.copy()
    moved[1] = point
    assert formation_targets(circle, moved, config).scale == 1.0  # fits at its preferred size there
    assert room_for(Command("circle", "around", "agent 0"), positions, config) is None


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "fly to the moon", "--sim", "kinematic"], "no shape"),
        (["run", "form a circle around agent 12", "--sim", "kinematic"],
         "agent 12 does not exist: agents are numbered 0..9"),
        (["run", "form a line at the top", "--agents", "40", "--sim", "kinematic"], "does not fit"),
        (["run", "form a circle", "--sim", "kinematic", "--checkpoint", "nowhere.safetensors"],
         "nowhere.safetensors"),
        (["run", "form a circle", "--sim", "kinematic", "--video", "no/such/dir/v.mp4"],
         "does not exist"),
        (["run", "form a circle", "--sim", "kinematic", "--plot", "paths.jpg"], "must end in"),
    ],
)  # fmt: skip
def test_user_mistakes_are_one_line_and_exit_code_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == cli.EXIT_USER_ERROR
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not (tmp_path / "runs").exists()  # nothing half-written for a failed run


def test_a_missing_checkpoint_says_how_to_train_one(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(training, "CHECKPOINT_DIR", tmp_path)  # a fresh install with none shipped
    assert cli.main(["run", "form a circle", "--agent-type", "tank", "--sim", "kinematic"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "no trained controller for tank robots on the kinematic simulator" in err
    assert "nlswarm train --agent-type tank --sim kinematic" in err


@pytest.mark.slow
def test_no_egl_is_one_line_not_a_traceback(tmp_path: Path) -> None:
    env = {**os.environ, "MUJOCO_GL": "glfw", "DISPLAY": "", "WAYLAND_DISPLAY": ""}
    done = subprocess.run(
        [sys.executable, "-m", "nlswarm_mj.app.cli", "run", "form a circle around agent 1",
         "--steps", "2", "--out", str(tmp_path / "out")],
        capture_output=True, text=True, env=env, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    lines = [line for line in done.stderr.splitlines() if line.startswith("nlswarm run:")]
    assert len(lines) == 1 and "OpenGL/EGL" in lines[0], done.stderr


def test_an_unknown_agent_type_is_one_line_and_exit_code_2(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(SystemExit) as stop:
        cli.main(["run", "form a circle", "--agent-type", "drone"])
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "invalid choice: 'drone'" in err and "'mixed'" in err


@pytest.fixture(scope="module")
def tiny_checkpoints(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Real but barely trained tank and bicycle controllers (seconds to learn): enough to test
    that a mixed swarm gets one controller per type, not to test how well they steer."""
    folder = tmp_path_factory.mktemp("tiny")
    out = {}
    for kind in ("tank", "bicycle"):
        config = training.LearnConfig(agent_type=kind, sim="kinematic", n_transitions=600,
                                      n_minibatches=40, eval_every=40, explore_agents=10,
                                      eval_steps=10, eval_agents=3, batch_size=32)  # fmt: skip
        out[kind] = training.save(training.learn(config, progress=False), folder / f"{kind}.st")
    return out


def test_a_mixed_swarm_gets_one_controller_per_agent_type(tiny_checkpoints: dict) -> None:
    config = RunConfig(agent_type="mixed", sim="kinematic", steps=40, gating=False)
    result = run("form a circle in the center", config, list(tiny_checkpoints.values()))
    assert result.agent_types[:4] == ("holonomic", "tank", "bicycle", "holonomic")
    assert result.checkpoints == {
        "holonomic": str(training.default_checkpoint("holonomic", "kinematic")),
        "tank": str(tiny_checkpoints["tank"]), "bicycle": str(tiny_checkpoints["bicycle"]),
    }  # fmt: skip
    holonomic = [i for i, kind in enumerate(result.agent_types) if kind == "holonomic"]
    start = np.linalg.norm(result.paths[holonomic, 0] - result.targets[holonomic, -1], axis=1)
    end = np.linalg.norm(result.paths[holonomic, -1] - result.targets[holonomic, -1], axis=1)
    # the trained holonomic controller drove its own robots: all closer, the mean at most half
    assert (end < start).all() and end.mean() <= 0.5 * start.mean(), (start, end)


def test_checkpoints_must_match_the_swarm(tiny_checkpoints: dict) -> None:
    with pytest.raises(ValueError, match="is for tank robots, but the swarm has only holonomic"):
        run("form a circle", RunConfig(sim="kinematic", steps=1), [tiny_checkpoints["tank"]])
    twice = [tiny_checkpoints["tank"]] * 2
    with pytest.raises(ValueError, match="two checkpoints for tank robots"):
        run("form a circle", RunConfig(agent_type="mixed", sim="kinematic", steps=1), twice)


@pytest.mark.slow
def test_robots_fenced_out_of_their_corner_trade_goals_and_the_square_forms() -> None:
    # Development seed 52, tanks: the first arrivals park on a square pressed into the top left
    # corner, and the tanks whose points lie beyond them are held outside that fence by the gate
    # until the time runs out. With goal swapping parked tanks move on to those points and the
    # stalled ones take their places (found by trying dev seeds 50-57 with and without it).
    text, config = "form a square in the top left corner", RunConfig(agent_type="tank", sim="kinematic", seed=52)
    fenced = run(text, replace(config, goal_swap=False)).last
    assert not fenced.reached and not fenced.swaps, fenced.final_distances
    swapped = run(text, config).last
    assert swapped.reached, swapped.final_distances
    assert swapped.swaps, "the square formed without a goal swap: this test no longer shows one"
