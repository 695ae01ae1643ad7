"""Train a CML for one agent type on one simulator, save it, load it back as a controller.

The source paper's recipe: many robots explore at once with random actions (gating off), every
transition goes to one shared replay buffer, minibatches update the CML, and every
``eval_every`` minibatches a short evaluation episode toward random targets measures the mean
final distance; early stopping keeps the best weights by that measure (``cml.train``).

A checkpoint holds the CML's weights, the graph the exploration revealed (for the shortest-path
reference), the code-successor table (for lookahead) and, as metadata, everything needed to
rebuild the same world, discretiser, coding and planner.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch

from cml import CognitiveMapLearner, ReplayBuffer, action_successors
from cml.checkpoint import CheckpointError, load_checkpoint, read_metadata, save_checkpoint
from cml.encoded import EncodedCML
from cml.population import PopulationCML
from cml.reference import graph_from_transitions
from cml.train import TrainConfig, TrainLog, train
from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.agents import AGENT_TYPES
from nlswarm_mj.sim.backends import BACKENDS
from nlswarm_mj.sim.world import Obstacle
from nlswarm_mj.control.controller import CMLController, PlannerOptions
from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.sim.env import parallel_env
from nlswarm_mj.app.evaluation import evaluate
from nlswarm_mj.app.exploration import Transitions, explore
from nlswarm_mj.app.standing_robots import reference_arguments
from nlswarm_mj.control.factored_observation import OBSERVATIONS, factored_features
from nlswarm_mj.control.pose_observation import pose_features

CHECKPOINT_DIR = Path(__file__).resolve().parent.parent / "checkpoints"
"""Where the shipped default checkpoints live (package data)."""

DEFAULT_ARENA = 10.0
"""The arena (m) the shipped controllers cover."""


@dataclass(frozen=True)
class LearnConfig:
    """One training run of a CML controller on a simulator."""

    agent_type: str = "holonomic"
    """Robot type to learn: holonomic, tank or bicycle."""
    sim: str = "kinematic"
    """Simulator to learn on: mujoco or kinematic."""
    seed: int = 0
    """Seeds exploration, minibatch sampling, the CML's initial weights and the evaluations."""
    arena_size: float = 10.0
    """Arena side (m)."""
    cell_size: float = 0.5
    """Side of a position cell of the graph (m)."""
    n_headings: int = 8
    """Heading bins of the graph (tank, bicycle)."""
    n_steer: int = 1
    """Steering bins of the graph (bicycle)."""
    coding: str = "plain"
    """Action coding: plain (the paper) or heading (heading-conditioned codes)."""
    explore_agents: int = 20
    """Robots exploring at once."""
    n_transitions: int = 30000
    """Graph edges to collect before training."""
    batch_size: int = 256
    """Transitions per minibatch (on a 20×20 grid, 4000 minibatches of 256 at λ=0.1 reach 100 %
    greedy success where 3000 of 64 reach ~50 %: the map converges like diffusion, slowly)."""
    n_minibatches: int = 6000
    """Most minibatches."""
    eval_every: int = 500
    """Minibatches between evaluations."""
    patience: int = 6
    """Evaluations without improvement before stopping early."""
    tie_tolerance: float = 0.05
    """Later models within this relative margin of the best evaluation replace it (cml.train.TrainConfig)."""
    dim: int = 512
    """Latent dimension of the CML."""
    lr: float = 0.3
    """λ_q = λ_v of the delta rules. Above the CML's 0.1 default: a 20×20 map stretches to unit steps
    like diffusion (∝ side² / λ updates per column); at 0.1 adjacent cells were still 0.2 apart after
    early stopping and greedy loops appeared, at 0.3 they are 0.5 apart after 6000 minibatches."""
    eval_agents: int = 10
    """Robots in each training-time evaluation episode."""
    eval_steps: int = 300
    """Control periods of a training-time evaluation episode."""
    eval_episodes: int = 2
    """Evaluation episodes each time."""
    planner: PlannerOptions = field(default_factory=PlannerOptions)
    """How the controller plans (used for the evaluations and saved as its default)."""
    observation: str = "onehot"
    """The CML's observation of a node while it learns: ``onehot`` (the paper), ``factored``
    (x column, y row and heading units, ``nlswarm_mj.control.factored_observation``) or ``pose`` (the
    node's pose under a fixed random encoding, only W_v learned: ``cml.encoded``, for robots that
    cannot turn in place). The checkpoint holds the resulting W_q, so planning is unchanged."""
    heading_weight: float = 1.0
    """With ``observation="pose"``: latent distance (cells) between adjacent heading bins."""
    explore_align: bool = False
    """Explore with aligned turns and drives (``explore(align=True)``), as an aligned controller acts."""
    obstacles: tuple[tuple[float, ...], ...] = ()
    """Box obstacles of the world it learns in, as ``Obstacle`` fields (x, y[, half_x, half_y]) in m
    (empty = the paper's open arena). Exploration then reveals no edges through them, so the
    learned map bends around them; the checkpoint's own evaluations use the same world."""

    successor_fraction: float = 0.05
    """Share of a code's transitions that must end where another code was used for lookahead to let
    that code follow it (``cml.action_successors``): rare physical slips (a drive that ends one
    heading bin over) otherwise let lookahead imagine free turns (MuJoCo tanks: 97 % / ratio 1.74
    with every seen successor, 100 % / 1.29 with this threshold)."""
    warm_start: str | None = None
    """A controller checkpoint whose weights the CML starts from instead of random ones (same
    agent type, lattice, coding, observation code and dim), e.g. a map learned on the kinematic
    baseline fine-tuned on MuJoCo experience. None = the paper's random initialisation."""

    def __post_init__(self) -> None:
        if self.agent_type not in AGENT_TYPES:
            raise ValueError(f"unknown agent type {self.agent_type!r}; allowed: {', '.join(AGENT_TYPES)}")
        if self.sim not in BACKENDS:
            raise ValueError(f"unknown simulator {self.sim!r}; allowed: {', '.join(BACKENDS)}")
        if self.observation not in OBSERVATIONS:
            raise ValueError(f"unknown observation code {self.observation!r}; allowed: {', '.join(OBSERVATIONS)}")

    def discretiser(self) -> Discretiser:
        """The graph's node layout."""
        return Discretiser(self.agent_type, self.arena_size, self.cell_size, self.n_headings, self.n_steer)

    def env_kwargs(self) -> dict[str, Any]:
        """The world shared by exploration, evaluation and later use of the checkpoint."""
        kwargs: dict[str, Any] = {"agent_types": self.agent_type, "backend": self.sim, "arena_size": self.arena_size}
        if self.obstacles:
            kwargs["obstacles"] = tuple(Obstacle(*o) for o in self.obstacles)
        return kwargs

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (stored in the checkpoint)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> LearnConfig:
        """Inverse of :meth:`to_dict`; unknown keys are refused."""
        refuse_unknown(cls, data, "training settings")
        data = dict(data)
        if isinstance(data.get("planner"), dict):
            data["planner"] = PlannerOptions(**data["planner"])
        if "obstacles" in data:  # JSON lists back to tuples (the dataclass is frozen and hashable)
            data["obstacles"] = tuple(tuple(float(v) for v in o) for o in data["obstacles"])
        return cls(**data)


