"""A missed robot is named with why: constructed paths of each kind get their class, and a real
run that does not form exits 1 and names its missed robots in the summary and the JSON."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from nlswarm_mj.agents import SPECS
from nlswarm_mj.app import cli, diagnosis
from nlswarm_mj.app.diagnosis import classify, missed_robots

T = 120  # periods of the constructed commands
TARGET = np.array([2.0, 0.0])


def _targets(n: int = T + 1) -> np.ndarray:
    return np.tile(TARGET, (n, 1))


def _approach(until: int, start: float = -3.0, stop_at: float = 1.5) -> np.ndarray:
    """x from ``start`` toward the target at 0.05 m per period until ``until``, then still."""
    x = np.minimum(start + 0.05 * np.arange(T + 1), stop_at)
    x[until:] = x[until]
    return np.stack([x, np.zeros(T + 1)], axis=1)


def test_a_robot_that_stood_still_far_from_its_target_is_stuck() -> None:
    path = np.tile([-1.0, 0.0], (T + 1, 1))
    assert classify(path, _targets(), 0.5, "holonomic")[0] == "stuck"
    # one that drove, then stopped 1.5 m short for the last 6 s: stuck too
    reason, detail = classify(_approach(until=60), _targets(), 0.5, "holonomic")
    assert reason == "stuck" and "moved 0.00 m in the last 5.0 s" in detail


def test_a_robot_that_circled_its_target_is_orbiting() -> None:
    angle = 0.15 * np.arange(T + 1)  # a lap every 4.2 s, 1 m from the target
    path = TARGET + np.stack([np.cos(angle), np.sin(angle)], axis=1)
    reason, detail = classify(path, _targets(), 0.5, "bicycle")
    assert reason == "orbiting"
    assert "got no closer than 1.00 m" in detail


def test_a_robot_still_closing_in_when_the_periods_ran_out_timed_out() -> None:
    path = np.stack([np.linspace(-4.0, 1.0, T + 1), np.zeros(T + 1)], axis=1)  # 1 m short, closing
    reason, detail = classify(path, _targets(), 0.5, "tank", headings=np.zeros(T + 1))
    assert reason == "timed out" and "still closing in" in detail


def test_a_robot_inside_the_radius_that_never_settled_is_not_stopped() -> None:
    wobble = 0.2 * np.sin(0.8 * np.arange(T + 1))
    path = TARGET + np.stack([wobble, np.zeros(T + 1)], axis=1)
    stopped = np.zeros(T + 1, dtype=bool)
    reason, detail = classify(path, _targets(), 0.5, "tank", stopped=stopped)
    assert reason == "not stopped" and "moving in 50 of the last 50 periods" in detail


def _mask(kind: str, vetoed: str | None) -> np.ndarray:
    mask = np.ones((T, len(SPECS[kind].actions)), dtype=np.int8)
    if vetoed is not None:
        mask[:, SPECS[kind].actions.index(vetoed)] = 0
    return mask


def test_a_robot_whose_move_toward_its_target_the_gate_vetoed_is_gated() -> None:
    path = np.tile([-1.0, 0.1], (T + 1, 1))  # target due east
    assert classify(path, _targets(), 0.5, "holonomic", masks=_mask("holonomic", "right"))[0] == "gated"
    # vetoing a move that does not lead to the target leaves it stuck
    assert classify(path, _targets(), 0.5, "holonomic", masks=_mask("holonomic", "left"))[0] == "stuck"
    # a tank facing its target with forward vetoed is gated; facing away, its way there is backward
    facing = np.zeros(T + 1)
    assert classify(path, _targets(), 0.5, "tank", headings=facing, masks=_mask("tank", "forward"))[0] == "gated"
    away = np.full(T + 1, np.pi)
    assert classify(path, _targets(), 0.5, "tank", headings=away, masks=_mask("tank", "forward"))[0] == "stuck"
    assert classify(path, _targets(), 0.5, "tank", headings=away, masks=_mask("tank", "backward"))[0] == "gated"


def test_missed_robots_skips_the_object_agent_and_the_settled_ones() -> None:
    paths = np.stack([np.tile([-1.0, 0.0], (T + 1, 1)),  # far: missed
                      np.tile(TARGET + [0.1, 0.0], (T + 1, 1)),  # arrived and stopped
                      np.tile([0.0, 0.0], (T + 1, 1))])  # the object agent (no target)
    targets = np.stack([_targets(), _targets(), np.full((T + 1, 2), np.nan)])
    stopped = np.ones((3, T + 1), dtype=bool)
    misses = missed_robots(paths, targets, ("tank", "holonomic", "bicycle"), 0.5, 0, T, stopped=stopped)
    assert [(m.agent, m.type, m.reason) for m in misses] == [(0, "tank", "stuck")]
    assert misses[0].distance_m == pytest.approx(3.0)
    assert diagnosis.counts(misses) == {"not stopped": 0, "timed out": 0, "gated": 0, "stuck": 1, "orbiting": 0}


def test_a_run_that_does_not_form_exits_1_and_names_its_missed_robots(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "result.json"
    code = cli.main(["run", "form a line at the top", "--agent-type", "mixed", "--sim", "kinematic",
                     "--steps", "40", "--no-video", "--no-plot", "--json", str(out)])  # fmt: skip
    assert code == cli.EXIT_NOT_REACHED == 1
    printed, saved = capsys.readouterr().out, json.loads(out.read_text())
    assert not saved["reached"] and saved["missed"]
    final = saved["segments"][0]["final_distances"]
    for miss in saved["missed"]:
        assert miss["reason"] in diagnosis.REASONS
        assert miss["type"] == saved["agent_types"][miss["agent"]]
        assert miss["distance_m"] == pytest.approx(final[miss["agent"]])
        assert f"agent {miss['agent']} ({miss['type']}) {miss['distance_m']:.2f} m off: {miss['reason']}" in printed
    # 4 s after the start from random poses every robot that is far is still on its way
    far = [m for m in saved["missed"] if m["distance_m"] > 1.0]
    assert far and all(m["reason"] == "timed out" for m in far), saved["missed"]
    assert "   missed              agent" in printed
