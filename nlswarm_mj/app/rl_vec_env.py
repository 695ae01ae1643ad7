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

MuJoCo (or any single-env backend): :class:`SingleEnvSwarms` puts B single PettingZoo swarms
(``nlswarm_mj.parallel_env(backend=...)``) behind the batched env's learner interface (the same
``reset``/``step``/``action_mask`` arrays, the reward of ``batched_env.period_rewards``, the
episode rule of ``batched_env.episode_ends``, random free starts and targets drawn as the batched
env draws them), so the same :class:`RobotVecEnv` shows their robots to SB3. Over the kinematic
backend it gives exactly what ``batched_env`` gives for the same seed and actions (a test steps
both and compares).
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
from nlswarm_mj.sim.backends.kinematic_world import KinematicWorld
from nlswarm_mj.sim.batched_env import BatchedSwarmEnv, episode_ends, period_rewards
from nlswarm_mj.sim.env import parallel_env


class SingleEnvSwarms:
    """B single-env swarms (any backend, e.g. MuJoCo) with the batched env's learner interface.

    Each swarm is one ``nlswarm_mj.parallel_env(backend=backend, ...)``, stepped in turn. Observations
    are (B, N, len(STATE) + 2) float32: the state columns of ``STATE`` (the single env's Table I
    observation of the robot's type in its columns, the others 0) and the target relative to the
    robot; no lidar columns (the gate's mask is ``action_mask``, the single env's). Rewards,
    arrivals, episode ends and auto-reset are the batched env's (``period_rewards``,
    ``episode_ends``); a swarm whose simulation diverged ends then too (its robots truncated).

    Args:
        num_envs: swarms B.
        agent_types, n_agents, backend: as ``parallel_env``.
        seed: seeds one generator per swarm (``SeedSequence(seed).spawn(B)``, as the batched env);
            each episode's starts, then targets, are free random poses drawn from it.
        max_cycles: periods of a swarm episode.
        arrival_radius, arrival_bonus, collision_penalty: the reward (``period_rewards``).
        world: the single env's world keywords (arena_size, gating, obstacles, ...).
    """

    def __init__(self, num_envs: int, agent_types: str | Sequence[str] = "holonomic", n_agents: int | None = None,
                 backend: str = "mujoco", seed: int | None = None, max_cycles: int = 500,
                 arrival_radius: float = 0.5, arrival_bonus: float = 1.0, collision_penalty: float = 0.1,
                 **world: Any) -> None:
        if not isinstance(num_envs, int) or isinstance(num_envs, bool) or num_envs < 1:
            raise ValueError(f"num_envs must be a whole number >= 1, got {num_envs!r}")
        # the single env's own truncation is never reached: the episodes end here, by episode_ends
        self.envs = [parallel_env(agent_types=agent_types, n_agents=n_agents, backend=backend,
                                  max_cycles=10**9, **world) for _ in range(num_envs)]
        self.config = self.envs[0].config
        self.num_envs, self.n_agents = num_envs, self.config.n_agents
        self.agent_types = list(self.config.agent_types)
        self.obs_dim = len(STATE) + 2
        self.max_cycles = max_cycles
        self.arrival_radius, self.arrival_bonus, self.collision_penalty = arrival_radius, arrival_bonus, collision_penalty
        self._world = KinematicWorld(self.config)
        self._columns = [[STATE.index(c) for c in SPECS[t].observation] for t in self.agent_types]
        self._stop = np.array([len(SPECS[t].actions) - 1 for t in self.agent_types])
        self._width = max(len(SPECS[t].actions) for t in self.agent_types)
        b, n = num_envs, self.n_agents
        self._rngs = self._generators(seed)
        self._targets = np.zeros((b, n, 2))
        self._distance = np.zeros((b, n))
        self._cycles = np.zeros(b, dtype=np.int64)
        self._arrived = np.zeros((b, n), dtype=bool)
        self._state = np.zeros((b, n, len(STATE)))
        self._mask = np.ones((b, n, self._width), dtype=np.int8)
        self._started = False

    def _generators(self, seed: int | None) -> list[np.random.Generator]:
        return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(self.num_envs)]

    def reset(self, seed: int | None = None) -> NDArray[np.float32]:
        """Start every swarm (reseeding the generators when ``seed`` is given); the first observations."""
        if seed is not None:
            self._rngs = self._generators(seed)
        for s in range(self.num_envs):
            self._start(s)
        self._started = True
        return self._observe()

    def step(self, actions: Any) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.bool_],
                                          NDArray[np.bool_], dict[str, Any]]:
        """One period of every swarm; the batched env's returns (its docstring)."""
        if not self._started:
            raise ValueError("call reset() before step()")
        actions = np.asarray(actions, dtype=np.int64).reshape(self.num_envs, self.n_agents)
        active = ~self._arrived
        applied = np.where(active, actions, self._stop)
        hit = np.zeros((self.num_envs, self.n_agents), dtype=np.int32)
        diverged = np.zeros(self.num_envs, dtype=bool)
        for s, env in enumerate(self.envs):
            obs, _, term, _, infos = env.step(dict(zip(env.possible_agents, applied[s].tolist())))
            self._read(s, obs, infos)
            hit[s] = [infos[a]["collisions"] for a in env.possible_agents]
            diverged[s] = any(term.values())
        self._cycles += 1
        distance = np.linalg.norm(self._state[..., :2] - self._targets, axis=-1)
        rewards, arrived_now = period_rewards(self._distance, distance, hit, applied == self._stop, active,
                                              self.arrival_radius, self.arrival_bonus, self.collision_penalty)
        self._distance = distance
        self._arrived |= arrived_now
        terminations, truncations, done = episode_ends(self._arrived, self._cycles, self.max_cycles)
        truncations |= diverged[:, None] & ~terminations
        done |= diverged
        obs = final = self._observe()
        if done.any():
            for s in np.flatnonzero(done).tolist():
                self._start(s)
            obs = self._observe()
        infos = {"action_mask": self._mask, "collisions": hit, "active": active, "reset": done,
                 "final_observation": final}
        return obs, rewards, terminations, truncations, infos

    @property
    def action_mask(self) -> NDArray[np.int8]:
        """(B, N, A) int8 masks of the current state (the single envs' lidar gate)."""
        return self._mask

    def close(self) -> None:
        for env in self.envs:
            env.close()

    def _start(self, s: int) -> None:
        rng = self._rngs[s]
        poses = self._world.random_poses(rng)
        targets = self._world.random_poses(rng)[:, :2]
        obs, infos = self.envs[s].reset(options={"poses": poses})
        self._read(s, obs, infos)
        self._targets[s] = targets
        self._distance[s] = np.linalg.norm(self._state[s, :, :2] - targets, axis=-1)
        self._cycles[s] = 0
        self._arrived[s] = False

    def _read(self, s: int, obs: dict[str, Any], infos: dict[str, Any]) -> None:
        """Swarm s's states and masks from the single env's observations and infos."""
        self._state[s] = 0.0
        for i, agent in enumerate(self.envs[s].possible_agents):
            self._state[s, i, self._columns[i]] = obs[agent]
            mask = infos[agent]["action_mask"]
            self._mask[s, i] = 0
            self._mask[s, i, : len(mask)] = mask

    def _observe(self) -> NDArray[np.float32]:
        k = len(STATE)
        out = np.empty((self.num_envs, self.n_agents, self.obs_dim), dtype=np.float32)
        out[..., :k] = self._state
        out[..., k:] = self._targets - self._state[..., :2]
        return out


class RobotVecEnv(VecEnv):
    """The B·N robots of a one-type :class:`BatchedSwarmEnv` (or :class:`SingleEnvSwarms`) as SB3 sub-environments.

    Args:
        env: the batched env or single-env swarms (every robot of one type).

    Raises:
        ValueError: a swarm of mixed robot types (one policy per type).
    """

    def __init__(self, env: BatchedSwarmEnv | SingleEnvSwarms) -> None:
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
        """Close the single envs of :class:`SingleEnvSwarms` (the batched env holds nothing open)."""
        if isinstance(self.env, SingleEnvSwarms):
            self.env.close()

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
