"""Sweeps on Ray: every (controller, agent type, simulator, seed) cell is one Ray task.

Each task trains its cell's controller from the cell's seed and evaluates it on episodes drawn
from the same seed (``sweep_controllers`` says what a controller entry does); the driver collects
the rows as the tasks finish. Nothing but task arguments and return values travels: the row (and,
when asked, the checkpoint as bytes) comes back as the task's value, so workers of a multi-machine
cluster need the package installed, not a shared disk (docs/sweeps.md).

The results JSON is rewritten atomically after every finished cell. A re-run with the same
per-cell settings skips the cells the file holds as done and runs the rest (those not done yet,
and those that failed); a settings mismatch is refused rather than mixed into one table. A cell
that fails is recorded with its error and the other cells are kept.
"""

from __future__ import annotations

import json
import os
import socket
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from nlswarm_mj.agents import AGENT_TYPES
from nlswarm_mj.app import sweep_controllers
from nlswarm_mj.app.sweep_controllers import EvalSpec, SweepController, TrainBudget
from nlswarm_mj.sim.backends import BACKENDS

REPO_ROOT = Path(__file__).resolve().parents[2]
"""The checkout this module was imported from; local workers import the package from it too."""

RAY_INSTALL = 'pip install "nlswarm[sweep]" (or: pip install "ray>=2.40")'
LOCAL_OBJECT_STORE_BYTES = 256 * 1024**2
"""A local Ray's shared-memory store: rows and checkpoints of a few MB each need little, and
Ray's default (30 % of the RAM) would reserve memory on a machine shared with other work."""


@dataclass(frozen=True)
class Cell:
    """One task of a sweep."""

    controller: str
    agent_type: str
    sim: str
    seed: int

    @property
    def key(self) -> str:
        """How the results JSON names the cell, e.g. ``cml/holonomic/kinematic/100``."""
        return f"{self.controller}/{self.agent_type}/{self.sim}/{self.seed}"

    @property
    def group(self) -> tuple[str, str, str]:
        """The pooled row it belongs to (its seeds pooled)."""
        return self.controller, self.agent_type, self.sim


@dataclass(frozen=True)
class SweepConfig:
    """The grid and what each cell does."""

    controllers: tuple[str, ...]
    agent_types: tuple[str, ...]
    sims: tuple[str, ...]
    seeds: tuple[int, ...]
    episodes: int = 10
    """Evaluation episodes per cell."""
    mujoco_episodes: int | None = None
    """Evaluation episodes per MuJoCo cell (None: ``episodes``): a MuJoCo episode costs physics, so a
    grid over both simulators may evaluate its MuJoCo cells on fewer (the markdown says so)."""
    n_agents: int = 10
    """Robots per evaluation episode."""
    steps: int = 400
    """Control periods per evaluation episode."""
    gating: bool = False
    """Lidar gating during the evaluation."""
    transitions: int | None = None
    """Training budget: exploration transitions (None: each controller's recipe)."""
    minibatches: int | None = None
    """Training budget: most minibatches (None: each controller's recipe)."""
    shipped: bool = False
    """Evaluate the shipped checkpoints instead of training per cell."""

    def __post_init__(self) -> None:
        for flag, values, allowed in (("--agent-types", self.agent_types, AGENT_TYPES),
                                      ("--sims", self.sims, tuple(BACKENDS))):  # fmt: skip
            for value in values:
                if value not in allowed:
                    raise ValueError(f"{flag} {value}: unknown; allowed: {', '.join(allowed)}")
        for flag, values in (("--controllers", self.controllers), ("--agent-types", self.agent_types),
                             ("--sims", self.sims), ("--seeds", self.seeds)):  # fmt: skip
            if not values:
                raise ValueError(f"{flag}: give at least one")
            if len(set(values)) != len(values):
                raise ValueError(f"{flag}: a value is given twice; each counts once")
        for controller in self.controllers:
            sweep_controllers.controller(controller)  # refuses unknown and not-built ones
        for flag, value in (("--episodes", self.episodes), ("--mujoco-episodes", self.mujoco_episodes),
                            ("--agents", self.n_agents), ("--steps", self.steps),
                            ("--transitions", self.transitions), ("--minibatches", self.minibatches)):
            if value is not None and value < 1:
                raise ValueError(f"{flag} {value}: must be a whole number >= 1")
        if self.shipped and (self.transitions is not None or self.minibatches is not None):
            raise ValueError("--shipped evaluates the shipped checkpoints: --transitions/--minibatches do not apply")

    def cells(self) -> list[Cell]:
        """Every cell, controllers outermost, seeds innermost."""
        return [Cell(c, t, s, seed) for c in self.controllers for t in self.agent_types for s in self.sims
                for seed in self.seeds]  # fmt: skip

    @property
    def budget(self) -> TrainBudget:
        return TrainBudget(self.transitions, self.minibatches, self.shipped)

    @property
    def spec(self) -> EvalSpec:
        """The evaluation of a kinematic cell (and of a MuJoCo one without ``mujoco_episodes``)."""
        return EvalSpec(self.episodes, self.n_agents, self.steps, self.gating)

    def spec_for(self, sim: str) -> EvalSpec:
        """The evaluation of a cell on ``sim``."""
        if sim == "mujoco" and self.mujoco_episodes is not None:
            return replace(self.spec, episodes=self.mujoco_episodes)
        return self.spec

    def cell_settings(self) -> dict[str, Any]:
        """What a cell's result depends on besides its own four names: a file resumed must match
        (a file written without ``mujoco_episodes`` holds no ``evaluation_mujoco``)."""
        settings = {"budget": asdict(self.budget), "evaluation": asdict(self.spec)}
        if self.mujoco_episodes is not None:
            settings["evaluation_mujoco"] = asdict(self.spec_for("mujoco"))
        return settings

    def to_dict(self) -> dict[str, Any]:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


