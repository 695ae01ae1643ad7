"""``nlswarm sweep``: cells as Ray tasks on a local Ray, a failing cell kept apart, resume, bad flags.

The slow tests train real CMLs (a small budget: 1000 transitions, 100 minibatches; the MuJoCo tank
cell, kinematic then fine-tuned on MuJoCo, 300 transitions and 10 minibatches a stage) on a local
Ray of two CPUs. A failing cell is made by a registry entry that raises for one seed and trains the
real CML for the others (the registry is how controllers plug in); it travels to the workers by
value, as this test module is not importable there.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass, replace
from pathlib import Path

import pytest

from nlswarm_mj.app import cli, sweep, sweep_report, training
from nlswarm_mj.app.sweep_controllers import CMLSweepController

SMALL = ["--agent-types", "holonomic", "--sims", "kinematic", "--seeds", "1", "2", "--episodes", "1",
         "--agents", "4", "--steps", "60", "--transitions", "1000", "--minibatches", "100"]
CONFIG = sweep.SweepConfig(controllers=("cml",), agent_types=("holonomic",), sims=("kinematic",), seeds=(1, 2),
                           episodes=1, n_agents=4, steps=60, transitions=1000, minibatches=100)
KEYS = ["cml/holonomic/kinematic/1", "cml/holonomic/kinematic/2"]


@dataclass(frozen=True)
class FailsOnSeeds(CMLSweepController):
    """The real CML entry, except that training raises for ``fail_seeds``."""

    fail_seeds: tuple[int, ...] = ()

    def train(self, agent_type, sim, seed, budget):
        if seed in self.fail_seeds:
            raise RuntimeError(f"training diverged on seed {seed}")
        return super().train(agent_type, sim, seed, budget)


def _error_line(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    """The one line on stderr of a refused ``nlswarm sweep`` (argparse's refusals exit, the rest return)."""
    try:
        status = cli.main(["sweep", *argv])
    except SystemExit as exit_:
        status = exit_.code
    assert status == cli.EXIT_USER_ERROR
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    return err


def test_an_unknown_controller_is_refused(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "s.json"
    err = _error_line(capsys, ["--controllers", "cml", "dqn", *SMALL, "--json", str(out)])
    assert "--controllers" in err and "'dqn'" in err and "'rl'" in err
    assert not out.exists()


@pytest.mark.parametrize(("flags", "says"), [
    (["--episodes", "0"], "--episodes 0: must be a whole number >= 1"),
    (["--mujoco-episodes", "0"], "--mujoco-episodes 0: must be a whole number >= 1"),
    (["--seeds", "5", "5"], "seed 5 given twice"),
    (["--agent-types", "drone"], "invalid choice: 'drone'"),
    (["--controllers", "ppo"], "invalid choice: 'ppo'"),
    (["--shipped", "--minibatches", "5"], "--shipped evaluates the shipped checkpoints"),
    (["--address", "auto", "--num-cpus", "2"], "--num-cpus sizes a local Ray"),
    (["--plot", "sweep.txt"], "must end in one of"),
])  # fmt: skip
def test_bad_flags_end_as_one_line(capsys, tmp_path: Path, flags: list[str], says: str) -> None:
    assert says in _error_line(capsys, [*flags, "--json", str(tmp_path / "s.json")])
    assert not (tmp_path / "s.json").exists()


def test_a_results_file_of_another_sweep_is_refused_not_mixed(capsys, tmp_path: Path) -> None:
    out = tmp_path / "s.json"
    other = sweep.SweepConfig(**{**CONFIG.__dict__, "episodes": 3})
    cli.write_json(out, sweep_report.payload_for(other, {}, {"engine": "ray"}, []))
    before = out.read_text()
    assert "holds a sweep with other per-cell settings" in _error_line(capsys, [*SMALL, "--json", str(out)])
    assert out.read_text() == before  # refused before anything was written over it
    out.write_text('{"kind": "something else"}')
    assert "is not an nlswarm sweep's results" in _error_line(capsys, [*SMALL, "--json", str(out)])


def test_mujoco_cells_may_be_evaluated_on_fewer_episodes_and_the_table_says_so(capsys, tmp_path: Path) -> None:
    both = replace(CONFIG, sims=("kinematic", "mujoco"), episodes=10)
    config = replace(both, mujoco_episodes=4)
    assert (config.spec_for("kinematic").episodes, config.spec_for("mujoco").episodes) == (10, 4)
    first_line = sweep_report.markdown(sweep_report.payload_for(config, {}, {"engine": "ray"}, [])).splitlines()[0]
    assert "4 episodes × 4 robots" in first_line and "10 episodes × 4 robots" in first_line
    out = tmp_path / "s.json"  # a file evaluated on 10 MuJoCo episodes is not resumed with 4
    cli.write_json(out, sweep_report.payload_for(both, {}, {"engine": "ray"}, []))
    argv = [*SMALL, "--sims", "kinematic", "mujoco", "--episodes", "10", "--mujoco-episodes", "4", "--json", str(out)]
    assert "holds a sweep with other per-cell settings" in _error_line(capsys, argv)


def test_without_ray_the_error_says_how_to_install_it(capsys, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    err = _error_line(capsys, [*SMALL, "--json", str(tmp_path / "s.json")])
    assert "needs Ray, which is not installed" in err and 'pip install "nlswarm[sweep]"' in err


@pytest.fixture(scope="module")
def local_ray():
    ray = pytest.importorskip("ray")
    started = sweep.start_ray(ray, None, num_cpus=2)
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])  # FailsOnSeeds, to the workers
    yield ray
    if started:
        ray.shutdown()


def _run(path: Path, entry) -> dict:
    return sweep.run_sweep(CONFIG, path, lambda data: cli.write_json(path, data), controllers={"cml": entry},
                           progress=False)


def _rows(payload: dict) -> dict[str, dict]:
    return {row["key"]: row for row in payload["cells"]}


@pytest.mark.slow
def test_a_small_sweep_survives_a_failing_cell_and_resumes_without_recomputing(local_ray, tmp_path, capsys) -> None:
    path = tmp_path / "sweep.json"

    first = _run(path, FailsOnSeeds(fail_seeds=(2,)))
    assert json.loads(path.read_text()) == first  # the file is the result
    assert (first["engine"], first["ray_version"], first["cluster_cpus"]) == ("ray", local_ray.__version__, 2)
    assert first["run"]["failed"] == [KEYS[1]] and sorted(first["run"]["ran"]) == KEYS
    done, failed = _rows(first)[KEYS[0]], _rows(first)[KEYS[1]]
    assert failed["status"] == "failed" and failed["error"] == "RuntimeError: training diverged on seed 2"
    assert done["status"] == "ok"
    assert done["eval"]["robots"] == 4 and 0.0 <= done["eval"]["success_rate"] <= 1.0
    assert done["eval"]["mean_final_distance"] > 0 and done["eval"]["collisions"] >= 0
    assert set(done["eval"]) >= {"stuck_rate", "path_length_ratio", "mean_time_to_target_s"}
    assert done["train"]["wall_time_s"] > 0 and done["train"]["minibatches"] == 100
    assert done["train"]["env_samples"] >= done["train"]["transitions"] >= 1000  # every edge is a robot-step
    assert done["worker"]["package"] == str(Path(sweep.__file__).parents[1])  # this checkout, not another copy
    (pooled,) = first["pooled"]
    assert pooled["seeds"] == [1] and pooled["failed_seeds"] == [2]

    second = _run(path, CMLSweepController())  # resumes: only the failed cell runs again
    assert second["run"]["ran"] == [KEYS[1]] and second["run"]["skipped"] == [KEYS[0]]
    assert second["run"]["failed"] == []
    assert _rows(second)[KEYS[0]] == done  # kept as it was, wall time to the last digit
    (pooled,) = second["pooled"]
    assert pooled["seeds"] == [1, 2] and pooled["failed_seeds"] == []
    low, high = pooled["eval"]["ci95"]["success_rate"]
    assert low <= pooled["eval"]["pooled"]["success_rate"] <= high
    assert pooled["train"]["wall_time_s"]["ci95"] is not None  # two seeds: a t interval

    third = _run(path, FailsOnSeeds(fail_seeds=(1, 2)))  # would fail if anything were recomputed
    assert third["run"] == {"ran": [], "skipped": KEYS, "failed": [], "not_done": []}
    assert _rows(third) == _rows(second)

    md, png = tmp_path / "sweep.md", tmp_path / "sweep.png"
    argv = ["sweep", *SMALL, "--json", str(path), "--markdown", str(md), "--plot", str(png), "--quiet"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "0 cells ran, 2 skipped" in out and "| cml | holonomic | kinematic | 2 |" in md.read_text()
    assert png.stat().st_size > 0


MUJOCO = sweep.SweepConfig(controllers=("cml",), agent_types=("tank",), sims=("mujoco",), seeds=(1,), episodes=1,
                           n_agents=2, steps=40, transitions=300, minibatches=10)


@pytest.mark.slow
def test_a_mujoco_tank_cell_trains_both_stages_counts_both_and_resumes(local_ray, tmp_path) -> None:
    path, kept = tmp_path / "mujoco.json", tmp_path / "checkpoints"
    kept.mkdir()

    def run(entry) -> dict:
        return sweep.run_sweep(MUJOCO, path, lambda data: cli.write_json(path, data), controllers={"cml": entry},
                               checkpoints=kept, progress=False)

    (row,) = run(CMLSweepController())["cells"]
    assert row["status"] == "ok", row.get("error")
    train = row["train"]
    kinematic, mujoco = train["stages"]
    assert (kinematic["sim"], mujoco["sim"]) == ("kinematic", "mujoco")
    assert train["trained_on"] == "kinematic, then fine-tuned on mujoco"
    assert mujoco["warm_start"] == "trained in this cell (kinematic)" and mujoco["lr"] == 0.1
    assert train["env_samples"] == kinematic["env_samples"] + mujoco["env_samples"]
    assert min(kinematic["env_samples"], mujoco["env_samples"]) >= 300  # every edge is a robot-step
    assert train["wall_time_s"] >= kinematic["wall_time_s"] + mujoco["wall_time_s"]
    assert row["eval"]["robots"] == 2 and row["eval_wall_time_s"] > 0
    assert 0 < row["cpu_time_s"]["train"] and 0 < row["cpu_time_s"]["eval"]
    saved = training.load(train["saved"])  # the checkpoint plans as the shipped MuJoCo tank does
    assert saved.controller.options == training.load_default("tank", "mujoco").controller.options
    assert saved.config.sim == "mujoco" and saved.config.warm_start == "trained in this cell (kinematic)"

    again = run(FailsOnSeeds(fail_seeds=(1,)))  # would fail if the done cell were recomputed
    assert again["run"] == {"ran": [], "skipped": ["cml/tank/mujoco/1"], "failed": [], "not_done": []}
    assert again["cells"] == [row]
