"""B swarms stepped at once for learning: ``nlswarm_mj.batched_env(num_envs=B, ...)``.

The single env's world, dynamics, lidar gating and action spaces (``sim/env.py``), over B
independent swarms of the same N robots, as (B, N) arrays in one vectorised call, with the
targets, reward, episode ends and auto-reset a learner needs. Swarm b moves exactly as the
single kinematic env would from the same poses with the same actions (the tests step both and
compare); robots of different swarms never meet.

Creating it:
    ``batched_env(num_envs, agent_types="holonomic", n_agents=None, backend="kinematic",
    seed=None, **world)``. ``agent_types``/``n_agents`` as the single env (one name, "mixed", or
    one name per robot; every swarm has the same robots). ``backend`` "kinematic" only (the
    MuJoCo physics has no batched form: BENCHMARKS.md says why). ``world`` keywords (anything
    else is refused): ``arena_size`` (10 m), ``obstacles``, ``lidar_rays`` (8),
    ``lidar_range`` (3 m), ``clearance`` (0.5 m), ``gate_cone`` (pi/4), ``gating`` (True),
    ``control_dt`` (0.1 s), ``max_cycles`` (500): the single env's, same defaults; and
    ``arrival_radius`` (0.5 m), ``arrival_bonus`` (1.0), ``collision_penalty`` (0.1) of the
    reward below.

Observation ``obs[b, i]`` (float32, ``obs_dim = 10 + lidar_rays`` columns, the same meaning for
every robot type; names in ``observation_columns``):
    0-7  the robot's own state: x, y (m), theta (rad), steer (rad), v (m/s), omega (rad/s),
         vx, vy (m/s, measured over the last period). The single env's Table I observation is
         the subset of its type (holonomic x, y, vx, vy; tank x, y, theta, v, omega; bicycle x,
         y, theta, steer, v, omega), equal to it; the other columns are what the kinematic
         robot has (a holonomic robot's heading is fixed at its start and needed to read its
         lidar, its steer, v and omega stay 0; a tank's steer stays 0).
    8-9  its target relative to it, target - (x, y), world frame (m).
    10-  its lidar ranges (m), ray r at body angle 2*pi*r/R from the robot's centre, no hit
         reads lidar_range.
    ``observation_space``: Box of shape (B, N, obs_dim), the single env's honest bounds for
    the state columns, ±arena_size for the target, [0, lidar_range] for the lidar; values
    beyond the state bounds (a hard push) are clipped, as the single env does.

Actions ``actions[b, i]`` (int, shape (B, N)):
    the single env's discrete actions of each robot's type (``agents.SPECS``; the last is
    ``stop``). ``action_space``: MultiDiscrete of shape (B, N), ``nvec[b, i]`` = the robot's
    action count. ``infos["action_mask"]`` (B, N, A int8, A = most actions of any type,
    1 = permitted; columns beyond a robot's count are 0) is the lidar gate's advice
    (``gating.LidarGate``), as in the single env: the env does not veto an action. The mask of
    the current state is also ``env.action_mask`` (after ``reset`` too).

Reward ``rewards[b, i]`` (float32), per control period, of a robot still active:
    ``d_before - d_after`` (m of progress toward its target; at most about one step, 0.1 m)
    ``+ arrival_bonus`` in the period it arrives ``- collision_penalty`` when it touched a wall,
    obstacle or robot in the period; 0 for a robot that had already arrived.

Episode:
    a robot arrives when it is within ``arrival_radius`` of its target (the evaluation's
    success radius, one 0.5 m grid cell) at the end of a period in which it chose ``stop``;
    ``terminations[b, i]`` is True from then until its swarm is reset, and its later actions are
    ignored (it holds ``stop``; ``infos["active"]`` marks the robots whose action was applied).
    ``truncations[b, i]`` is True for every robot not yet arrived when its swarm has run
    ``max_cycles`` periods. A swarm whose robots have all arrived or been truncated is reset
    within the same ``step``: new random free starts, then new random free targets (robots and
    targets kept apart as the single env places robots), drawn from that swarm's own
    generator; the returned ``obs`` and masks are then the new episode's first, the last one's
    observation is ``infos["final_observation"]``, and ``infos["reset"]`` (B bools) says which.

Infos (arrays over the batch): ``action_mask`` (B, N, A) int8, ``collisions`` (B, N) int32,
``active`` (B, N) bool, ``reset`` (B,) bool, ``final_observation`` (B, N, obs_dim) float32.

Seeding: ``seed`` (or ``reset(seed=...)``) seeds one generator per swarm
(``numpy.random.SeedSequence(seed).spawn(B)``); the same seed and actions give the same
episodes, resets included. ``reset(poses=..., targets=...)`` starts from given (B, N, 3) poses
and/or (B, N, 2) targets instead; ``set_targets(targets)`` replaces the targets of every swarm.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.spaces import Box, MultiDiscrete
from numpy.typing import ArrayLike, NDArray

from nlswarm_mj.agents import SPECS
from nlswarm_mj.sim.backends.batched_kinematic import BatchedKinematicBackend
from nlswarm_mj.sim.backends.kinematic_motion import STATE
from nlswarm_mj.sim.env import ARGUMENTS, lidar_gate, observation_bounds, swarm_size, world_config

BATCHED_BACKENDS: tuple[str, ...] = ("kinematic",)
"""Backends ``batched_env`` accepts."""
WORLD_ARGUMENTS: dict[str, Any] = {
    **{
        key: ARGUMENTS[key]
        for key in (
            "arena_size", "obstacles", "lidar_rays", "lidar_range", "clearance", "gate_cone",
            "gating", "control_dt", "max_cycles",
        )
    },
    "arrival_radius": 0.5,
    "arrival_bonus": 1.0,
    "collision_penalty": 0.1,
}
"""The ``world`` keywords of ``batched_env`` and their defaults (the single env's where it has them)."""
TARGET_COLUMNS = ("target_dx", "target_dy")
"""The observation columns of the target relative to the robot (after the state columns)."""


class BatchedSwarmEnv:
    """B swarms of N robots stepped at once (see the module docstring for obs, reward, episodes)."""

    def __init__(
        self,
        num_envs: int,
        agent_types: str | Sequence[str] = "holonomic",
        n_agents: int | None = None,
        backend: str = "kinematic",
        seed: int | None = None,
        **world: Any,
    ) -> None:
        if not isinstance(num_envs, int) or isinstance(num_envs, bool) or num_envs < 1:
            raise ValueError(f"num_envs must be a whole number >= 1, got {num_envs!r}")
        if backend not in BATCHED_BACKENDS:
            raise ValueError(
                f"unknown batched backend {backend!r}; allowed: {', '.join(map(repr, BATCHED_BACKENDS))}"
            )
        unknown = sorted(set(world) - set(WORLD_ARGUMENTS))
        if unknown:
            raise ValueError(f"unknown argument(s) {unknown}; allowed: {', '.join(WORLD_ARGUMENTS)}")
        a = {**ARGUMENTS, **WORLD_ARGUMENTS, **world, "agent_types": agent_types}
        max_cycles = a["max_cycles"]
        if not isinstance(max_cycles, int) or isinstance(max_cycles, bool) or max_cycles < 1:
            raise ValueError(f"max_cycles must be a whole number >= 1, got {max_cycles!r}")
        for key in ("arrival_radius", "arrival_bonus", "collision_penalty"):
            if not (isinstance(a[key], (int, float)) and np.isfinite(a[key]) and a[key] >= 0):
                raise ValueError(f"{key} must be a finite number >= 0, got {a[key]!r}")
        self.config = world_config(a, swarm_size(agent_types, n_agents))
        self.num_envs = num_envs
        self.n_agents = n = self.config.n_agents
        self.agent_types: tuple[str, ...] = self.config.agent_types
        self.max_cycles = max_cycles
        self.arrival_radius = float(a["arrival_radius"])
        self.arrival_bonus = float(a["arrival_bonus"])
        self.collision_penalty = float(a["collision_penalty"])
        self.backend = BatchedKinematicBackend(self.config, num_envs)
        self.gate = lidar_gate(self.agent_types * num_envs, self.config, a)
        self.n_actions = np.array([len(SPECS[t].actions) for t in self.agent_types])
        self._stop = np.broadcast_to(self.n_actions - 1, (num_envs, n))
        width = int(self.n_actions.max())
        self._all_permitted = np.broadcast_to(
            (np.arange(width) < self.n_actions[:, None]).astype(np.int8), (num_envs, n, width)
        )
        rays = self.config.lidar_rays
        self.observation_columns: tuple[str, ...] = (
            *STATE, *TARGET_COLUMNS, *(f"lidar_{r}" for r in range(rays))
        )
        self.obs_dim = len(self.observation_columns)
        state_low, state_high = (
            np.stack(rows) for rows in zip(*(observation_bounds(t, self.config, STATE) for t in self.agent_types))
        )
        self._state_low = state_low.astype(np.float64)
        self._state_high = state_high.astype(np.float64)
        span = np.float32(self.config.arena_size)
        low = np.concatenate(
            [state_low, np.full((n, 2), -span), np.zeros((n, rays), np.float32)], axis=1
        )
        high = np.concatenate(
            [state_high, np.full((n, 2), span), np.full((n, rays), np.float32(self.config.lidar_range))], axis=1
        )
        self.observation_space = Box(
            np.broadcast_to(low, (num_envs, n, self.obs_dim)),
            np.broadcast_to(high, (num_envs, n, self.obs_dim)),
            dtype=np.float32,
        )
        self.action_space = MultiDiscrete(np.broadcast_to(self.n_actions, (num_envs, n)).copy())
        self._seed = seed
        self._rngs = self._generators(seed)
        self._targets = np.zeros((num_envs, n, 2))
        self._distance = np.zeros((num_envs, n))
        self._cycles = np.zeros(num_envs, dtype=np.int64)
        self._arrived = np.zeros((num_envs, n), dtype=bool)
        self._mask = self._all_permitted
        self._started = False

    # --- episodes --------------------------------------------------------------------------------

    def reset(
        self,
        seed: int | None = None,
        poses: ArrayLike | None = None,
        targets: ArrayLike | None = None,
    ) -> NDArray[np.float32]:
        """Start every swarm; return the first observations (B, N, obs_dim).

        Args:
            seed: reseed the swarms' generators (None keeps them going; the first reset uses the
                constructor's seed).
            poses: (B, N, 3) starts (x, y, theta) instead of random free ones.
            targets: (B, N, 2) targets instead of random free ones.

        Raises:
            ValueError: poses or targets of the wrong shape, non-finite, or outside the walls.
        """
        if seed is not None:
            self._rngs = self._generators(seed)
        given_poses = None if poses is None else self._checked(poses, 3, "poses")
        given_targets = None if targets is None else self._checked(targets, 2, "targets")
        self._start(np.arange(self.num_envs), given_poses, given_targets)
        self._started = True
        return self._observe()

    def step(
        self, actions: ArrayLike
    ) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]]:
        """Move every swarm one control period; auto-reset the swarms that finished.

        Returns:
            obs (B, N, obs_dim), rewards (B, N), terminations (B, N), truncations (B, N), infos.

        Raises:
            ValueError: before ``reset``, or actions that are not (B, N) integers of each robot's space.
        """
        if not self._started:
            raise ValueError("call reset() before step()")
        actions = self._checked_actions(actions)
        active = ~self._arrived
        applied = np.where(active, actions, self._stop)
        hit = self.backend.step(applied)
        self._cycles += 1
        distance = np.linalg.norm(self.backend.positions() - self._targets, axis=-1)
        rewards, arrived_now = period_rewards(
            self._distance, distance, hit, applied == self._stop, active,
            self.arrival_radius, self.arrival_bonus, self.collision_penalty,
        )
        self._distance = distance
        self._arrived |= arrived_now
        terminations, truncations, done = episode_ends(self._arrived, self._cycles, self.max_cycles)
        obs = self._observe()
        final = obs
        if done.any():
            final = obs.copy()
            self._start(np.flatnonzero(done), None, None)
            obs = self._observe()
        infos = {
            "action_mask": self._mask,
            "collisions": hit.astype(np.int32),
            "active": active,
            "reset": done,
            "final_observation": final,
        }
        return obs, rewards, terminations, truncations, infos

    def set_targets(self, targets: ArrayLike) -> None:
        """Replace the targets (B, N, 2, m) of every swarm; the next step's reward and observation use them.

        Progress is measured from the current distance to the new target, and a robot whose target
        moved is active again (its arrival is cleared).

        Raises:
            ValueError: targets of the wrong shape, non-finite, or outside the walls.
        """
        new = self._checked(targets, 2, "targets")
        moved = (new != self._targets).any(axis=-1)
        self._targets = new
        self._distance = np.linalg.norm(self.backend.positions() - new, axis=-1)
        self._arrived &= ~moved

    # --- what a learner reads ------------------------------------------------------------------

    @property
    def action_mask(self) -> NDArray[np.int8]:
        """(B, N, A) int8 masks of the current state (1 = permitted by the lidar gate)."""
        return self._mask

    @property
    def targets(self) -> NDArray[np.float64]:
        """(B, N, 2) targets in force (a copy)."""
        return self._targets.copy()

    def poses(self) -> NDArray[np.float64]:
        """(B, N, 3) x, y (m) and heading (rad) of every robot."""
        return np.concatenate([self.backend.positions(), self.backend.headings()[..., None]], axis=-1)

    def lidar(self) -> NDArray[np.float64]:
        """(B, N, R) lidar ranges (m) of the current state (a copy)."""
        return self.backend.lidar().copy()

    # --- internals -----------------------------------------------------------------------------

    def _generators(self, seed: int | None) -> list[np.random.Generator]:
        return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(self.num_envs)]

    def _start(
        self,
        swarms: NDArray[np.intp],
        poses: NDArray[np.float64] | None,
        targets: NDArray[np.float64] | None,
    ) -> None:
        """New episodes for ``swarms``: the given poses/targets, else draws from each swarm's generator."""
        world = self.backend.world
        if poses is None or targets is None:
            draws = [
                (
                    world.random_poses(self._rngs[s]) if poses is None else None,
                    world.random_poses(self._rngs[s])[:, :2] if targets is None else None,
                )
                for s in swarms.tolist()
            ]
            if poses is None:
                poses = np.stack([p for p, _ in draws])
            if targets is None:
                targets = np.stack([t for _, t in draws])
        self.backend.place(swarms, poses)
        self._targets[swarms] = targets
        self._distance[swarms] = np.linalg.norm(self.backend.positions()[swarms] - targets, axis=-1)
        self._cycles[swarms] = 0
        self._arrived[swarms] = False

    def _observe(self) -> NDArray[np.float32]:
        """Observations of every swarm (and the masks of the same state)."""
        lidar = self.backend.lidar()
        state = np.minimum(np.maximum(self.backend.state(), self._state_low), self._state_high)
        obs = np.empty((self.num_envs, self.n_agents, self.obs_dim), dtype=np.float32)
        k = len(STATE)
        obs[..., :k] = state
        obs[..., k : k + 2] = self._targets - self.backend.positions()
        obs[..., k + 2 :] = lidar
        if self.gate is None:
            self._mask = self._all_permitted
        else:
            b, n = self.num_envs, self.n_agents
            self._mask = self.gate.masks(
                lidar.reshape(b * n, -1), self.backend.headings().reshape(-1)
            ).reshape(b, n, -1)
        return obs

    def _checked(self, values: ArrayLike, width: int, name: str) -> NDArray[np.float64]:
        """(B, N, width) finite array inside the walls, or a ValueError saying what is wrong."""
        shape = (self.num_envs, self.n_agents, width)
        arr = np.asarray(values, dtype=np.float64)
        if arr.shape != shape or not np.isfinite(arr).all():
            what = "x, y, theta" if width == 3 else "x, y"
            raise ValueError(f"{name} must be a finite {shape} array of {what}; got shape {arr.shape}")
        limit = self.config.arena_size / 2.0 - self.config.agent_radius
        if (np.abs(arr[..., :2]) > limit + 1e-9).any():
            raise ValueError(f"{name} must lie inside the walls, |x|, |y| <= {limit:g} m")
        return arr.copy()

    def _checked_actions(self, actions: ArrayLike) -> NDArray[np.int64]:
        arr = np.asarray(actions)
        shape = (self.num_envs, self.n_agents)
        if arr.shape != shape or not np.issubdtype(arr.dtype, np.integer):
            raise ValueError(
                f"actions must be a {shape} integer array, one per robot of each swarm; "
                f"got shape {arr.shape}, dtype {arr.dtype}"
            )
        bad = (arr < 0) | (arr >= self.n_actions)
        if bad.any():
            s, i = (int(v) for v in np.argwhere(bad)[0])
            raise ValueError(
                f"action {int(arr[s, i])} of swarm {s}, agent {i} ({self.agent_types[i]}) "
                f"is not in 0..{self.n_actions[i] - 1}"
            )
        return arr.astype(np.int64, copy=False)


