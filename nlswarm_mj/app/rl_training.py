"""Train the deep-RL baseline: one masked-PPO policy per robot type, shared by every robot.

Why Stable-Baselines3 + sb3-contrib's MaskablePPO: the task is one robot type at a time with a
shared policy, which is single-agent PPO over every robot's transitions (independent PPO with
parameter sharing); SB3 is a small, well-kept, CPU-friendly implementation of exactly that, and
sb3-contrib adds the action mask the lidar gate gives. The multi-agent frameworks (RLlib,
BenchMARL/TorchRL) bring centralised critics and cluster machinery this comparison does not use,
at many times the install and start-up cost on a 2-core CPU. SB3 only trains: the policy is
saved as its tensors (``app/rl_checkpoint.py``) and acts through ``control/rl_policy.py``.

Experience: ``nlswarm_mj.batched_env`` (B swarms of N robots, the kinematic baseline) through
``app/rl_vec_env.py``; on MuJoCo (``sim="mujoco"``), B single MuJoCo swarms
(``rl_vec_env.SingleEnvSwarms``) with the same features, reward and episodes. A MuJoCo run is
normally a fine-tune: ``learn_rl(config, warm_start=policy)`` starts the actor from a (kinematic)
policy's weights, and during the first ``critic_warmup`` rollouts trains only the value network
(the checkpoint holds no critic; a fresh one would otherwise steer the first updates at random).
The checkpoint records what it was fine-tuned from (``RLTrained.fine_tuned_from``). Reward per robot and period (the batched env's, documented there): metres
of progress toward the target, + ``arrival_bonus`` in the period it stops within 0.5 m of it,
- ``collision_penalty`` in a period it touches a wall, obstacle or robot. The budget is time
(``budget_s``, wall or this process's CPU time: ``budget_clock``) and/or environment samples (``transitions``, robot-periods); training stops
at the first rollout boundary past either. The last policy is kept (no selection on evaluation
episodes, so the report seeds stay unseen).
"""

from __future__ import annotations

import time
from functools import partial
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np

from nlswarm_mj.agents import AGENT_TYPES
from nlswarm_mj.control.rl_policy import RLController
from nlswarm_mj.sim.batched_env import batched_env
from nlswarm_mj.sim.env import parallel_env

TRAIN_SIMS = ("kinematic", "mujoco")
"""Simulators an RL policy trains on: kinematic through the batched env, MuJoCo through B single
MuJoCo envs (``rl_vec_env.SingleEnvSwarms``, slower: normally a fine-tune of a kinematic policy)."""


FINE_TUNE = {"critic_warmup": 2}
"""What a MuJoCo fine-tune changes from the recipe (``RLConfig``'s defaults otherwise): the
critic learns alone for the first two rollouts."""


RECIPES: dict[str, dict[str, Any]] = {
    "holonomic": {},
    "tank": {},
    # lr 1e-3: with 3e-4 the bicycle's network never learns to pick stop (a greedy bicycle then
    # orbits its target on a circle wider than the success disc; only the settle rule stops it);
    # with 1e-3 the bare network stops on its own for 95-97 % of robots and paths are shorter, at
    # 97.0 % success as shipped against 98.8 % (dev seeds 90-99, three training seeds).
    "bicycle": {"lr": 1e-3},
}
"""Per robot type, what its recipe changes from ``RLConfig``'s defaults (the recipe tuned on
holonomic robots); ``RLConfig.for_type`` applies it (``nlswarm rl train`` and the sweep's RL cells
train with it). BENCHMARKS.md, "Tuning the RL bicycle and tank", has the measurements each change
rests on: one change at a time, 60 s budget, development seeds 90-99."""


BUDGET_CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}
"""The clocks a time budget can be counted on."""


