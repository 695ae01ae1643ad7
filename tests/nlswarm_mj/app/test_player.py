"""Player mode: a scripted player robot moves, the formation's targets follow it live, and the
other robots keep up (their mean distance to the moving targets stays bounded)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from nlswarm_mj.app import cli
from nlswarm_mj.app.player import (
    ActionScript,
    WaypointDriver,
    _keys,
    _KeyState,
    check_player_command,
    load_script,
    play,
    scripted_steps,
)
from nlswarm_mj.app.pipeline import RunConfig

PATH = [[0.0, 0.0, 0.0], [8.0, 2.0, 0.0], [16.0, 2.0, 2.0], [24.0, -1.0, 1.0]]
"""A slow walk (about 0.3 m/s) around the middle of the arena: t (s), x, y (m)."""


def test_the_formation_follows_the_scripted_player() -> None:
    driver = WaypointDriver("holonomic", PATH)
    config = RunConfig(sim="kinematic", steps=scripted_steps(driver, 0.1), seed=0)
    result = play("form a circle around agent 0", config, driver)
    segment = result.last
    player = result.paths[0]
    # the player went where the script said, within one cell
    assert np.linalg.norm(player[-1] - PATH[-1][1:]) <= 0.5
    assert np.abs(np.diff(player, axis=0)).sum() > 8.0  # it really walked (m)
    # the targets moved with it: the circle's centre is where the player is
    assert np.allclose(segment.formation.centre, player[-1], atol=1e-9)
    start_targets, end_targets = result.targets[:, 0], result.targets[:, -1]
    moved = np.nanmean(np.linalg.norm(end_targets - start_targets, axis=1))
    assert moved > 1.5
    # the others kept up: bounded tracking distance while it walked, and settled at the end
    assert segment.max_tracking_distance <= 1.0, segment.max_tracking_distance
    assert segment.mean_final_distance <= segment.success_radius, segment.final_distances
    assert np.isnan(segment.final_distances[0])  # the player has no target


def test_waypoint_driver_heads_for_the_path_point_with_its_own_actions() -> None:
    holo = WaypointDriver("holonomic", [[0, 0, 0], [10, 10, 0]])
    assert holo(49, np.array([0.0, 0.0, 0.0, 0.0])) == 3  # right: the path is at x = 5 by now
    assert holo(49, np.array([5.0, 3.0, 0.0, 0.0])) == 1  # down: mostly below it
    assert holo(49, np.array([5.05, 0.0, 0.0, 0.0])) == 4  # stop: 5 cm off is close enough
    tank = WaypointDriver("tank", [[0, 0, 0], [1, 0, 5]])
    assert tank(20, np.array([0.0, 0.0, 0.0, 0.0, 0.0])) == 2  # rotate left, toward +y
    assert tank(20, np.array([0.0, 0.0, np.pi / 2, 0.0, 0.0])) == 0  # facing it: forward
    bike = WaypointDriver("bicycle", [[0, 0, 0], [1, 5, 0.5]])
    assert bike(20, np.zeros(6)) == 0  # nearly straight ahead: forward


def test_path_files_of_waypoints_and_of_actions(tmp_path: Path) -> None:
    (tmp_path / "w.json").write_text(json.dumps({"waypoints": PATH}))
    (tmp_path / "a.json").write_text(json.dumps(["up", "up", 3, "stop"]))
    waypoints = load_script(tmp_path / "w.json", "holonomic")
    assert isinstance(waypoints, WaypointDriver) and waypoints.duration_s == 24.0
    actions = load_script(tmp_path / "a.json", "holonomic")
    assert isinstance(actions, ActionScript) and actions.actions == [0, 0, 3, 4]
    assert actions(10, np.zeros(4)) == 4  # after the script: stop
    (tmp_path / "bad.json").write_text(json.dumps(["up", "jump"]))
    with pytest.raises(ValueError, match="'jump', is not one of the holonomic robot's"):
        load_script(tmp_path / "bad.json", "holonomic")
    (tmp_path / "back.json").write_text(json.dumps([[0, 0, 0], [0, 1, 1]]))
    with pytest.raises(ValueError, match="strictly increasing"):
        load_script(tmp_path / "back.json", "holonomic")
    with pytest.raises(FileNotFoundError, match="no path file"):
        load_script(tmp_path / "none.json", "holonomic")


def test_terminal_input_splits_into_keys_and_arrows() -> None:
    assert _keys("dd\x1b[A\x1b[Cq") == ["d", "d", "\x1b[A", "\x1b[C", "q"]


def test_keys_are_sticky_space_stops_q_quits() -> None:
    keys = _KeyState("tank")
    assert keys.action == 4
    keys.press("\x1b[A")
    assert keys.action == 0  # up arrow: forward
    keys.press("d")
    assert keys.action == 3
    keys.press(" ")
    assert keys.action == 4 and not keys.quit
    keys.press("q")
    assert keys.quit


def test_player_mode_needs_a_formation_relative_to_the_player() -> None:
    assert check_player_command("surround agent 2", "hdc", 10).agent == 2
    with pytest.raises(ValueError, match="relative to the player's robot"):
        check_player_command("form a circle in the center", "hdc", 10)
    with pytest.raises(ValueError, match="agent 11 does not exist"):
        check_player_command("form a circle around agent 11", "hdc", 10)


def test_play_without_a_terminal_or_path_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    # pytest's stdin is not a terminal: keyboard control is refused with the way out
    assert cli.main(["play", "form a circle around agent 0", "--sim", "kinematic"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--path FILE" in err


@pytest.mark.slow
def test_keyboard_play_in_a_terminal_moves_the_player_and_quits_on_q(tmp_path: Path) -> None:
    import os
    import pty
    import subprocess
    import sys
    import time

    master, slave = pty.openpty()
    out = tmp_path / "play.json"
    process = subprocess.Popen(
        [sys.executable, "-m", "nlswarm_mj.app.cli", "play", "form a circle around agent 0",
         "--keyboard", "--sim", "kinematic", "--steps", "600", "--json", str(out)],
        stdin=slave, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    os.close(slave)
    try:
        deadline = time.monotonic() + 120
        banner = ""
        while "player keys" not in banner and time.monotonic() < deadline:
            banner += process.stderr.readline()  # the driver is listening once it says so
        os.write(master, b"d")  # holonomic: right, sticky
        time.sleep(1.5)
        os.write(master, b"q")
        _, err = process.communicate(timeout=120)
    finally:
        os.close(master)
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0, err
    result = json.loads(out.read_text())
    steps = result["steps"]
    assert 5 <= steps < 600  # it quit on q, long before the budget
    assert result["segments"][0]["player"] == 0
    (x0, y0), (x1, y1) = result["start_positions"][0], result["final_positions"][0]
    assert x1 - x0 >= 0.5 and abs(y1 - y0) <= 0.1  # "d" drove it right, and only right
