"""The deep-RL baseline as a ``nlswarm sweep`` controller (registered there under the name "rl").

The sweep asks every controller the same two things per cell (agent type, simulator, seed):
train within a budget and hand back the checkpoint as bytes, then evaluate those bytes with the
sweep's episodes. Its budget and spec types live in the sweep's own modules; they are read here by
their fields only (``budget.transitions``, ``budget.shipped``; ``spec.episodes``, ``spec.n_agents``,
``spec.max_steps``, ``spec.gating``), so this file does not depend on them.

For RL, ``budget.transitions`` is environment samples (robot-periods); ``budget.minibatches`` (the
CML's unit) does not apply and is ignored. A MuJoCo cell trains on the kinematic batched env (the
only one there is) and is evaluated on MuJoCo; ``details["trained_on"]`` says so.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from nlswarm_mj.app.evaluation import EvalResult
from nlswarm_mj.app.rl_checkpoint import from_bytes, shipped_rl_checkpoint, to_bytes
from nlswarm_mj.app.rl_training import RLConfig, learn_rl


@dataclass(frozen=True)
class RLCell:
    """A trained cell, with the fields of the sweep's ``TrainedCell``."""

    checkpoint: bytes
    wall_time_s: float | None
    env_samples: int | None
    details: dict = field(default_factory=dict)


class RLSweepController:
    """Masked-PPO policies for the sweep: train per cell, or use the shipped policy."""

    name = "rl"

    def __init__(self, budget_s: float = RLConfig.budget_s, progress: bool = False) -> None:
        self.budget_s = budget_s
        """Wall-time budget of a cell whose budget gives no transitions and no shipped policy."""
        self.progress = progress

    def train(self, agent_type: str, sim: str, seed: int, budget: Any) -> RLCell:
        """A policy for one cell: the shipped one when ``budget.shipped`` and there is one, else
        trained with ``seed`` for ``budget.transitions`` samples (or ``budget_s`` seconds)."""
        shipped = shipped_rl_checkpoint(agent_type, "kinematic")
        if budget.shipped and shipped.is_file():
            blob = shipped.read_bytes()
            policy = from_bytes(blob, str(shipped))
            return RLCell(blob, policy.wall_time_s, policy.env_samples,
                          {"shipped": str(shipped), "trained_on": "kinematic", "config": policy.config.to_dict()})
        transitions = budget.transitions
        config = RLConfig(agent_type=agent_type, seed=seed, transitions=transitions,
                          budget_s=None if transitions is not None else self.budget_s)
        trained = learn_rl(config, progress=self.progress)
        return RLCell(to_bytes(trained), trained.wall_time_s, trained.env_samples,
                      {"trained_on": "kinematic", "config": config.to_dict(),
                       "minibatches_ignored": budget.minibatches is not None})

    def evaluate(self, trained: Any, agent_type: str, sim: str, seed: int, spec: Any) -> EvalResult:
        """The cell's policy on ``sim`` with the sweep's episodes (``nlswarm evaluate``'s figures)."""
        policy = from_bytes(trained.checkpoint, f"the {agent_type} cell's checkpoint")
        if policy.config.agent_type != agent_type:
            raise ValueError(f"the cell's policy is for {policy.config.agent_type} robots, not {agent_type}")
        return policy.evaluate(episodes=spec.episodes, seed=seed, n_agents=spec.n_agents, max_steps=spec.max_steps,
                               gating=spec.gating, world={"backend": sim})