def run_cell(entry: SweepController, cell: Cell, budget: TrainBudget, spec: EvalSpec,
             keep_checkpoint: bool) -> dict[str, Any]:
    """Train and evaluate one cell (the body of its Ray task): its row, plus ``checkpoint_bytes``
    when ``keep_checkpoint``. Runs on one torch thread (BENCHMARKS.md: a second one only contends)."""
    import torch

    import nlswarm_mj

    torch.set_num_threads(1)
    cpu = time.process_time()
    trained = entry.train(cell.agent_type, cell.sim, cell.seed, budget)
    start, cpu_trained = time.perf_counter(), time.process_time()
    result = entry.evaluate(trained, cell.agent_type, cell.sim, cell.seed, spec)
    row = {
        **_names(cell), "status": "ok",
        "train": {"wall_time_s": trained.wall_time_s, "env_samples": trained.env_samples, **trained.details},
        "eval": result.as_dict(), "eval_wall_time_s": time.perf_counter() - start,
        "cpu_time_s": {"train": cpu_trained - cpu, "eval": time.process_time() - cpu_trained},  # the worker's own
        "samples": result.samples,
        "worker": {"host": socket.gethostname(), "package": str(Path(nlswarm_mj.__file__).parent)},
    }  # fmt: skip
    if keep_checkpoint:
        row["checkpoint_bytes"] = trained.checkpoint
    return row


def _names(cell: Cell) -> dict[str, Any]:
    return {"key": cell.key, **asdict(cell)}


def failed_row(cell: Cell, error: BaseException) -> dict[str, Any]:
    """The row of a cell whose task raised or whose worker died: the error on one line."""
    cause = getattr(error, "cause", None) or error  # a RayTaskError carries the task's own exception
    lines = str(cause).strip().splitlines() or [""]
    return {**_names(cell), "status": "failed", "error": f"{type(cause).__name__}: {lines[0]}"[:500]}