def refuse_unknown(cls: type, data: dict[str, Any], what: str) -> None:
    """Raise ValueError naming the keys of ``data`` that are no field of the dataclass ``cls``."""
    known = {f.name for f in fields(cls)}
    unknown = set(data) - known
    if unknown:
        raise ValueError(f"unknown {what} {sorted(unknown)}; allowed: {sorted(known)}")


@dataclass
class Trained:
    """A trained controller and what it was trained from."""

    controller: CMLController
    config: LearnConfig
    graph: np.ndarray
    """(n_nodes, n_motion) next node per env motion action, −1 = never seen."""
    log: TrainLog | None = None
    transitions: int = 0
    explore_steps: int = 0

    def with_options(self, options: PlannerOptions) -> Trained:
        """The same trained map planning with other options (no file is read again)."""
        c = self.controller
        if options == c.options:
            return self
        return replace(self, controller=CMLController(c.model, c.coding, options, c.planner_successors))

    def evaluate(self, *, episodes: int, seed: int, n_agents: int = 10, max_steps: int = 400,
                 gating: bool = False, obstacles: tuple | None = (), options: PlannerOptions | None = None,
                 world: dict[str, Any] | None = None):
        """Run ``nlswarm_mj.app.evaluation.evaluate`` for this controller in its own world.

        ``obstacles=None`` evaluates among the obstacles it was trained with (``LearnConfig.obstacles``);
        ``world`` adds env arguments, e.g. the gate's ``clearance`` and ``gate_cone``.
        """
        controller = self.controller if options is None else self.with_options(options).controller
        cfg = self.config
        extra, world = world, cfg.env_kwargs()
        if obstacles is not None:
            world["obstacles"] = obstacles
        world = {**world, **(extra or {})}
        env = parallel_env(**world, n_agents=n_agents, gating=gating, max_cycles=max_steps)
        standing = reference_arguments(controller.discretiser.centres(), env.config.agent_radius, world, gating)
        try:
            return evaluate(env, controller.act, episodes=episodes, seed=seed, max_steps=max_steps,
                            cell_size=cfg.cell_size, node_of=controller.discretiser.nodes,
                            goal_nodes_of=controller.goal_nodes, graph=self.graph, reset=controller.reset,
                            **standing)
        finally:
            env.close()