@dataclass(frozen=True)
class RLConfig:
    """One RL training run (every field is saved in the checkpoint)."""

    agent_type: str = "holonomic"
    sim: str = "kinematic"
    seed: int = 0
    """Seeds the swarms' starts and targets, the network's initial weights and PPO's sampling."""
    budget_s: float | None = 300.0
    """Time budget (s) on ``budget_clock``; None = only ``transitions`` bounds the run."""
    budget_clock: str = "wall"
    """What ``budget_s`` counts: ``"wall"`` (wall time) or ``"cpu"`` (this process's CPU time, so a
    cell on a shared machine learns from as many samples as on a quiet one)."""
    transitions: int | None = None
    """Environment-sample budget (robot-periods); None = only ``budget_s`` bounds the run."""
    arena_size: float = 10.0
    cell_size: float = 0.5
    """Success radius of the evaluation and the env's arrival radius (m)."""
    swarms: int = 8
    """Swarms stepped at once (B)."""
    n_agents: int = 10
    """Robots per swarm (N): the evaluation's swarm size, so robots learn to pass each other."""
    gating: bool = True
    """Train under the lidar gate's action mask."""
    max_cycles: int = 200
    """Periods of a training episode (a 10 m arena's diagonal is about 140 periods at 1 m/s)."""
    lr: float = 3e-4
    ent_coef: float = 0.01
    width: int = 64
    """Units per hidden layer of the policy and value networks."""
    depth: int = 2
    """Hidden layers."""
    n_steps: int = 128
    """Periods per robot per rollout (a rollout is swarms · n_agents · n_steps samples)."""
    batch_size: int = 2048
    n_epochs: int = 5
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    arrival_bonus: float = 1.0
    collision_penalty: float = 0.1
    critic_warmup: int = 0
    """Rollouts at the start in which only the value network learns (the actor is frozen): for a
    warm start, whose checkpoint has no critic."""
    warm_start: str | None = None
    """What the actor started from (a checkpoint's name, or None: fresh weights); a record only,
    the weights are ``learn_rl``'s ``warm_start``."""

    def __post_init__(self) -> None:
        if self.agent_type not in AGENT_TYPES:
            raise ValueError(f"unknown agent type {self.agent_type!r}; allowed: {', '.join(AGENT_TYPES)}")
        if self.sim not in TRAIN_SIMS:
            raise ValueError(f"unknown simulator {self.sim!r} to train on; allowed: {', '.join(TRAIN_SIMS)}")
        if self.critic_warmup < 0:
            raise ValueError(f"critic_warmup must be >= 0 rollouts, got {self.critic_warmup}")
        if self.budget_s is None and self.transitions is None:
            raise ValueError("give a budget: seconds, transitions or both")
        if self.budget_clock not in BUDGET_CLOCKS:
            raise ValueError(f"unknown budget clock {self.budget_clock!r}; allowed: {', '.join(BUDGET_CLOCKS)}")
        if self.budget_s is not None and not self.budget_s > 0:
            raise ValueError(f"the budget must be > 0 s, got {self.budget_s}")
        if self.transitions is not None and self.transitions < 1:
            raise ValueError(f"the transition budget must be >= 1, got {self.transitions}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def for_type(cls, agent_type: str, **settings: Any) -> RLConfig:
        """The recipe of ``agent_type`` (``RECIPES``), with ``settings`` over it."""
        return cls(agent_type=agent_type, **{**RECIPES.get(agent_type, {}), **settings})

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RLConfig:
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in known})


@dataclass
class RLTrained:
    """A trained policy, the settings it was trained with, and what training cost."""

    controller: RLController
    config: RLConfig
    curve: list[dict[str, float]] = field(default_factory=list)
    """Per rollout: ``samples`` and ``wall_s`` so far, ``arrival_rate`` (share of robots that
    arrived in the swarm episodes that ended in it; NaN when none did) and ``mean_return`` of the
    robot episodes that ended in it."""
    wall_time_s: float = 0.0
    env_samples: int = 0
    fine_tuned_from: dict[str, Any] | None = None
    """The warm start's record (its ``warm_start`` name, simulator, seed, wall time, env samples,
    and its own ``fine_tuned_from``), or None for a policy trained from fresh weights."""

    def with_options(self, options: Any) -> RLTrained:
        """The CML's planner options do not apply to a policy: the same policy."""
        return self

    def evaluate(self, *, episodes: int, seed: int, n_agents: int = 10, max_steps: int = 400,
                 gating: bool = False, obstacles: tuple | None = (), options: Any = None,
                 world: dict[str, Any] | None = None):
        """``nlswarm_mj.app.evaluation.evaluate`` with this policy, as ``training.Trained.evaluate`` does
        for a CML: same episodes, seeds and figures. The path-length ratio is measured on the
        graph of the shipped CML for the same type and simulator (the same ruler as the CML's
        figures), when there is one for this arena; otherwise it is not measured."""
        from nlswarm_mj.app.evaluation import evaluate
        from nlswarm_mj.app.standing_robots import reference_arguments

        cfg = self.config
        kwargs: dict[str, Any] = {"agent_types": cfg.agent_type, "backend": cfg.sim, "arena_size": cfg.arena_size,
                                  **(world or {})}
        if obstacles:
            kwargs["obstacles"] = obstacles
        ruler = _ruler(cfg.agent_type, kwargs["backend"], cfg.arena_size)
        env = parallel_env(**kwargs, n_agents=n_agents, gating=gating, max_cycles=max_steps)
        if ruler:
            ruler.update(reference_arguments(ruler.pop("node_centres"), env.config.agent_radius, kwargs, gating))
        try:
            return evaluate(env, self.controller.act, episodes=episodes, seed=seed, max_steps=max_steps,
                            cell_size=cfg.cell_size, reset=self.controller.reset, **ruler)
        finally:
            env.close()