def load_previous(path: str | os.PathLike[str], config: SweepConfig) -> dict[str, dict]:
    """The rows of an earlier run of this sweep in ``path`` (none if there is no file).

    Raises:
        ValueError: the file is not a sweep's JSON, or its per-cell settings differ from ``config``'s.
    """
    target = Path(path)
    if not target.exists():
        return {}
    try:
        data = json.loads(target.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ValueError(f"--json {str(path)!r} exists but is not readable JSON ({err}); give another path") from None
    if not isinstance(data, dict) or data.get("kind") != "nlswarm-sweep" or not isinstance(data.get("cells"), list):
        raise ValueError(f"--json {str(path)!r} exists and is not an nlswarm sweep's results; give another path")
    if data.get("cell_settings") != config.cell_settings():
        raise ValueError(f"--json {str(path)!r} holds a sweep with other per-cell settings "
                         f"({data.get('cell_settings')}); rerun with the same flags or give another path")
    return {row["key"]: row for row in data["cells"] if isinstance(row, dict) and "key" in row}


def import_ray():
    """Ray, or a one-line error saying how to install it."""
    try:
        import ray
    except ImportError:
        raise RuntimeError(f"nlswarm sweep needs Ray, which is not installed: {RAY_INSTALL}") from None
    return ray


def start_ray(ray, address: str | None, num_cpus: int | None) -> bool:
    """Join ``address``'s cluster, or start a local Ray on ``num_cpus`` cores (default: all of
    this machine's), unless Ray is already running in this process. Returns whether it started
    one (and so must shut it down)."""
    if ray.is_initialized():
        return False
    if address:
        try:
            ray.init(address=address, logging_level="WARNING", log_to_driver=False)
        except (ConnectionError, RuntimeError, ValueError) as err:
            first = (str(err).strip().splitlines() or [""])[0]
            raise RuntimeError(f"--address {address}: cannot join a Ray cluster there ({first})") from None
    else:
        # fresh workers import the package from this checkout (not from another copy on the path)
        path = os.pathsep.join(p for p in (str(REPO_ROOT), os.environ.get("PYTHONPATH", "")) if p)
        ray.init(num_cpus=num_cpus or os.cpu_count(), include_dashboard=False, logging_level="WARNING",
                 log_to_driver=False, object_store_memory=LOCAL_OBJECT_STORE_BYTES,
                 runtime_env={"env_vars": {"PYTHONPATH": path, "OMP_NUM_THREADS": "1"}})
    return True


Write = Callable[[dict[str, Any]], None]


def run_sweep(config: SweepConfig, json_path: str | os.PathLike[str], write: Write, *,
              address: str | None = None, num_cpus: int | None = None,
              checkpoints: str | os.PathLike[str] | None = None,
              controllers: Mapping[str, SweepController] | None = None,
              progress: bool = True) -> dict[str, Any]:
    """Run the cells of ``config`` that ``json_path`` does not hold as done, one Ray task each.

    Args:
        config: the grid.
        json_path: the results file: read to resume, rewritten (by ``write``) after every cell.
        write: writes the payload to ``json_path`` atomically.
        address: a Ray cluster to join; None starts a local Ray.
        num_cpus: cores of the local Ray (None: all of this machine's).
        checkpoints: a folder to write each trained cell's checkpoint into (None: not kept).
        controllers: the registry (default: ``sweep_controllers.CONTROLLERS``).
        progress: a progress bar over the cells, on stderr.

    Returns:
        The payload written last; ``payload["run"]`` says which cells ran, were skipped, failed.
    """
    from tqdm import tqdm

    from nlswarm_mj.app.sweep_report import payload_for

    registry = dict(sweep_controllers.CONTROLLERS if controllers is None else controllers)
    rows = load_previous(json_path, config)
    cells = config.cells()
    todo = [c for c in cells if rows.get(c.key, {}).get("status") != "ok"]
    folder = None if checkpoints is None else Path(checkpoints)
    if folder is not None and not folder.is_dir():
        raise ValueError(f"--checkpoints {str(folder)!r} is not an existing folder")
    ray = import_ray()
    started = start_ray(ray, address, num_cpus)
    ran: list[str] = []
    try:
        engine = {"engine": "ray", "ray_version": ray.__version__,
                  "cluster_cpus": int(ray.cluster_resources().get("CPU", 0)), "address": address or "local"}
        task = ray.remote(num_cpus=1)(run_cell)
        pending = {task.remote(registry[c.controller], c, config.budget, config.spec_for(c.sim), folder is not None): c
                   for c in todo}  # fmt: skip
        bar = tqdm(total=len(cells), initial=len(cells) - len(todo), unit="cell", desc="sweep", disable=not progress)
        payload = payload_for(config, rows, engine, ran)
        if not todo:
            write(payload)
        while pending:
            (ref,), _ = ray.wait(list(pending), num_returns=1)
            cell = pending.pop(ref)
            try:
                row = ray.get(ref)
            except Exception as err:  # the task raised or its worker died: this cell only
                row = failed_row(cell, err)
            blob = row.pop("checkpoint_bytes", None)
            if blob is not None:
                row["train"]["saved"] = str(write_bytes_atomic(folder / f"{cell.key.replace('/', '-')}.safetensors", blob))
            rows[cell.key] = json.loads(json.dumps(row))  # as the file holds it (tuples as lists), resumed or not
            ran.append(cell.key)
            payload = payload_for(config, rows, engine, ran)
            write(payload)
            bar.update(1)
            bar.set_postfix(failed=len(payload["run"]["failed"]))
        bar.close()
    finally:
        if started:
            ray.shutdown()
    return payload


def write_bytes_atomic(path: Path, blob: bytes) -> Path:
    """Write ``blob`` atomically (temp file, then rename)."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(blob)
    os.replace(tmp, path)
    return path


def grid(cells: Sequence[Cell]) -> dict[tuple[str, str, str], list[Cell]]:
    """Cells by pooled row, in order."""
    groups: dict[tuple[str, str, str], list[Cell]] = {}
    for cell in cells:
        groups.setdefault(cell.group, []).append(cell)
    return groups
