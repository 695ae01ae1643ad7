"""The edge controller: an exported file replays the torch controller's actions without torch."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cml.edge import EdgeFileError, load_edge, read_edge_file, replay
from cml.edge.__main__ import main
from nlswarm_mj.app.export import export_controller
from nlswarm_mj.app.training import default_checkpoint

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> dict[str, Path]:
    """Each type's shipped kinematic controller, exported with a short gated episode (development seed 7)."""
    folder = tmp_path_factory.mktemp("edge")
    steps = {"holonomic": 60, "tank": 40, "bicycle": 40}
    return {t: export_controller(default_checkpoint(t, "kinematic"), folder / f"{t}.edge", seed=7, steps=n)
            for t, n in steps.items()}


@pytest.mark.parametrize("agent_type", ["holonomic", "tank", "bicycle"])
def test_replay_takes_the_torch_controllers_actions(exported, agent_type) -> None:
    runtime = load_edge(exported[agent_type])
    assert runtime.episode["actions"].shape == (runtime.header["episode"]["steps"], 10)
    moved = runtime.episode["actions"] != runtime.controller.stop_action
    assert moved.mean() > 0.3  # the episode exercises the planner, not robots standing still
    assert replay(runtime).agreement == 1.0


def test_the_check_fails_for_other_matrices(exported) -> None:
    """Agreement is measured, not assumed: a perturbed W_v lowers it."""
    tensors, _ = read_edge_file(exported["holonomic"])
    rng = np.random.default_rng(0)
    w_v = tensors["W_v"] + rng.normal(0, 0.5, tensors["W_v"].shape).astype(np.float32)
    perturbed = load_edge(exported["holonomic"], matrices={"W_q": tensors["W_q"], "W_v": w_v})
    assert replay(perturbed).agreement < 0.9


def test_int8_matrices_keep_most_actions(exported, tmp_path) -> None:
    path = export_controller(default_checkpoint("holonomic", "kinematic"), tmp_path / "h8.edge", seed=7, steps=60,
                             precision="int8")
    tensors, header = read_edge_file(path)
    assert header["precision"] == "int8" and tensors["W_q"].dtype == np.int8
    assert load_edge(path).matrix_bytes < load_edge(exported["holonomic"]).matrix_bytes / 3.5
    assert replay(load_edge(path)).agreement >= 0.9


def test_importing_cml_edge_leaves_torch_and_the_simulator_out() -> None:
    code = ("import sys, cml.edge, nlswarm_mj.control.controller; "
            "print([m for m in ('torch', 'mujoco', 'pettingzoo') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_bench_reports_what_the_issue_asks(exported, tmp_path, capsys) -> None:
    out = tmp_path / "bench.json"
    assert main([str(exported["holonomic"]), "--bench", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["agreement"] == 1.0 and report["n_agents"] == 10
    assert report["median_ms_per_step"] <= report["p99_ms_per_step"]
    assert report["peak_rss_mb"] > 0 and "torch_imported" in report


def _rewritten(src: Path, dst: Path, change) -> Path:
    """A copy of an edge file whose tensors or header ``change(tensors, header)`` altered."""
    import safetensors.numpy

    tensors, header = read_edge_file(src)
    change(tensors, header)
    dst.write_bytes(safetensors.numpy.save(tensors, metadata={"nlswarm_edge": json.dumps(header)}))
    return dst


@pytest.mark.parametrize(("change", "words"), [
    (lambda t, h: h.update(format_version=99), "format version 99"),
    (lambda t, h: t.update(W_v=t["W_v"][:, :3].copy()), "W_v has shape"),
    (lambda t, h: t.update(W_q=t["W_q"].astype(np.float16)), "header says float32"),
    (lambda t, h: t.pop("episode.actions"), "lacks the tensors"),
    (lambda t, h: h["controller"]["planner"].update(goal="anywhere"), "unknown goal mode"),
    (lambda t, h: h["controller"].update(n_headings=4, agent_type="tank"), "do not fit"),
])
def test_a_malformed_file_is_refused_in_one_line(exported, tmp_path, capsys, change, words) -> None:
    bad = _rewritten(exported["holonomic"], tmp_path / "bad.edge", change)
    with pytest.raises(EdgeFileError, match=words):
        load_edge(bad)
    assert main([str(bad), "--bench"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err


def test_a_truncated_or_foreign_file_is_refused(exported, tmp_path) -> None:
    cut = tmp_path / "cut.edge"
    cut.write_bytes(exported["holonomic"].read_bytes()[:5000])
    with pytest.raises(EdgeFileError, match="not a readable safetensors file"):
        load_edge(cut)
    with pytest.raises(EdgeFileError, match="not an edge controller"):
        load_edge(default_checkpoint("holonomic", "kinematic"))
    with pytest.raises(FileNotFoundError):
        load_edge(tmp_path / "none.edge")


@pytest.mark.parametrize("agent_type", ["holonomic", "tank", "bicycle"])
def test_the_torch_controller_replays_its_recorded_actions(exported, agent_type) -> None:
    """The pieces both controllers share (discretised once per period, the planner's scores reused)
    take, on the torch route too, the very actions recorded when the file was exported."""
    from nlswarm_mj.app.training import load

    episode = load_edge(exported[agent_type]).episode
    controller = load(default_checkpoint(agent_type, "kinematic")).controller
    controller.reset()
    actions = [controller.act(s, t, m) for s, t, m in zip(episode["states"], episode["targets"], episode["masks"])]
    np.testing.assert_array_equal(np.array(actions), episode["actions"])