def period_rewards(
    before: NDArray[np.float64],
    after: NDArray[np.float64],
    hit: NDArray[Any],
    stopped: NDArray[np.bool_],
    active: NDArray[np.bool_],
    arrival_radius: float,
    arrival_bonus: float,
    collision_penalty: float,
) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
    """The reward of one period and who arrived in it, (B, N) arrays (the module docstring's rule).

    Args:
        before, after: distances to the targets at the period's start and end (m).
        hit: 1 where the robot touched a wall, obstacle or robot in the period.
        stopped: where the robot's applied action was ``stop``.
        active: robots not yet arrived (the others get 0 and cannot arrive again).

    Returns:
        (rewards float32, arrived_now bool). Shared with every adapter that gives a learner this
        reward over another simulator (``app/rl_vec_env.py``'s single-env swarms).
    """
    arrived_now = active & (after <= arrival_radius) & stopped
    reward = before - after - collision_penalty * hit + arrival_bonus * arrived_now
    return np.where(active, reward, 0.0).astype(np.float32), arrived_now


def episode_ends(
    arrived: NDArray[np.bool_], cycles: NDArray[np.int64], max_cycles: int
) -> tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.bool_]]:
    """(terminations (B, N), truncations (B, N), done (B,)) of swarms whose robots have
    ``arrived`` after ``cycles`` periods: the module docstring's episode rule."""
    terminations = arrived.copy()
    truncations = ~terminations & (cycles >= max_cycles)[:, None]
    return terminations, truncations, (terminations | truncations).all(axis=1)


def batched_env(
    num_envs: int,
    agent_types: str | Sequence[str] = "holonomic",
    n_agents: int | None = None,
    backend: str = "kinematic",
    seed: int | None = None,
    **world: Any,
) -> BatchedSwarmEnv:
    """B swarms stepped at once for learning (see ``nlswarm_mj/sim/batched_env.py``'s docstring)."""
    return BatchedSwarmEnv(num_envs, agent_types, n_agents, backend, seed, **world)