def explore_for(config: LearnConfig, progress: bool = False) -> Transitions:
    """The exploration :func:`learn` runs for ``config`` (its world, discretiser, seed and size)."""
    coding = ActionCoding(config.coding, config.discretiser())
    env = parallel_env(**config.env_kwargs(), n_agents=config.explore_agents, gating=False, max_cycles=300)
    try:
        return explore(env, coding, config.n_transitions, seed=config.seed, progress=progress,
                       align=config.explore_align)
    finally:
        env.close()


def learn(config: LearnConfig, progress: bool = True, transitions: Transitions | None = None) -> Trained:
    """Explore, train and early-stop a CML controller as the source paper does.

    Args:
        config: the run's settings.
        progress: show progress bars.
        transitions: edges explored before with the same world, discretiser and seed (e.g. by
            :func:`explore_for`), to compare codings or observation codes on the same data.
    """
    disc = config.discretiser()
    coding = ActionCoding(config.coding, disc)
    start_weights = _warm_start_weights(config) if config.warm_start else None  # refused before exploring
    data = explore_for(config, progress) if transitions is None else transitions
    codes = coding.codes(data.nodes, data.actions)
    buffer = ReplayBuffer(len(data), seed=config.seed)
    buffer.add(data.nodes, codes, data.next_nodes)
    successors = action_successors(data.nodes, codes, data.next_nodes, coding.n_codes, config.successor_fraction)
    train_cfg, model = new_model(config, disc, coding.n_codes)
    if start_weights is not None:
        model.load_state_dict(start_weights)
    controller = CMLController(model, coding, config.planner, successors)
    with training_evaluation(config, controller) as evaluate_now:
        log = train(model, buffer, evaluate_now, train_cfg, progress=progress)
    graph = graph_from_transitions(data.nodes, data.actions, data.next_nodes, disc.n_nodes, coding.n_motion)
    return Trained(controller, config, graph, log, len(data), data.control_steps)


def new_model(config: LearnConfig, disc: Discretiser, n_codes: int) -> tuple[TrainConfig, CognitiveMapLearner]:
    """The training settings and the untrained CML of ``config`` over ``disc``'s nodes with ``n_codes`` codes
    (its observation code decides the model class: one-hot, factored population code or fixed pose code)."""
    train_cfg = TrainConfig(batch_size=config.batch_size, n_minibatches=config.n_minibatches,
                            eval_every=config.eval_every, patience=config.patience,
                            tie_tolerance=config.tie_tolerance, dim=config.dim,
                            lr_q=config.lr, lr_v=config.lr, seed=config.seed)
    if config.observation == "pose":  # fixed encoding, eq. 3 only, action steps keep their length
        model = EncodedCML(pose_features(disc, config.heading_weight), n_codes, config.dim, config.lr,
                           config.lr, seed=config.seed, normalise_actions=False)
        return replace(train_cfg, normalise_actions=False), model
    if config.observation == "factored":
        return train_cfg, PopulationCML(factored_features(disc), n_codes, config.dim, config.lr, config.lr,
                                        seed=config.seed, normalise_actions=train_cfg.normalise_actions)
    return train_cfg, train_cfg.new_model(disc.n_nodes, n_codes)


@contextmanager
def training_evaluation(config: LearnConfig, controller: Any) -> Iterator[Callable[[Any], dict]]:
    """The ``evaluate`` that ``cml.train.train`` calls: ``config.eval_episodes`` episodes of
    ``controller`` (anything with ``act`` and ``reset``) toward random targets in its world, gating off."""
    env = parallel_env(**config.env_kwargs(), n_agents=config.eval_agents, gating=False,
                       max_cycles=config.eval_steps)

    def evaluate_now(_model: Any) -> dict:
        result = evaluate(env, controller.act, episodes=config.eval_episodes, seed=config.seed + 1,
                          max_steps=config.eval_steps, cell_size=config.cell_size, reset=controller.reset)
        return result.as_dict()

    try:
        yield evaluate_now
    finally:
        env.close()


WARM_START_MATCH = ("agent_type", "arena_size", "cell_size", "n_headings", "n_steer", "coding", "observation", "dim")
"""Settings a warm-start checkpoint must share with the run it starts (they fix the weights' shapes and meaning)."""


