"""The controllers a sweep can compare: one registry entry per controller.

A sweep cell is (controller, agent type, simulator, seed). The engine (``nlswarm_mj.app.sweep``)
knows nothing of how a controller learns; it asks the cell's entry two things, inside one Ray task:

- ``train(agent_type, sim, seed, budget) -> TrainedCell``: learn a controller for that robot type
  on that simulator from that seed (or take a shipped one when ``budget.shipped``), returning the
  checkpoint as bytes (so it can travel back to the driver from any machine of a cluster), the
  training wall time and the environment samples it consumed;
- ``evaluate(trained, agent_type, sim, seed, spec) -> EvalResult``: the figures of
  ``nlswarm evaluate`` (success, final distance, path-length ratio, collisions, stuck, time to
  target) of that checkpoint, on episodes drawn from that seed.

An entry is a small frozen object that Ray sends to the worker with the task, so its module must
be importable on every worker (it is, when the package is installed there). To plug a controller
in, add it to :data:`CONTROLLERS` (``cml`` and ``rl`` are there).
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Protocol

from nlswarm_mj.app.evaluation import EvalResult


@dataclass(frozen=True)
class TrainBudget:
    """How much a cell may learn (None: the controller's own recipe decides)."""

    transitions: int | None = None
    """Environment transitions to explore / collect."""
    minibatches: int | None = None
    """Most optimisation steps."""
    shipped: bool = False
    """Use the controller's shipped checkpoint for the type and simulator instead of training."""


@dataclass(frozen=True)
class EvalSpec:
    """The evaluation of one cell (the flags of ``nlswarm evaluate``)."""

    episodes: int = 10
    n_agents: int = 10
    max_steps: int = 400
    gating: bool = False


@dataclass(frozen=True)
class TrainedCell:
    """What training one cell produced."""

    checkpoint: bytes
    """The controller, in the controller's own checkpoint format."""
    wall_time_s: float | None
    """Seconds from the first environment step to the finished checkpoint (None: shipped)."""
    env_samples: int | None
    """Robot-transitions of the environment the learner learned from (None: shipped)."""
    details: dict
    """Controller-specific facts for the JSON (recipe, minibatches, where the checkpoint came from)."""


class SweepController(Protocol):
    """The interface a sweep controller implements (see the module docstring)."""

    name: str

    def train(self, agent_type: str, sim: str, seed: int, budget: TrainBudget) -> TrainedCell: ...

    def evaluate(self, trained: TrainedCell, agent_type: str, sim: str, seed: int, spec: EvalSpec) -> EvalResult: ...


@dataclass(frozen=True)
class CMLSweepController:
    """The Cognitive Map Learner, trained per cell the way the shipped checkpoint was made.

    The recipe (lattice, coding, observation code, budget, planner) is the one the shipped
    checkpoint for that type and simulator was trained with, with the cell's seed. Where the
    shipped checkpoint was fine-tuned from another shipped one (the MuJoCo tank: the kinematic
    map, fine-tuned on MuJoCo), the cell trains that one first from random weights with its own
    recipe and fine-tunes it the same way (``training.shipped_stages``); wall time and samples count
    every stage. Otherwise it starts from random weights: a sweep measures what training costs.
    """

    name: str = "cml"

    def stages(self, agent_type: str, sim: str, seed: int, budget: TrainBudget) -> list:
        """The ``LearnConfig`` of each stage a cell trains, first to last (the budget applies to each)."""
        from nlswarm_mj.app.training import shipped_stages

        changes: dict[str, Any] = {"seed": seed}
        if budget.transitions is not None:
            changes["n_transitions"] = budget.transitions
        if budget.minibatches is not None:
            changes["n_minibatches"] = budget.minibatches
        return [replace(stage, **changes) for stage in shipped_stages(agent_type, sim)]

    def recipe(self, agent_type: str, sim: str, seed: int, budget: TrainBudget):
        """The ``LearnConfig`` of the cell's last stage: the one its checkpoint plans with."""
        return self.stages(agent_type, sim, seed, budget)[-1]

    def train(self, agent_type: str, sim: str, seed: int, budget: TrainBudget) -> TrainedCell:
        from nlswarm_mj.app import training

        if budget.shipped:
            training.load_default(agent_type, sim)  # none shipped: says how to train one
            path = training.default_checkpoint(agent_type, sim)
            return TrainedCell(path.read_bytes(), None, None, {"checkpoint": f"shipped {path.name}"})
        stages, done = self.stages(agent_type, sim, seed, budget), []
        start = time.perf_counter()
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "cell.safetensors"
            for config in stages:
                began = time.perf_counter()
                trained = training.learn(replace(config, warm_start=str(path) if done else None), progress=False)
                if done:  # the checkpoint names its warm start, not a temporary file
                    config = replace(config, warm_start=f"trained in this cell ({done[-1]['sim']})")
                    trained = replace(trained, config=config)
                training.save(trained, path)
                done.append(_stage_facts(config, trained, time.perf_counter() - began))
            wall = time.perf_counter() - start
            blob = path.read_bytes()
        last = done[-1]
        return TrainedCell(blob, wall, sum(s["env_samples"] for s in done), {
            "checkpoint": "trained in this cell", "recipe": config.to_dict(),
            **{k: last[k] for k in ("transitions", "minibatches", "best_minibatch", "training_evaluations",
                                    "minibatch_loop_s")},
            "trained_on": ", then fine-tuned on ".join(s["sim"] for s in done), "stages": done,
        })  # fmt: skip

    def evaluate(self, trained: TrainedCell, agent_type: str, sim: str, seed: int, spec: EvalSpec) -> EvalResult:
        from nlswarm_mj.app import training

        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "cell.safetensors"
            path.write_bytes(trained.checkpoint)
            controller = training.load(path)
        return controller.evaluate(episodes=spec.episodes, seed=seed, n_agents=spec.n_agents,
                                   max_steps=spec.max_steps, gating=spec.gating)


def _stage_facts(config, trained, wall_time_s: float) -> dict[str, Any]:
    """What one CML training stage of a cell used and reached, for the row's ``train.stages``."""
    log = trained.log
    return {"sim": config.sim, "warm_start": config.warm_start,
            "wall_time_s": wall_time_s, "env_samples": trained.explore_steps * config.explore_agents,
            "transitions": trained.transitions, "n_transitions": config.n_transitions, "lr": config.lr,
            "minibatches": len(log.prediction_error), "best_minibatch": log.best_minibatch,
            "training_evaluations": len(log.eval_minibatch), "minibatch_loop_s": log.wall_time_s}


@dataclass(frozen=True)
class RLSweepController:
    """The deep-RL baseline (masked PPO, ``nlswarm_mj.app.rl_training``), trained per cell or shipped.

    Each cell trains with its type's recipe (``rl_training.RLConfig.for_type``). For RL,
    ``budget.transitions`` counts environment samples (robot-periods); without it a cell
    trains for ``budget_s`` seconds. ``budget.minibatches`` (the CML's unit) does not apply. A MuJoCo
    cell spends ``1 - mujoco_share`` of its budget (seconds or samples) training on the batched
    kinematic env, then fine-tunes that policy on MuJoCo with the rest (``rl_training.FINE_TUNE``;
    ``details["trained_on"]`` says so, with each stage's samples and seconds). A shipped MuJoCo
    cell takes the shipped ``<type>-mujoco-rl`` policy when there is one, else the kinematic one.
    """

    name: str = "rl"
    budget_s: float = 60.0
    """Training time of a cell without ``budget.transitions`` (BENCHMARKS.md: 60 s, twice the
    smallest budget at which the holonomic policy saturated), counted on ``budget_clock``."""
    budget_clock: str = "cpu"
    """The worker's CPU time, not wall time: a wall budget gives a cell on a loaded machine fewer
    samples (BENCHMARKS.md, "CML vs deep RL on both simulators": 9 297 where a quiet cell gets ~10x)."""

    mujoco_share: float = 0.5
    """Share of a MuJoCo cell's budget spent fine-tuning on MuJoCo (the rest trains on kinematic)."""

    def train(self, agent_type: str, sim: str, seed: int, budget: TrainBudget) -> TrainedCell:
        from nlswarm_mj.app.rl_checkpoint import from_bytes, shipped_rl_checkpoint, to_bytes
        from nlswarm_mj.app.rl_training import FINE_TUNE, RLConfig, learn_rl

        if budget.shipped:
            shipped = shipped_rl_checkpoint(agent_type, sim)
            if not shipped.is_file():
                shipped = shipped_rl_checkpoint(agent_type, "kinematic")
            if not shipped.is_file():
                raise FileNotFoundError(f"no shipped RL policy for {agent_type} robots ({shipped} is missing); "
                                        f"train one with: nlswarm rl train --agent-type {agent_type} --sim kinematic "
                                        f"--out {shipped}")
            blob = shipped.read_bytes()
            policy = from_bytes(blob, str(shipped))
            return TrainedCell(blob, None, None, {"checkpoint": f"shipped {shipped.name}", "trained_on": policy.config.sim,
                                                  "config": policy.config.to_dict()})
        share = self.mujoco_share if sim == "mujoco" else 0.0

        def part(fraction: float) -> dict[str, Any]:
            if budget.transitions is not None:
                return {"transitions": max(1, round(budget.transitions * fraction)), "budget_s": None}
            return {"budget_s": self.budget_s * fraction, "budget_clock": self.budget_clock}

        config = RLConfig.for_type(agent_type, seed=seed, **part(1.0 - share))
        trained = learn_rl(config, progress=False)
        details: dict[str, Any] = {"checkpoint": "trained in this cell", "trained_on": "kinematic",
                                   "config": config.to_dict(), "minibatches_ignored": budget.minibatches is not None}
        wall, samples = trained.wall_time_s, trained.env_samples
        if share:
            tune = RLConfig.for_type(agent_type, sim="mujoco", seed=seed, warm_start="trained in this cell (kinematic)",
                            **FINE_TUNE, **part(share))
            kinematic = trained
            trained = learn_rl(tune, progress=False, warm_start=kinematic)
            wall, samples = wall + trained.wall_time_s, samples + trained.env_samples
            details.update(trained_on="kinematic, then fine-tuned on mujoco", config=tune.to_dict(),
                           kinematic={"wall_time_s": kinematic.wall_time_s, "env_samples": kinematic.env_samples},
                           mujoco={"wall_time_s": trained.wall_time_s, "env_samples": trained.env_samples})
        return TrainedCell(to_bytes(trained), wall, samples, details)

    def evaluate(self, trained: TrainedCell, agent_type: str, sim: str, seed: int, spec: EvalSpec) -> EvalResult:
        from nlswarm_mj.app.rl_checkpoint import from_bytes

        policy = from_bytes(trained.checkpoint, f"the {agent_type} cell's checkpoint")
        if policy.config.agent_type != agent_type:
            raise ValueError(f"the cell's policy is for {policy.config.agent_type} robots, not {agent_type}")
        return policy.evaluate(episodes=spec.episodes, seed=seed, n_agents=spec.n_agents, max_steps=spec.max_steps,
                               gating=spec.gating, world={"backend": sim})


CONTROLLERS: dict[str, SweepController] = {"cml": CMLSweepController(), "rl": RLSweepController()}
"""The controllers a sweep runs, by ``--controllers`` name."""


def controller(name: str) -> SweepController:
    """The registry entry for ``name``.

    Raises:
        ValueError: an unknown name (the message lists the registered ones).
    """
    if name not in CONTROLLERS:
        raise ValueError(f"--controllers {name}: unknown controller; allowed: {', '.join(CONTROLLERS)}")
    return CONTROLLERS[name]
