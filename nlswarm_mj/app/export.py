"""``nlswarm export``: a controller checkpoint as a numpy-only edge file, with a recorded episode.

The file (``cml.edge.file``) holds the learned matrices at the chosen precision, the planner's
settings (the checkpoint's ``PlannerOptions``, as ``nlswarm run``/``evaluate`` use them) and one
episode toward random targets (``evaluation.evaluate``'s first episode for ``seed``) run by the torch
controller: every step's observations, targets and action masks, and its actions on them. The edge
runtime replays those inputs and counts how many of its actions agree (``python -m cml.edge``).
"""

from __future__ import annotations

import os
from dataclasses import asdict
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np

from cml.edge.file import write_edge_file
from cml.edge.quantise import PRECISIONS, quantise
from nlswarm_mj.app.evaluation import evaluate
from nlswarm_mj.app.training import Trained, load
from nlswarm_mj.sim.env import parallel_env


def record_episode(trained: Trained, *, sim: str, seed: int, steps: int, n_agents: int,
                   gating: bool) -> dict[str, np.ndarray]:
    """One episode of ``trained``'s torch controller: inputs and actions of every step, (T, N, ...)."""
    controller, steps_seen = trained.controller, []

    def act(states, targets, masks):
        actions = controller.act(states, targets, masks)
        steps_seen.append((np.array(states), np.array(targets), np.array(masks), actions.copy()))
        return actions

    world = {**trained.config.env_kwargs(), "backend": sim}
    env = parallel_env(**world, n_agents=n_agents, gating=gating, max_cycles=steps)
    try:
        evaluate(env, act, episodes=1, seed=seed, max_steps=steps, cell_size=trained.config.cell_size,
                 reset=controller.reset)
    finally:
        env.close()
    states, targets, masks, actions = (np.stack(column) for column in zip(*steps_seen))
    if not gating:  # the controller saw no gate: replay it with every move permitted, as it ran
        masks = np.ones_like(masks)
    return {"episode.states": states.astype(np.float64), "episode.targets": targets.astype(np.float64),
            "episode.masks": masks.astype(np.int8), "episode.actions": actions.astype(np.int64)}


def export_controller(checkpoint: str | os.PathLike[str], out: str | os.PathLike[str], *, precision: str = "float32",
                      sim: str | None = None, seed: int = 0, steps: int = 200, n_agents: int = 10,
                      gating: bool = True) -> Path:
    """Write the edge file of ``checkpoint`` to ``out`` (atomically).

    Args:
        checkpoint: an nlswarm controller checkpoint.
        out: the edge file to write.
        precision: how W_q and W_v are stored: float32, float16 or int8 (per-row scale).
        sim: simulator of the recorded episode (None: the one the checkpoint was trained on).
        seed, steps, n_agents, gating: the recorded episode's.

    Raises:
        ValueError: a bad precision, size or folder; FileNotFoundError / CheckpointError: a bad checkpoint.
    """
    if precision not in PRECISIONS:
        raise ValueError(f"unknown precision {precision!r}; allowed: {', '.join(PRECISIONS)}")
    if steps < 1 or n_agents < 1:
        raise ValueError(f"--steps and --agents must be >= 1, got {steps} and {n_agents}")
    if not Path(out).parent.is_dir():
        raise ValueError(f"cannot write {str(out)!r}: folder {str(Path(out).parent)!r} does not exist")
    trained = load(checkpoint)
    cfg, controller = trained.config, trained.controller
    sim = sim or cfg.sim
    tensors = record_episode(trained, sim=sim, seed=seed, steps=steps, n_agents=n_agents, gating=gating)
    model = controller.model
    for name, matrix in (("W_q", model.W_q), ("W_v", model.W_v)):
        tensors.update(quantise(name, matrix.detach().cpu().numpy(), precision))
    tensors["successors"] = controller.planner_successors.astype(np.uint8)
    header = {
        "precision": precision,
        "model": {"dim": model.dim, "n_states": model.n_states, "n_actions": model.n_actions},
        "controller": {"agent_type": cfg.agent_type, "arena_size": cfg.arena_size, "cell_size": cfg.cell_size,
                       "n_headings": cfg.n_headings, "n_steer": cfg.n_steer, "coding": cfg.coding,
                       "planner": asdict(controller.options)},
        "episode": {"sim": sim, "seed": seed, "steps": int(tensors["episode.actions"].shape[0]),
                    "n_agents": n_agents, "gating": gating, "world": {k: v for k, v in cfg.env_kwargs().items()
                                                                       if k != "obstacles"}},
        "source": {"checkpoint": Path(checkpoint).name, "nlswarm": _version()},
    }
    return write_edge_file(out, tensors, header)


def _version() -> str:
    try:
        return version("nlswarm")
    except PackageNotFoundError:
        return "unknown"