def _ruler(agent_type: str, sim: str, arena_size: float) -> dict[str, Any]:
    """The shipped CML's node map and graph for the path-length ratio ({} when there is none)."""
    from nlswarm_mj.app import training

    path = training.default_checkpoint(agent_type, sim, arena_size)
    if not path.is_file():
        return {}
    cml = training.load(path)
    disc = cml.controller.discretiser
    return {"node_of": disc.nodes, "goal_nodes_of": cml.controller.goal_nodes, "graph": cml.graph,
            "node_centres": disc.centres()}


def policy_weights(model: Any) -> dict[str, np.ndarray]:
    """The actor of an SB3 (Maskable)PPO model as ``RLController`` weights (hidden.K, logits)."""
    from torch import nn

    linear = [m for m in model.policy.mlp_extractor.policy_net if isinstance(m, nn.Linear)]
    out = {}
    for k, layer in enumerate(linear):
        out[f"hidden.{k}.weight"] = layer.weight.detach().cpu().numpy().copy()
        out[f"hidden.{k}.bias"] = layer.bias.detach().cpu().numpy().copy()
    out["logits.weight"] = model.policy.action_net.weight.detach().cpu().numpy().copy()
    out["logits.bias"] = model.policy.action_net.bias.detach().cpu().numpy().copy()
    return out


def make_model(config: RLConfig):
    """The MaskablePPO model over ``config``'s env (batched kinematic, or single MuJoCo swarms; not yet trained)."""
    from sb3_contrib import MaskablePPO
    from torch import nn

    from nlswarm_mj.app.rl_vec_env import RobotVecEnv, SingleEnvSwarms

    make = batched_env if config.sim == "kinematic" else partial(SingleEnvSwarms, backend=config.sim)
    env = RobotVecEnv(make(
        config.swarms, agent_types=config.agent_type, n_agents=config.n_agents, seed=config.seed,
        arena_size=config.arena_size, gating=config.gating, max_cycles=config.max_cycles,
        arrival_radius=config.cell_size, arrival_bonus=config.arrival_bonus,
        collision_penalty=config.collision_penalty,
    ))
    arch = [config.width] * config.depth
    return MaskablePPO(
        "MlpPolicy", env, learning_rate=config.lr, n_steps=config.n_steps, batch_size=config.batch_size,
        n_epochs=config.n_epochs, gamma=config.gamma, gae_lambda=config.gae_lambda, clip_range=config.clip_range,
        ent_coef=config.ent_coef, seed=config.seed, device="cpu", verbose=0,
        policy_kwargs={"net_arch": {"pi": arch, "vf": arch}, "activation_fn": nn.Tanh},
    )


def load_actor(model: Any, weights: dict[str, np.ndarray]) -> None:
    """Set the actor of an SB3 model to ``weights`` (``policy_weights``'s form); the critic's hidden
    layers start as copies of the actor's (features that already see the target), its head at 0.

    Raises:
        ValueError: weights of another network shape than the model's.
    """
    import torch
    from torch import nn

    pi = [m for m in model.policy.mlp_extractor.policy_net if isinstance(m, nn.Linear)]
    vf = [m for m in model.policy.mlp_extractor.value_net if isinstance(m, nn.Linear)]
    pairs = [(layer, f"hidden.{k}") for k, layer in enumerate(pi)] + [(model.policy.action_net, "logits")]
    with torch.no_grad():
        for layer, name in pairs:
            w, b = weights.get(f"{name}.weight"), weights.get(f"{name}.bias")
            if w is None or b is None or tuple(w.shape) != tuple(layer.weight.shape):
                raise ValueError(f"the warm-start policy's {name} layer does not fit the network "
                                 f"({None if w is None else tuple(w.shape)} vs {tuple(layer.weight.shape)})")
            layer.weight.copy_(torch.as_tensor(w))
            layer.bias.copy_(torch.as_tensor(b))
        for v, p in zip(vf, pi):
            v.weight.copy_(p.weight)
            v.bias.copy_(p.bias)
        model.policy.value_net.weight.zero_()
        model.policy.value_net.bias.zero_()


