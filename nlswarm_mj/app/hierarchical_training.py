"""Train, save and load a hierarchical CML controller (``cml.hierarchical``) for one arena.

The same random exploration as a flat controller (``training.explore_for``) feeds both levels:
the region crossings train the coarse map (evaluated on the region graph the data revealed: hops
to random goal regions), and every transition, placed at random in the window, trains the fine
map (evaluated, like a flat map, by episodes of the whole controller toward random targets). The
window map's size does not depend on the arena, so the exploration and the fine training need not
grow with the area; only the coarse map does, and it has (side / block)² nodes.

A checkpoint is one safetensors file (``cml.checkpoint``): the coarse CML as its model, the fine
CML's ``fine_W_q``/``fine_W_v``, the coarse edges, the arena graph and the fine successors as
tensors; JSON metadata holds both configs. It loads without executing code and refuses an arena
other than the one asked for.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch

from cml import CognitiveMapLearner, action_successors
from cml.checkpoint import CheckpointError, load_checkpoint, read_metadata, save_checkpoint
from cml.hierarchical import HierarchicalCML, RegionLattice, train_coarse, transition_buffer
from cml.reference import graph_from_transitions
from cml.train import TrainConfig, TrainLog, train
from nlswarm_mj.app.exploration import Transitions
from nlswarm_mj.app.training import (LearnConfig, Trained, explore_for, learn, load, new_model, refuse_unknown,
                                     save, training_evaluation)
from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.control.controller import PlannerOptions
from nlswarm_mj.control.hierarchical_controller import HierarchicalController, window_discretiser

KIND = "nlswarm-hierarchical-controller"
"""The checkpoint metadata's ``kind``."""


@dataclass(frozen=True)
class HierarchyConfig:
    """A hierarchical training run: the flat run's settings (world, exploration, fine map) and the coarse map's."""

    learn: LearnConfig = field(default_factory=LearnConfig)
    """World, exploration budget, coding, observation code and training settings of the fine map."""
    block: int = 5
    """Cells along each side of a region."""
    window_radius: int | None = None
    """Cells from the window's centre to its edge; None = block + block // 2 (the region and its neighbours)."""
    coarse_dim: int = 256
    """Latent dimension of the coarse map."""
    coarse_minibatches: int = 3000
    """Most minibatches of the coarse map."""
    coarse_eval_every: int = 250
    """Coarse minibatches between evaluations on the region graph."""
    coarse_batch_size: int = 64
    """Region crossings per coarse minibatch."""

    def lattice(self) -> RegionLattice:
        """Regions and window of this run's arena.

        Raises:
            ValueError: the block does not tile the arena's cells (the message lists blocks that do).
        """
        d = self.learn.discretiser()
        return RegionLattice(d.n_side, d.n_headings * d.n_steer, self.block, self.window_radius)

    def coarse_train_config(self) -> TrainConfig:
        """The coarse map's training settings (learning rate, patience and seed of the flat run)."""
        c = self.learn
        return TrainConfig(batch_size=self.coarse_batch_size, n_minibatches=self.coarse_minibatches,
                           eval_every=self.coarse_eval_every, patience=c.patience, tie_tolerance=c.tie_tolerance,
                           dim=self.coarse_dim, lr_q=c.lr, lr_v=c.lr, seed=c.seed)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (stored in the checkpoint)."""
        return {**asdict(self), "learn": self.learn.to_dict()}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> HierarchyConfig:
        """Inverse of :meth:`to_dict`; unknown keys are refused."""
        refuse_unknown(cls, data, "hierarchical settings")
        return cls(**{**data, "learn": LearnConfig.from_dict(data.get("learn", {}))})


@dataclass
class TrainedHierarchical(Trained):
    """A trained hierarchical controller; ``evaluate`` is the flat one's (``Trained.evaluate``)."""

    hierarchy: HierarchyConfig = field(default_factory=HierarchyConfig)
    coarse_log: TrainLog | None = None

    def with_options(self, options: PlannerOptions) -> TrainedHierarchical:
        """The same maps planning with other fine-level options."""
        c = self.controller
        if options == c.options:
            return self
        controller = HierarchicalController(c.hcml, c.discretiser, c.fine.coding.kind, options, c.planner_successors)
        return replace(self, controller=controller)


def learn_hierarchical(config: HierarchyConfig, progress: bool = True,
                       transitions: Transitions | None = None) -> TrainedHierarchical:
    """Explore (or take ``transitions`` explored for ``config.learn``), train the coarse map, then the fine one.

    Raises:
        ValueError: the block does not tile the arena, or the exploration left a region without a
            crossing (explore more or use larger regions).
    """
    c = config.learn
    lattice = config.lattice()  # refused before exploring
    disc = c.discretiser()
    arena_coding = ActionCoding(c.coding, disc)
    data = explore_for(c, progress) if transitions is None else transitions

    coarse, coarse_edges, coarse_log = train_coarse(lattice, data.nodes, data.next_nodes,
                                                    config.coarse_train_config(), progress)

    start, end, kept = lattice.window_transitions(data.nodes, data.next_nodes, seed=c.seed)
    codes = arena_coding.codes(data.nodes, data.actions)[kept]  # a window node keeps its heading bin
    fine_cfg, fine = new_model(c, window_discretiser(disc, lattice), arena_coding.n_codes)
    successors = action_successors(start, codes, end, arena_coding.n_codes, c.successor_fraction)
    hcml = HierarchicalCML(lattice, coarse, fine, coarse_edges)
    controller = HierarchicalController(hcml, disc, c.coding, c.planner, successors)
    with training_evaluation(c, controller) as evaluate_now:
        log = train(fine, transition_buffer(start, codes, end, c.seed), evaluate_now, fine_cfg, progress=progress)
    graph = graph_from_transitions(data.nodes, data.actions, data.next_nodes, disc.n_nodes, arena_coding.n_motion)
    return TrainedHierarchical(controller, c, graph, log, len(data), data.control_steps,
                               hierarchy=config, coarse_log=coarse_log)


