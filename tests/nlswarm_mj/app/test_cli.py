"""The command line as a new user meets it: parse and run read a text alike, run keeps its paths
plot, and --help shows defaults and choices taken from where they are defined."""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib.image
import pytest

import nlp
from nlswarm_mj.agents import AGENT_TYPES
from nlswarm_mj.app import cli
from nlswarm_mj.app.pipeline import RunConfig
from nlswarm_mj.sim.backends import BACKENDS
from nlswarm_mj.sim.env import ARGUMENTS

CHAINED = "form a line at the top, then a circle around agent 3"
CHAINED_COMMANDS = [
    {"shape": "line", "preposition": "at", "object": "top"},
    {"shape": "circle", "preposition": "around", "object": "agent 3"},
]


def test_parse_prints_a_list_for_a_chained_command_and_an_object_for_one(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert cli.main(["parse", CHAINED, "--json", str(tmp_path / "p.json")]) == 0
    assert json.loads(capsys.readouterr().out) == CHAINED_COMMANDS
    saved = json.loads((tmp_path / "p.json").read_text())
    assert saved == {"text": CHAINED, "backend": "hdc", "commands": CHAINED_COMMANDS}

    assert cli.main(["parse", "make a cirlce around bot #3", "--json", str(tmp_path / "one.json")]) == 0
    one = {"shape": "circle", "preposition": "around", "object": "agent 3"}
    assert json.loads(capsys.readouterr().out) == one
    assert json.loads((tmp_path / "one.json").read_text())["command"] == one


@pytest.mark.parametrize("subcommand", ["parse", "run"])
def test_a_tail_that_is_not_a_command_is_one_line_naming_it(
    subcommand: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    argv = [subcommand, "form a circle, then make me coffee"]
    if subcommand == "run":
        argv += ["--sim", "kinematic", "--out", str(tmp_path / "out")]
    assert cli.main(argv) == cli.EXIT_USER_ERROR
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"nlswarm {subcommand}: error: command 2 of 2 ('make me coffee')")
    assert not (tmp_path / "out").exists()


def test_run_with_json_still_writes_the_paths_plot_unless_no_plot(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out, result = tmp_path / "out", tmp_path / "result.json"
    argv = ["run", "form a triangle at the top right", "--sim", "kinematic", "--steps", "300",
            "--json", str(result), "--out", str(out)]  # fmt: skip
    assert cli.main(argv) == 0
    plot, saved, printed = out / "paths.png", json.loads(result.read_text()), capsys.readouterr().out
    assert saved["files"] == {"plot": str(plot)}
    assert f"wrote {plot}, {result}" in printed
    # the two times, named apart: when the formation was reached, and how long the episode ran
    assert f"formation reached   yes, at {saved['time_to_formation_s']:.1f} s\n" in printed
    assert f"\nepisode                {saved['steps'] * 0.1:.1f} s ({saved['steps']} periods), wall time" in printed
    image = matplotlib.image.imread(plot)
    assert image.ndim == 3 and image.std() > 0.01

    plot.unlink()
    assert cli.main([*argv, "--no-plot"]) == 0
    assert not plot.exists() and json.loads(result.read_text())["files"] == {}


def _help(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as stop:
        cli.main([*argv, "--help"])
    assert stop.value.code == 0
    return " ".join(capsys.readouterr().out.split())  # argparse wraps lines: compare word runs


def test_help_shows_defaults_and_choices_and_no_markup(capsys: pytest.CaptureFixture[str]) -> None:
    top = _help([], capsys)
    assert "``" not in top and "Natural-language control of a simulated robot swarm" in top
    run = _help(["run"], capsys)
    for flag, default in (("--agent-type", RunConfig.agent_type), ("--sim", RunConfig.sim),
                          ("--steps", RunConfig.steps), ("--agents", RunConfig.n_agents)):  # fmt: skip
        assert f"(default: {default})" in run.split(flag, 2)[2].split(" --", 1)[0], flag
    assert f"--backend {{{','.join(nlp.BACKENDS)}}}" in run
    assert f"--agent-type {{{','.join(AGENT_TYPES)},mixed}}" in run
    assert f"--sim {{{','.join(BACKENDS)}}}" in run
    assert "(default: --gating)" in run
    for argv in (["parse"], ["train"], ["evaluate"], ["play"], ["compare"], ["figures"]):
        text = _help(argv, capsys)
        assert "``" not in text and "(default: None)" not in text, argv
    assert f"--backend {{{','.join(nlp.BACKENDS)}}}" in _help(["parse"], capsys)


def test_evaluate_help_says_which_gate_it_uses_and_why_run_differs(
    capsys: pytest.CaptureFixture[str],
) -> None:
    text = _help(["evaluate"], capsys)
    env_cone = math.degrees(ARGUMENTS["gate_cone"])
    assert "--gating, --no-gating lidar gating (off: the map and planner alone" in text
    assert "(default: --no-gating)" in text
    assert f"(default: the env's {ARGUMENTS['clearance']:g}; nlswarm run uses {RunConfig.clearance:g})" in text
    assert f"(default: the env's {env_cone:g}; nlswarm run uses {RunConfig.gate_cone_deg:g})" in text
    assert f"--gating --gate-cone {RunConfig.gate_cone_deg:g} --clearance {RunConfig.clearance:g}" in text
    assert env_cone != RunConfig.gate_cone_deg  # else the explanation is stale: make them one


def test_help_and_parse_start_without_torch() -> None:
    """`nlswarm --help` and `nlswarm parse` build only what they need: neither imports torch (whose
    import is most of a cold start), while `run --help` still shows RunConfig's defaults."""
    import subprocess
    import sys

    probe = (
        "import sys, contextlib, io\n"
        "from nlswarm_mj.app import cli\n"
        "out = io.StringIO()\n"
        "with contextlib.redirect_stdout(out):\n"
        "    code = cli.main(['parse', 'form a circle around agent 1'])\n"
        "    try:\n"
        "        cli.main(['--help'])\n"
        "    except SystemExit:\n"
        "        pass\n"
        "print(code, 'torch' in sys.modules, out.getvalue().splitlines()[0])\n"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert done.stdout.split(" ", 2) == ["0", "False", '{"shape": "circle", "preposition": "around", "object": "agent 1"}\n']
    help_text = subprocess.run([sys.executable, "-m", "nlswarm_mj.app.cli", "run", "--help"],
                               capture_output=True, text=True, check=True).stdout
    assert "--agent-type" in help_text and "(default: holonomic)" in help_text
