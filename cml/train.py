"""The source paper's training loop, simulator-agnostic: replay minibatches, periodic evaluation, early stopping.

Collecting transitions is the caller's job (the simulator bridge lets many agents act randomly
and adds what they saw to one :class:`~cml.replay.ReplayBuffer`, gating off). This loop draws
minibatches, applies the CML's delta rules, and every ``eval_every`` minibatches calls the
caller's ``evaluate`` (episodes toward random targets). The paper saw the evaluation distance jump
around while the prediction error fell smoothly, so the loop keeps a copy of the best weights by
mean final distance and restores them at the end.

For graph worlds, :func:`random_walks` and :func:`graph_evaluator` play the bridge's part.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from tqdm.auto import tqdm

from cml.graphs import GraphWorld, rollout
from cml.model import CognitiveMapLearner
from cml.reference import ShortestPathPolicy
from cml.replay import Batch, ReplayBuffer

Evaluate = Callable[[CognitiveMapLearner], dict]
"""Runs episodes with the model; returns a dict with at least "mean_final_distance" (lower is better)."""


@dataclass(frozen=True)
class TrainConfig:
    """Settings of one training run."""

    batch_size: int = 64
    """Transitions per minibatch (one update of W_q and W_v)."""
    n_minibatches: int = 5000
    """Most minibatches to train for."""
    eval_every: int = 250
    """Minibatches between two evaluations."""
    patience: int = 8
    """Evaluations without a new best before stopping early; 0 = never stop early."""
    tie_tolerance: float = 0.0
    """Relative margin within which a later evaluation ties the best (0 = the paper's strict best).

    The evaluation distance is noisy and saturates (robots stop within an arrive radius), so a
    strict best often keeps an early, still-contracted map. With a tolerance t, a later model whose
    distance is within (1 + t) × best replaces the kept weights (more training, same measured
    quality), and only an improvement beyond the margin resets the patience."""
    dim: int = 512
    """Latent dimension d of the CML."""
    lr_q: float = 0.1
    """λ_q of eq. 4 (dimensionless step size)."""
    lr_v: float = 0.1
    """λ_v of eq. 3 (dimensionless step size)."""
    normalise_actions: bool = True
    """Keep the columns of W_v at unit norm."""
    seed: int = 0
    """Seed of the initial weights."""

    def __post_init__(self) -> None:
        for name in ("batch_size", "n_minibatches", "eval_every", "dim"):
            if getattr(self, name) < 1:
                raise ValueError(f"TrainConfig.{name} must be >= 1, got {getattr(self, name)}")
        if not 0.0 <= self.tie_tolerance < 1.0:
            raise ValueError(f"TrainConfig.tie_tolerance must be in [0, 1), got {self.tie_tolerance}")
        if self.patience < 0:
            raise ValueError(f"TrainConfig.patience must be >= 0, got {self.patience}")

    def new_model(self, n_states: int, n_actions: int, device: str = "cpu") -> CognitiveMapLearner:
        """An untrained CML with this config's dim, learning rates and seed."""
        return CognitiveMapLearner(
            n_states,
            n_actions,
            self.dim,
            self.lr_q,
            self.lr_v,
            seed=self.seed,
            device=device,
            normalise_actions=self.normalise_actions,
        )


@dataclass
class TrainLog:
    """What happened during training: the curves of the paper's Fig. 3 and the evaluation distance."""

    config: dict
    """The TrainConfig used, as a dict."""
    prediction_error: list[float] = field(default_factory=list)
    """Mean ‖s' − ŝ'‖ of each minibatch, before its update (latent units)."""
    eval_minibatch: list[int] = field(default_factory=list)
    """Minibatches done at each evaluation."""
    eval_distance: list[float] = field(default_factory=list)
    """Mean final distance at each evaluation (the evaluator's unit: m for robots, hops for graphs)."""
    eval_metrics: list[dict] = field(default_factory=list)
    """Everything each evaluation returned."""
    best_minibatch: int = 0
    """Minibatch of the kept (best) weights; 0 = the initial weights."""
    best_distance: float = math.inf
    """Lowest mean final distance evaluated: the reference for ties. The kept weights are the
    latest evaluation within ``tie_tolerance`` of it, so theirs is :attr:`kept_distance`."""
    stopped_early: bool = False
    """Whether patience ran out before n_minibatches."""
    wall_time_s: float = 0.0
    """Seconds spent in the loop, evaluations included (s)."""

    @property
    def kept_distance(self) -> float:
        """Mean final distance of the kept weights (inf if none was evaluated)."""
        if self.best_minibatch in self.eval_minibatch:
            return self.eval_distance[self.eval_minibatch.index(self.best_minibatch)]
        return self.best_distance

    def to_dict(self) -> dict:
        """The log as JSON-ready data (inf becomes null)."""
        d = asdict(self)
        d["best_distance"] = None if math.isinf(self.best_distance) else self.best_distance
        return d

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the log as JSON."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=1))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> TrainLog:
        """Read a log written by :meth:`save`."""
        d = json.loads(Path(path).read_text())
        d["best_distance"] = math.inf if d["best_distance"] is None else d["best_distance"]
        return cls(**d)


def train(
    model: CognitiveMapLearner,
    buffer: ReplayBuffer,
    evaluate: Evaluate,
    config: TrainConfig,
    progress: bool = True,
) -> TrainLog:
    """Train ``model`` in place from ``buffer``; on return it holds the best evaluated weights.

    Args:
        model: a CML built with ``config``'s dim and learning rates (e.g. ``config.new_model``).
        buffer: the shared replay buffer (sampling uses its own Generator).
        evaluate: called every ``config.eval_every`` minibatches and after the last one.
        config: the run's settings.
        progress: show a tqdm progress bar.

    Raises:
        ValueError: the model does not match the config, the buffer is empty, or ``evaluate``
            returns no "mean_final_distance".
    """
    mismatch = {
        k: (getattr(model, k), getattr(config, k))
        for k in ("dim", "lr_q", "lr_v", "normalise_actions")
        if getattr(model, k) != getattr(config, k)
    }
    if mismatch:
        raise ValueError(
            f"model and config disagree (model, config): {mismatch}; build it with config.new_model"
        )
    if len(buffer) == 0:
        raise ValueError("the replay buffer is empty; collect transitions before training")
    log = TrainLog(config=asdict(config))
    best_weights = model.state_dict()
    evaluations_since_best = 0
    start = time.perf_counter()
    bar = tqdm(range(1, config.n_minibatches + 1), desc="CML", disable=not progress, unit="batch")
    for minibatch in bar:
        log.prediction_error.append(model.update(*buffer.sample(config.batch_size)))
        if minibatch % config.eval_every and minibatch != config.n_minibatches:
            continue
        metrics = evaluate(model)
        if "mean_final_distance" not in metrics:
            raise ValueError(
                f"evaluate must return 'mean_final_distance', got keys {sorted(metrics)}"
            )
        distance = float(metrics["mean_final_distance"])
        log.eval_minibatch.append(minibatch)
        log.eval_distance.append(distance)
        log.eval_metrics.append({k: _jsonable(v) for k, v in metrics.items()})
        improved = distance < log.best_distance / (1.0 + config.tie_tolerance)
        if improved or (config.tie_tolerance and distance <= log.best_distance * (1.0 + config.tie_tolerance)):
            log.best_minibatch = minibatch
            log.best_distance = min(distance, log.best_distance)
            best_weights = model.state_dict()
        evaluations_since_best = 0 if improved else evaluations_since_best + 1
        bar.set_postfix(
            error=f"{log.prediction_error[-1]:.3f}",
            distance=f"{distance:.3g}",
            best=f"{log.best_distance:.3g}",
        )
        if config.patience and evaluations_since_best >= config.patience:
            log.stopped_early = True
            break
    bar.close()
    model.load_state_dict(best_weights)
    log.wall_time_s = time.perf_counter() - start
    return log


def random_walks(world: GraphWorld, n_walks: int, n_steps: int, *, seed: int) -> Batch:
    """Transitions of random walks on a graph world, the paper notebook's data (200 walks of 31 steps).

    All walks run at once from uniformly drawn start nodes; each step takes a uniformly drawn
    available action.

    Returns:
        (nodes, actions, next_nodes), each of length n_walks * n_steps, walk by walk.
    """
    rng = np.random.default_rng(seed)
    nodes = rng.integers(world.n_states, size=n_walks)
    out = np.zeros((3, n_steps, n_walks), dtype=np.int64)
    for t in range(n_steps):
        mask = world.mask(nodes) != 0
        actions = np.where(mask, rng.random(mask.shape), -1.0).argmax(axis=1)
        next_nodes = world.step(nodes, actions)
        out[:, t] = nodes, actions, next_nodes
        nodes = next_nodes
    flat = out.transpose(0, 2, 1).reshape(3, -1)
    return flat[0], flat[1], flat[2]


def graph_evaluator(
    world: GraphWorld,
    n_episodes: int,
    max_steps: int,
    *,
    seed: int,
    act: Callable[
        [CognitiveMapLearner, NDArray[np.int64], NDArray[np.int64], NDArray[np.int8]],
        NDArray[np.int64],
    ]
    | None = None,
) -> Evaluate:
    """An ``evaluate`` for :func:`train` on a graph world: fixed random start/goal pairs, hops to the goal.

    Args:
        world: the graph.
        n_episodes: start/goal pairs (drawn once, distinct nodes, goal reachable).
        max_steps: step cap per episode.
        seed: seed of the pairs.
        act: ``act(model, nodes, goals, mask)``; None = the paper's greedy ``model.act``.

    Returns:
        A function model -> {"mean_final_distance" (hops), "success_rate", "path_length_ratio"}.
    """
    reference = ShortestPathPolicy(world.table)
    starts, goals = random_pairs(world, n_episodes, seed=seed)
    shortest = reference.distances(starts, goals)
    policy = act or (lambda model, n, g, m: model.act(n, g[:, 0], m))

    def evaluate(model: CognitiveMapLearner) -> dict:
        result = rollout(world, lambda n, g, m: policy(model, n, g, m), starts, goals, max_steps)
        final = reference.distances(result.final_nodes, goals)
        ok = result.reached
        return {
            "mean_final_distance": float(final.mean()),
            "success_rate": float(ok.mean()),
            "path_length_ratio": float(result.steps[ok].sum() / shortest[ok].sum())
            if ok.any()
            else math.inf,
        }

    return evaluate


def random_pairs(
    world: GraphWorld, n: int, *, seed: int
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """``n`` (start, goal) node pairs, start ≠ goal and goal reachable from start."""
    rng = np.random.default_rng(seed)
    reference = ShortestPathPolicy(world.table)
    starts, goals = np.empty(0, np.int64), np.empty(0, np.int64)
    while len(starts) < n:
        s, g = rng.integers(world.n_states, size=(2, n))
        d = reference.distances(s, g)
        keep = (s != g) & np.isfinite(d)
        starts, goals = np.concatenate([starts, s[keep]]), np.concatenate([goals, g[keep]])
    return starts[:n], goals[:n]


def _jsonable(value: object) -> object:
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