def _warm_start_weights(config: LearnConfig) -> dict[str, torch.Tensor]:
    """The weights of ``config.warm_start`` (see ``LearnConfig.warm_start``), checked against ``config``.

    Raises:
        FileNotFoundError: no such file.
        CheckpointError: not a controller checkpoint, or one learned with other settings.
    """
    path = config.warm_start
    ckpt = load_checkpoint(path)
    learned = ckpt.metadata.get("learn")
    if ckpt.metadata.get("kind") != "nlswarm-controller" or not isinstance(learned, dict):
        raise CheckpointError(f"warm start {path}: not an nlswarm controller checkpoint")
    match = WARM_START_MATCH + (("heading_weight",) if config.observation == "pose" else ())  # it fixes W_q
    differ = {k: (learned.get(k), getattr(config, k)) for k in match if learned.get(k) != getattr(config, k)}
    if differ:
        raise CheckpointError(f"warm start {path} was learned with other settings (checkpoint, this run): {differ}")
    weights = {**ckpt.tensors, **ckpt.model.state_dict()}
    if config.observation == "factored" and "W_f" not in weights:
        raise CheckpointError(f"warm start {path} holds no W_f, which a factored observation needs")
    return weights


def set_planner(path: str | Path, options: PlannerOptions) -> Path:
    """Rewrite a controller checkpoint's default planner options, weights and log untouched (atomically);
    a hierarchical checkpoint's are its fine level's (``hierarchy.learn.planner``)."""
    ckpt = load_checkpoint(path)
    metadata = dict(ckpt.metadata)
    if metadata.get("kind") == "nlswarm-controller" and "learn" in metadata:
        metadata["learn"] = {**metadata["learn"], "planner": asdict(options)}
    elif metadata.get("kind") == "nlswarm-hierarchical-controller" and "learn" in metadata.get("hierarchy", {}):
        hierarchy = metadata["hierarchy"]
        metadata["hierarchy"] = {**hierarchy, "learn": {**hierarchy["learn"], "planner": asdict(options)}}
    else:
        raise CheckpointError(f"{path} is not an nlswarm controller checkpoint")
    return save_checkpoint(path, ckpt.model, metadata, ckpt.tensors)


def save(trained: Trained, path: str | Path) -> Path:
    """Write a checkpoint atomically (see ``cml.checkpoint``)."""
    path = Path(path)
    if not path.parent.is_dir():
        raise ValueError(f"cannot write checkpoint {str(path)!r}: folder {str(path.parent)!r} does not exist")
    log = trained.log
    metadata = {
        "kind": "nlswarm-controller",
        "learn": trained.config.to_dict(),
        "coding": trained.controller.coding.kind,
        "transitions": trained.transitions,
        "explore_steps": trained.explore_steps,
        "train": None if log is None else {
            "best_minibatch": log.best_minibatch, "best_distance": log.best_distance,
            "stopped_early": log.stopped_early, "wall_time_s": log.wall_time_s,
            "minibatches": len(log.prediction_error),
        },
    }
    tensors = {
        "graph": torch.as_tensor(trained.graph, dtype=torch.int32),
        "successors": torch.as_tensor(trained.controller.planner_successors, dtype=torch.uint8),
    }
    return save_checkpoint(path, trained.controller.model, metadata, tensors)


def load(path: str | Path, options: PlannerOptions | None = None) -> Trained:
    """Read a checkpoint back into a controller (no code in the file is executed).

    Args:
        path: the checkpoint file.
        options: planner options to use instead of the ones it was trained with.

    Raises:
        FileNotFoundError: no such file.
        CheckpointError: not a usable nlswarm controller checkpoint.
    """
    ckpt = load_checkpoint(path)
    meta = ckpt.metadata
    if meta.get("kind") != "nlswarm-controller" or "learn" not in meta:
        raise CheckpointError(f"{path} is a CML checkpoint but not an nlswarm controller (no training settings)")
    try:
        config = LearnConfig.from_dict(meta["learn"])
        coding = ActionCoding(config.coding, config.discretiser())
        graph = ckpt.tensors["graph"].numpy().astype(np.int64)
        successors = ckpt.tensors["successors"].numpy().astype(bool)
        controller = CMLController(ckpt.model, coding, options or config.planner, successors)
    except (KeyError, ValueError, TypeError) as err:
        raise CheckpointError(f"{path}: inconsistent controller checkpoint: {err}") from err
    return Trained(controller, config, graph, None, int(meta.get("transitions", 0)), int(meta.get("explore_steps", 0)))


