"""The batched swarm env as a Stable-Baselines3 VecEnv of single robots (parameter sharing).

``nlswarm_mj.batched_env`` steps B swarms of N robots of one type; this adapter shows SB3 its
B·N robots as B·N sub-environments, so one PPO policy learns from every robot's experience
(independent PPO with shared parameters), while the robots still meet each other in their swarm.
Observations are the controller's own features (``control.rl_policy.policy_features`` of the
Table I state and the target: what the policy will see when it drives the single env), and
``action_masks()`` is the lidar gate's mask, for sb3-contrib's MaskablePPO.

Robot episodes over swarm episodes: a robot's episode ends (``done``) when it arrives (a true
termination) or when its swarm hits ``max_cycles`` (a truncation: ``TimeLimit.truncated`` so PPO
bootstraps from ``terminal_observation``). An arrived robot waits, its actions ignored, until
the rest of its swarm finishes; those waiting periods are reported with reward 0 and a mask that
permits only ``stop``, so their policy gradient is exactly zero (one permitted action has
log-probability 0 and no entropy), and its waiting ends with a truncation when the swarm resets.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.spaces import Box, Discrete
from numpy.typing import NDArray
from stable_baselines3.common.vec_env import VecEnv

from nlswarm_mj.agents import SPECS
from nlswarm_mj.control.rl_policy import feature_count, policy_features
from nlswarm_mj.sim.backends.kinematic_motion import STATE
from nlswarm_mj.sim.batched_env import BatchedSwarmEnv


class RobotVecEnv(VecEnv):
    """The B·N robots of a one-type :class:`BatchedSwarmEnv` as SB3 sub-environments.

    Args:
        env: the batched env (every robot of one type).

    Raises:
        ValueError: a swarm of mixed robot types (one policy per type).
    """

    def __init__(self, env: BatchedSwarmEnv) -> None:
        types = set(env.agent_types)
        if len(types) != 1:
            raise ValueError(f"one policy per robot type: the swarm mixes {sorted(types)}")
        self.env = env
        self.agent_type = env.agent_types[0]
        spec = SPECS[self.agent_type]
        self._columns = [STATE.index(c) for c in spec.observation]
        self._target = len(STATE)
        self.n_actions = len(spec.actions)
        self._idle_mask = np.zeros(self.n_actions, dtype=bool)
        self._idle_mask[-1] = True
        width = feature_count(self.agent_type)
        space = Box(-np.inf, np.inf, shape=(width,), dtype=np.float32)
        super().__init__(env.num_envs * env.n_agents, space, Discrete(self.n_actions))
        self._arrived = np.zeros((env.num_envs, env.n_agents), dtype=bool)
        self._masks = np.ones((self.num_envs, self.n_actions), dtype=bool)
        self._actions = np.zeros((env.num_envs, env.n_agents), dtype=np.int64)
        self._obs = np.zeros((env.num_envs, env.n_agents, env.obs_dim), dtype=np.float32)
        self.samples = 0
        """Robot-periods stepped so far (environment samples)."""
        self.episodes: list[tuple[bool, float, int]] = []
        """Every finished robot episode: (arrived, return, periods)."""
        self.swarm_episodes: list[float] = []
        """Every finished swarm episode: the share of its robots that arrived (the learning curve's
        measure: robot episodes end early when they arrive, so their own share is biased upward)."""
        self._returns = np.zeros((env.num_envs, env.n_agents))
        self._lengths = np.zeros((env.num_envs, env.n_agents), dtype=np.int64)

    def states_and_targets(self, obs: NDArray[np.float32] | None = None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(B·N, k) Table I states and (B·N, 2) targets of batched observations (default: the last
        ones returned): what the single env gives a controller."""
        obs = self._obs if obs is None else obs
        flat = obs.reshape(-1, obs.shape[-1]).astype(np.float64)
        return flat[:, self._columns], flat[:, :2] + flat[:, self._target : self._target + 2]

    def features(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
        """(B, N, obs_dim) batched observations -> (B·N, features) policy inputs."""
        return policy_features(self.agent_type, *self.states_and_targets(obs), self.env.config.arena_size)

    def reset(self) -> NDArray[np.float32]:
        seed = self._seeds[0] if self._seeds[0] is not None else None
        self._reset_seeds()
        obs = self._obs = self.env.reset(seed=seed)
        self._arrived[:] = False
        self._returns[:] = 0.0
        self._lengths[:] = 0
        self._set_masks(self.env.action_mask)
        return self.features(obs)

    def step_async(self, actions: NDArray[np.int64]) -> None:
        self._actions = np.asarray(actions, dtype=np.int64).reshape(self.env.num_envs, self.env.n_agents)

    def step_wait(self) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.bool_], list[dict]]:
        was_active = ~self._arrived
        obs, rewards, terminations, truncations, infos = self.env.step(self._actions)
        self._obs = obs
        self.samples += int(was_active.sum())
        reset = infos["reset"]
        arrived_now = terminations & was_active
        ended = arrived_now | (reset[:, None] & ~arrived_now)  # arrival, or the swarm's end (truncation / waiting over)
        self._returns += rewards
        self._lengths += was_active
        for b, i in np.argwhere(ended & was_active):
            self.episodes.append((bool(arrived_now[b, i]), float(self._returns[b, i]), int(self._lengths[b, i])))
        self.swarm_episodes.extend(terminations[reset].mean(axis=1).tolist())
        self._returns[ended] = 0.0
        self._lengths[ended] = 0
        self._arrived = terminations & ~reset[:, None]
        features = self.features(obs)
        final = self.features(infos["final_observation"]) if reset.any() else features
        out_infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for k in np.flatnonzero(ended.reshape(-1)):
            info = out_infos[k]
            info["terminal_observation"] = final[k]
            b, i = divmod(int(k), self.env.n_agents)
            info["TimeLimit.truncated"] = not bool(arrived_now[b, i])
        self._set_masks(self.env.action_mask)
        return features, rewards.reshape(-1), ended.reshape(-1), out_infos

    def _set_masks(self, masks: NDArray[np.int8]) -> None:
        m = masks[..., : self.n_actions].astype(bool)
        m[self._arrived] = self._idle_mask
        flat = m.reshape(self.num_envs, self.n_actions)
        flat[~flat.any(axis=1), -1] = True  # every move gated: stop is what the controller does
        self._masks = flat

    def action_masks(self) -> NDArray[np.bool_]:
        """(B·N, A) permitted actions of the current state (the gate's; only stop while waiting)."""
        return self._masks

    def close(self) -> None:
        """Nothing is held open (the batched env owns no files or processes)."""

    # --- the VecEnv members SB3 calls to find the masks ---------------------------------------

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        if attr_name == "render_mode":
            return [None] * len(self._indices(indices))  # no rendering of single robots
        if attr_name != "action_masks":
            raise AttributeError(f"RobotVecEnv sub-environments have no attribute {attr_name!r}")
        return [self.action_masks] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        raise AttributeError(f"RobotVecEnv sub-environments have no settable attribute {attr_name!r}")

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        if method_name != "action_masks":
            raise AttributeError(f"RobotVecEnv sub-environments have no method {method_name!r}")
        return list(self._masks[self._indices(indices)])

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def _indices(self, indices: Any) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else list(indices)