def save_hierarchical(trained: TrainedHierarchical, path: str | Path) -> Path:
    """Write a hierarchical checkpoint atomically (see the module docstring for its layout)."""
    path = Path(path)
    if not path.parent.is_dir():
        raise ValueError(f"cannot write checkpoint {str(path)!r}: folder {str(path.parent)!r} does not exist")
    hcml = trained.controller.hcml
    fine = hcml.fine
    metadata = {
        "kind": KIND,
        "hierarchy": trained.hierarchy.to_dict(),
        "fine_model": {"n_states": fine.n_states, "n_actions": fine.n_actions, "dim": fine.dim, "lr_q": fine.lr_q,
                       "lr_v": fine.lr_v, "seed": fine.seed, "normalise_actions": fine.normalise_actions},
        "transitions": trained.transitions,
        "explore_steps": trained.explore_steps,
        "train": {level: None if log is None else {"best_minibatch": log.best_minibatch, "wall_time_s": log.wall_time_s,
                                                   "minibatches": len(log.prediction_error)}
                  for level, log in (("coarse", trained.coarse_log), ("fine", trained.log))},
    }
    tensors = {
        "fine_W_q": fine.W_q, "fine_W_v": fine.W_v,
        "coarse_edges": torch.as_tensor(hcml.coarse_edges, dtype=torch.uint8),
        "graph": torch.as_tensor(trained.graph, dtype=torch.int32),
        "successors": torch.as_tensor(trained.controller.planner_successors, dtype=torch.uint8),
    }
    return save_checkpoint(path, hcml.coarse, metadata, tensors)


def load_hierarchical(path: str | Path, arena_size: float | None = None,
                      options: PlannerOptions | None = None) -> TrainedHierarchical:
    """Read a hierarchical checkpoint back into a controller (no code in the file is executed).

    Args:
        path: the checkpoint file.
        arena_size: the arena (m) it is to run in; None = whichever it was trained for.
        options: fine-level planner options instead of the trained ones.

    Raises:
        FileNotFoundError: no such file.
        CheckpointError: not a hierarchical controller checkpoint, an inconsistent one, or one
            trained for another arena than ``arena_size``.
    """
    ckpt = load_checkpoint(path)
    meta = ckpt.metadata
    if meta.get("kind") != KIND or "hierarchy" not in meta:
        raise CheckpointError(f"{path} is not a hierarchical nlswarm controller checkpoint (kind {meta.get('kind')!r})")
    try:
        config = HierarchyConfig.from_dict(meta["hierarchy"])
        c = config.learn
        if arena_size is not None and float(arena_size) != c.arena_size:
            raise CheckpointError(f"{path} was trained for a {c.arena_size:g} m arena, not {float(arena_size):g} m; "
                                  f"train one for {float(arena_size):g} m or run it in a {c.arena_size:g} m arena")
        fine = CognitiveMapLearner(**meta["fine_model"])
        fine.load_state_dict({"W_q": ckpt.tensors["fine_W_q"], "W_v": ckpt.tensors["fine_W_v"]})
        hcml = HierarchicalCML(config.lattice(), ckpt.model, fine, ckpt.tensors["coarse_edges"].numpy().astype(bool))
        successors = ckpt.tensors["successors"].numpy().astype(bool)
        controller = HierarchicalController(hcml, c.discretiser(), c.coding, options or c.planner, successors)
        graph = ckpt.tensors["graph"].numpy().astype(np.int64)
    except CheckpointError:
        raise
    except (KeyError, ValueError, TypeError) as err:
        raise CheckpointError(f"{path}: inconsistent hierarchical controller checkpoint: {err}") from err
    return TrainedHierarchical(controller, c, graph, None, int(meta.get("transitions", 0)),
                               int(meta.get("explore_steps", 0)), hierarchy=config)



def learn_and_save(config: LearnConfig, path: str | Path, hierarchical: bool, block: int = HierarchyConfig.block,
                   progress: bool = True) -> Trained:
    """Train a flat (``training.learn``) or a hierarchical controller from ``config`` and save it
    atomically at ``path``: what ``nlswarm train`` and ``nlswarm run --train-missing`` do."""
    if hierarchical:
        trained = learn_hierarchical(HierarchyConfig(learn=config, block=block), progress=progress)
        save_hierarchical(trained, path)
    else:
        trained = learn(config, progress=progress)
        save(trained, path)
    return trained


def load_controller(path: str | Path, arena_size: float | None = None,
                    options: PlannerOptions | None = None) -> Trained:
    """A flat (``training.load``) or a hierarchical controller checkpoint, whichever ``path`` holds.

    Raises:
        FileNotFoundError: no such file.
        CheckpointError: not a controller checkpoint, or one trained for another arena than ``arena_size``.
    """
    if read_metadata(path).get("kind") == KIND:
        return load_hierarchical(path, arena_size, options)
    trained = load(path, options)
    if arena_size is not None and float(arena_size) != trained.config.arena_size:
        raise CheckpointError(f"{path} was trained for a {trained.config.arena_size:g} m arena, not {float(arena_size):g} m")
    return trained