def _freeze_actor(model: Any, frozen: bool) -> None:
    for module in (model.policy.mlp_extractor.policy_net, model.policy.action_net):
        for param in module.parameters():
            param.requires_grad_(not frozen)


def learn_rl(config: RLConfig, progress: bool = True, warm_start: RLTrained | None = None) -> RLTrained:
    """Train a policy within ``config``'s budget and return it as a controller.

    Args:
        warm_start: a policy of the same type and network shape to start the actor from (a
            fine-tune); ``config.critic_warmup`` rollouts then train only the critic.

    Raises:
        ValueError: a warm start of another robot type or network shape.
    """
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm import tqdm

    model = make_model(config)
    if warm_start is not None:
        if warm_start.config.agent_type != config.agent_type:
            raise ValueError(f"the warm-start policy is for {warm_start.config.agent_type} robots, not {config.agent_type}")
        load_actor(model, warm_start.controller.weights())
    warmup = config.critic_warmup if warm_start is not None else 0
    _freeze_actor(model, warmup > 0)
    venv = model.get_env()
    curve: list[dict[str, float]] = []
    started = time.perf_counter()
    clock = BUDGET_CLOCKS[config.budget_clock]
    clock_started = clock()
    by_time = config.budget_s is not None
    bar = tqdm(total=float(config.budget_s) if by_time else config.transitions, disable=not progress,
               unit="s" if by_time else "samples", desc=f"RL {config.agent_type}",
               bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} {unit} [{elapsed}<{remaining}]{postfix}")

    class Budget(BaseCallback):
        """Records the learning curve at each rollout's end; past the budget, ends the run at the
        next rollout's first step (before it is trained on)."""

        seen = swarms_seen = 0
        over = False

        def _on_step(self) -> bool:
            return not self.over

        def _on_rollout_end(self) -> None:
            episodes, swarms = venv.episodes[self.seen:], venv.swarm_episodes[self.swarms_seen:]
            self.seen, self.swarms_seen = len(venv.episodes), len(venv.swarm_episodes)
            wall = time.perf_counter() - started
            point = {"samples": float(venv.samples), "wall_s": wall,
                     "arrival_rate": float(np.mean(swarms)) if swarms else float("nan"),
                     "mean_return": float(np.mean([e[1] for e in episodes])) if episodes else float("nan")}
            curve.append(point)
            bar.n = min(clock() - clock_started, bar.total) if by_time else min(venv.samples, bar.total)
            if swarms:
                bar.set_postfix_str(f"arrived {100 * point['arrival_rate']:.0f} %, {venv.samples} samples")
            bar.refresh()

        def _on_rollout_start(self) -> None:
            if warmup and len(curve) == warmup:
                _freeze_actor(model, False)
            over_time = by_time and clock() - clock_started >= config.budget_s
            over_samples = config.transitions is not None and venv.samples >= config.transitions
            self.over = over_time or over_samples

    try:
        model.learn(total_timesteps=10**12, callback=Budget())
    finally:
        bar.close()
        venv.close()
    wall = time.perf_counter() - started
    controller = RLController(config.agent_type, policy_weights(model), config.arena_size)
    trained_on = int(curve[-1]["samples"]) if curve else 0  # the last rollout's step past the budget is not learned from
    origin = None
    if warm_start is not None:
        w = warm_start.config
        origin = {"warm_start": config.warm_start, "sim": w.sim, "seed": w.seed, "wall_time_s": warm_start.wall_time_s,
                  "env_samples": warm_start.env_samples, "fine_tuned_from": warm_start.fine_tuned_from}
    return RLTrained(controller, config, curve, wall, trained_on, origin)