def arena_exploration(config: LearnConfig, arena_size: float) -> dict[str, int]:
    """A flat map's exploration for another arena: ``config``'s scaled with the area, so that each
    cell is seen about as often (a 30 m arena has 9× the cells of a 10 m one: 9× the transitions,
    from 9× the robots, which keeps the wall time of exploration per transition unchanged). A
    hierarchical map needs no scaling: its window map's size does not depend on the arena."""
    area = (arena_size / config.arena_size) ** 2
    return {"n_transitions": round(config.n_transitions * area), "explore_agents": max(1, round(config.explore_agents * area))}


def default_checkpoint(agent_type: str, sim: str, arena_size: float = DEFAULT_ARENA) -> Path:
    """Path of the default checkpoint for this robot type, simulator and arena (it may not exist).

    The default arena's are the shipped ones; another arena's sit beside them with the side in the
    name (``holonomic-kinematic-arena30m.safetensors``), written there by ``nlswarm train --arena``.
    """
    if arena_size == DEFAULT_ARENA:
        return CHECKPOINT_DIR / f"{agent_type}-{sim}.safetensors"
    return CHECKPOINT_DIR / f"{agent_type}-{sim}-arena{arena_size:g}m.safetensors"


def train_command(agent_type: str, sim: str, arena_size: float = DEFAULT_ARENA) -> str:
    """The ``nlswarm train`` command that writes ``default_checkpoint(agent_type, sim, arena_size)``
    (hierarchical beyond the default arena: it scales, a flat map does not)."""
    arena = "" if arena_size == DEFAULT_ARENA else f" --arena {arena_size:g} --hierarchical"
    return f"nlswarm train --agent-type {agent_type} --sim {sim}{arena}"


def shipped_recipe(agent_type: str, sim: str) -> LearnConfig:
    """How the shipped controller for this type and simulator was trained (its checkpoint's
    settings: lattice, coding, observation code, budget, planner), without its warm start; the
    defaults where none is shipped. ``nlswarm train`` starts from it, so a controller trained for
    another arena or seed learns and plans as the shipped one does."""
    path = default_checkpoint(agent_type, sim)
    if not path.is_file():
        return LearnConfig(agent_type=agent_type, sim=sim)
    return replace(LearnConfig.from_dict(read_metadata(path)["learn"]), warm_start=None)


def shipped_stages(agent_type: str, sim: str, _after: tuple[str, ...] = ()) -> list[LearnConfig]:
    """The recipes that made the shipped controller for this type and simulator, first to last,
    each without its warm start: :func:`shipped_recipe`, preceded by the stages of the shipped
    checkpoint it was warm-started from when that is another shipped default (the MuJoCo tank:
    the kinematic tank's map, fine-tuned on MuJoCo). A warm start from any other file is not
    followed: it cannot be retrained from a recipe, so that stage starts from random weights."""
    stages = [shipped_recipe(agent_type, sim)]
    path = default_checkpoint(agent_type, sim)
    start = read_metadata(path)["learn"].get("warm_start") if path.is_file() else None
    for other in BACKENDS:
        if other not in (sim, *_after) and start and Path(start).name == default_checkpoint(agent_type, other).name:
            return shipped_stages(agent_type, other, (*_after, sim)) + stages
    return stages


def refuse_other_arena(trained: Any, path: str | Path, arena_size: float) -> None:
    """A controller (CML, hierarchical or RL) drives the arena it was trained for: another is refused
    with the command that trains one for it.

    Raises:
        ValueError: ``trained`` covers another arena than ``arena_size``.
    """
    covered = trained.config.arena_size
    if covered != arena_size:
        kind = trained.config.agent_type
        raise ValueError(f"the {kind} controller {str(path)!r} covers a {covered:g} m arena, not --arena "
                         f"{arena_size:g}; train one for it with: {train_command(kind, trained.config.sim, arena_size)}")


def load_default(agent_type: str, sim: str, options: PlannerOptions | None = None,
                 arena_size: float = DEFAULT_ARENA) -> Trained:
    """The default controller for this type, simulator and arena (the shipped one for 10 m).

    Raises:
        FileNotFoundError: none is there; the message gives the command that trains one.
    """
    path = default_checkpoint(agent_type, sim, arena_size)
    if not path.is_file():
        where = "" if arena_size == DEFAULT_ARENA else f" in a {arena_size:g} m arena"
        raise FileNotFoundError(
            f"no trained controller for {agent_type} robots on the {sim} simulator{where} ({path} is missing); "
            f"train one with: {train_command(agent_type, sim, arena_size)}"
        )
    from nlswarm_mj.app.hierarchical_training import load_controller  # it builds on this module

    return load_controller(path, arena_size, options)
