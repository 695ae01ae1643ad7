"""nlswarm_v0: a swarm of ground robots (holonomic, tank, bicycle) as a PettingZoo environment.

Create it with ``nlswarm_mj.env(**kwargs)`` (AEC) or ``nlswarm_mj.parallel_env(**kwargs)``
(parallel); both step the same simulator backend: MuJoCo physics (``backend="mujoco"``) or the
kinematic baseline (``backend="kinematic"``).

Agents:
    ``agent_0 … agent_{N-1}``; the user's "agent K" is ``agent_K`` and renders are labelled K.
    In the AEC env the agents act in that order; their actions are buffered and the whole swarm
    moves one control period (``control_dt``) when the last agent of the cycle has acted.

Observation space (float32 ``Box``, per agent type; the source paper's Table I):
    holonomic ``(x, y, vx, vy)``; tank ``(x, y, theta, v, omega)``; bicycle
    ``(x, y, theta, steer, v, omega)``. Metres, radians, m/s, rad/s. Bounds: x, y within the walls
    (±arena_size/2); theta ±pi; steer ±``STEER_HEADROOM`` × ``agents.BICYCLE_MAX_STEER``;
    speeds and yaw rates within ``VELOCITY_HEADROOM`` times the commanded maximum (contacts can
    push a robot faster than it drives). A backend value outside the bounds is clipped and
    reported in ``infos[agent]["warnings"]``.

Action space (``Discrete``):
    holonomic 5: up, down, left, right (world +y, -y, -x, +x), stop; tank 5: forward, backward,
    rotate_left, rotate_right, stop; bicycle 7: forward, backward, steer_hard_left, steer_left,
    steer_right, steer_hard_right (±30°, ±15°, each driving forward), stop. The Table I actions of the
    source paper, plus a trailing ``stop`` (zero set-points) for every type, so that a robot that
    has reached its target can hold it. See ``agents.SPECS``.

Infos (per agent, after every full cycle):
    ``action_mask`` int8, 1 = permitted (lidar gating, ``gating.LidarGate``; all ones when
    ``gating=False``); ``collisions`` 1 if the robot touched a wall, obstacle or robot in the last
    period; ``warnings`` the simulator's warnings of that period (shared by all agents);
    ``diverged`` True when the simulation blew up — then every agent is terminated.

Rewards:
    ``-distance`` (m) from the robot to its target when one is set with
    ``env.unwrapped.set_targets(targets)`` (N×2, NaN rows = no target), else 0. Targets stay
    until set again (``None`` clears them).

Episode:
    truncated for all agents after ``max_cycles`` cycles; terminated only on divergence.
    ``reset(seed=None, options=None)``: random free poses from ``numpy.random.default_rng(seed)``,
    or ``options={"poses": N×3 array}`` (x, y, theta); other option keys are ignored.

Arguments (keyword only; anything else is refused):
    agent_types ("holonomic" | "tank" | "bicycle" | "mixed" | list, default "holonomic"),
    n_agents (10, or the list's length), backend ("mujoco" | "kinematic"), render_mode
    (None | "rgb_array"), max_cycles (500), arena_size (10.0 m), obstacles (``config.Obstacle``
    or (x, y[, half_x, half_y]) tuples), lidar_rays (8), lidar_range (3.0 m), clearance
    (0.5 m of free gap for gating), gate_cone (pi/4: half-angle of the rays that cover a
    direction of motion, ``gating.LidarGate``), gating (True), control_dt (0.1 s), render_width (320 px),
    render_height (240 px), render_camera ("top" | "perspective": straight down, or from the
    side with bodies, wheels and shadows, MuJoCo only), trails (False: draw each robot's path
    when rendering).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium.spaces import Box, Discrete
from numpy.typing import ArrayLike, NDArray
from pettingzoo import AECEnv, ParallelEnv
from pettingzoo.utils import AgentSelector, wrappers

from nlswarm_mj.agents import BICYCLE_MAX_STEER, SPECS, check_agent_types
from nlswarm_mj.sim.backends import BACKENDS, Backend, make_backend
from nlswarm_mj.sim.backends.base import CAMERAS
from nlswarm_mj.sim.world import Obstacle, WorldConfig
from nlswarm_mj.sim.gating import DEFAULT_CONE, LidarGate

METADATA: dict[str, Any] = {
    "name": "nlswarm_v0",
    "render_modes": ["rgb_array"],
    "render_fps": 10,
    "is_parallelizable": True,
}

VELOCITY_HEADROOM = 3.0
"""Observation bounds on speeds and yaw rates, as a multiple of the largest commanded value."""
STEER_HEADROOM = 1.05
"""Bound on the steering angle as a multiple of its limit: MuJoCo's soft joint limit lets the
physical hinge pass ±30° by about 1 % when it is driven hard against it."""

ARGUMENTS: dict[str, Any] = {
    "agent_types": "holonomic",
    "n_agents": None,
    "backend": "mujoco",
    "render_mode": None,
    "max_cycles": 500,
    "arena_size": 10.0,
    "obstacles": (),
    "lidar_rays": 8,
    "lidar_range": 3.0,
    "clearance": 0.5,
    "gate_cone": DEFAULT_CONE,
    "gating": True,
    "control_dt": 0.1,
    "render_width": 320,
    "render_height": 240,
    "render_camera": "top",
    "trails": False,
}
"""Keyword arguments of both envs and their defaults (n_agents None = 10, or the list's length)."""

DEFAULT_N_AGENTS = 10


def observation_bounds(
    agent_type: str, config: WorldConfig, columns: Sequence[str] | None = None
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Honest float32 bounds of one type's state components ``columns`` (default: its Table I observation)."""
    h = config.arena_size / 2.0
    speed = {
        "holonomic": config.holonomic_speed,
        "tank": config.tank_speed,
        "bicycle": config.bicycle_speed,
    }[agent_type]
    turn = {
        "holonomic": config.tank_turn_rate,  # a holonomic robot does not turn; bound its yaw rate anyway
        "tank": config.tank_turn_rate,
        "bicycle": config.bicycle_speed / config.bicycle_wheelbase * np.tan(BICYCLE_MAX_STEER),
    }[agent_type]
    bound = {
        "x": h,
        "y": h,
        "theta": np.pi,
        "steer": STEER_HEADROOM * BICYCLE_MAX_STEER,
        "v": VELOCITY_HEADROOM * speed,
        "vx": VELOCITY_HEADROOM * speed,
        "vy": VELOCITY_HEADROOM * speed,
        "omega": VELOCITY_HEADROOM * turn,
    }
    names = SPECS[agent_type].observation if columns is None else columns
    high = np.array([bound[c] for c in names], dtype=np.float32)
    return -high, high


def _obstacles(items: Sequence[Obstacle | Sequence[float]]) -> tuple[Obstacle, ...]:
    """Obstacles from ``Obstacle`` objects or (x, y[, half_x, half_y]) rows in metres."""
    out = []
    for item in items:
        if isinstance(item, Obstacle):
            out.append(item)
            continue
        row = (
            np.asarray(item, dtype=np.float64)
            if not isinstance(item, (str, bytes))
            else np.array([])
        )
        if row.ndim != 1 or len(row) not in (2, 4) or not np.isfinite(row).all():
            raise ValueError(
                f"an obstacle must be an Obstacle or (x, y[, half_x, half_y]) in metres, got {item!r}"
            )
        out.append(Obstacle(*row.tolist()))
    return tuple(out)


def swarm_size(agent_types: Any, n_agents: int | None) -> Any:
    """``n_agents``, or when None the length of an ``agent_types`` list (else DEFAULT_N_AGENTS)."""
    if n_agents is not None:
        return n_agents
    return len(agent_types) if isinstance(agent_types, (list, tuple)) else DEFAULT_N_AGENTS


def world_config(arguments: dict[str, Any], n_agents: int) -> WorldConfig:
    """The world of validated env ``arguments`` (the keys of ARGUMENTS) for ``n_agents`` robots.

    Raises:
        ValueError: bad agent types, a world WorldConfig refuses, or a clearance the lidar cannot see.
    """
    a = arguments
    config = WorldConfig(
        agent_types=check_agent_types(a["agent_types"], n_agents),
        arena_size=float(a["arena_size"]),
        obstacles=_obstacles(a["obstacles"]),
        control_dt=float(a["control_dt"]),
        lidar_rays=int(a["lidar_rays"]),
        lidar_range=float(a["lidar_range"]),
    )
    reach = config.lidar_range - config.agent_radius
    if not 0 <= a["clearance"] < reach:
        raise ValueError(
            f"clearance must be in [0, {reach:g}) m so that the lidar (range {config.lidar_range} m "
            f"from the centre of a robot of radius {config.agent_radius} m) can see it; got {a['clearance']!r}"
        )
    return config


def lidar_gate(agent_types: Sequence[str], config: WorldConfig, arguments: dict[str, Any]) -> LidarGate | None:
    """The env's lidar gate over robots of ``agent_types`` (None when ``arguments["gating"]`` is off)."""
    if not arguments["gating"]:
        return None
    return LidarGate(
        agent_types,
        config.lidar_rays,
        arguments["clearance"],
        config.agent_radius,
        config.bicycle_wheelbase,
        float(arguments["gate_cone"]),
    )


class _EnvCore:
    """What both PettingZoo envs share: config, backend, spaces, gating, targets, trails.

    Each full control step it computes every agent's observation, reward and info at once.
    """

    def __init__(self, kwargs: dict[str, Any]) -> None:
        unknown = sorted(set(kwargs) - set(ARGUMENTS))
        if unknown:
            raise ValueError(f"unknown argument(s) {unknown}; allowed: {', '.join(ARGUMENTS)}")
        a = {**ARGUMENTS, **kwargs}
        n = swarm_size(a["agent_types"], a["n_agents"])
        if a["backend"] not in BACKENDS:
            raise ValueError(
                f"unknown backend {a['backend']!r}; allowed: {', '.join(repr(b) for b in BACKENDS)}"
            )
        if a["render_mode"] is not None and a["render_mode"] not in METADATA["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {METADATA['render_modes']}, got {a['render_mode']!r}"
            )
        if a["render_camera"] not in CAMERAS:
            raise ValueError(f"unknown render_camera {a['render_camera']!r}; allowed: {', '.join(CAMERAS)}")
        if a["render_camera"] != "top" and a["backend"] != "mujoco":
            raise ValueError(
                f"render_camera {a['render_camera']!r} needs backend 'mujoco': the {a['backend']} "
                "one draws only the top view"
            )
        for key in ("max_cycles", "render_width", "render_height"):
            if not isinstance(a[key], int) or isinstance(a[key], bool) or a[key] < 1:
                raise ValueError(f"{key} must be a whole number >= 1, got {a[key]!r}")
        self.config = world_config(a, n)
        types = self.config.agent_types
        self.args = a
        self.render_mode = a["render_mode"]
        self.max_cycles = a["max_cycles"]
        self.agent_names = [f"agent_{i}" for i in range(n)]
        self.n_actions = np.array([len(SPECS[t].actions) for t in types])
        self.n_actions_u = self.n_actions.astype(np.uint64)
        self.observation_spaces = {
            name: Box(*observation_bounds(t, self.config), dtype=np.float32)
            for name, t in zip(self.agent_names, types)
        }
        self.action_spaces = {
            name: Discrete(len(SPECS[t].actions)) for name, t in zip(self.agent_names, types)
        }
        self._low = [self.observation_spaces[name].low for name in self.agent_names]
        self._high = [self.observation_spaces[name].high for name in self.agent_names]
        self._low_flat, self._high_flat = np.concatenate(self._low), np.concatenate(self._high)
        self._symmetric = bool(np.array_equal(self._low_flat, -self._high_flat))
        self._n_actions_list = self.n_actions.tolist()
        self._all_permitted = np.ones((n, int(self.n_actions.max())), dtype=np.int8)
        self._one_width = bool((self.n_actions == self.n_actions.max()).all())
        self._zero_rewards = [0.0] * n
        self._has_targets = False
        self.gate = lidar_gate(types, self.config, a)
        self.backend: Backend = make_backend(self.config, a["backend"])
        self.targets = np.full((n, 2), np.nan)
        self._trail: list[NDArray[np.float64]] = []
        self.observations: list[NDArray[np.float32]] = []
        self.rewards: list[float] = [0.0] * n
        self.infos: list[dict[str, Any]] = []

    def reset(self, seed: int | None, options: dict | None) -> None:
        poses = None if options is None else options.get("poses")
        self.backend.reset(
            np.random.default_rng(seed),
            None if poses is None else np.asarray(poses, dtype=np.float64),
        )
        self._trail = [self.backend.poses()[:, :2]] if self.args["trails"] else []
        self._collect(np.zeros(self.config.n_agents, dtype=np.int32), [], False)

    def step(self, actions: NDArray[np.int64]) -> bool:
        """Move the swarm one control period; return True when it diverged."""
        report = self.backend.step(actions)
        if self.args["trails"]:
            self._trail.append(self.backend.poses()[:, :2])
        self._collect(report.collisions, report.warnings, report.diverged)
        return report.diverged

    def check_action(self, agent: str, action: Any) -> int:
        """The action as an int, or a ValueError saying why it is not in the agent's space."""
        space = self.action_spaces[agent]
        if not space.contains(action):
            i = self.agent_names.index(agent)
            raise ValueError(
                f"action {action!r} is not in {space} for {agent} ({self.config.agent_types[i]})"
            )
        return int(action)

    def set_targets(self, targets: ArrayLike | None) -> None:
        """Target (x, y) of each robot for the reward, N×2 in metres; NaN rows (or None) = no target."""
        n = self.config.n_agents
        if targets is None:
            self.targets = np.full((n, 2), np.nan)
            self._has_targets = False
            self.rewards = self._zero_rewards
            return
        t = np.asarray(targets, dtype=np.float64)
        if t.shape != (n, 2):
            raise ValueError(
                f"targets must be an {n}×2 array of x, y (NaN rows = no target), got shape {t.shape}"
            )
        if np.isinf(t).any():
            raise ValueError("targets must be finite or NaN, got infinite values")
        self.targets = t.copy()
        self._has_targets = bool(np.isfinite(t).any())
        self.rewards = self._rewards()

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode is None:
            gymnasium.logger.warn(
                "render() was called without a render_mode; pass render_mode='rgb_array'."
            )
            return None
        trails = None
        if self.args["trails"] and self._trail:
            path = np.stack(self._trail, axis=1)  # N × K × 2
            trails = list(path)
        targets = self.targets if np.isfinite(self.targets).any() else None
        return self.backend.render(
            self.args["render_width"], self.args["render_height"], targets, trails,
            self.args["render_camera"],
        )

    def _rewards(self) -> list[float]:
        if not self._has_targets:
            return self._zero_rewards
        dist = np.linalg.norm(self.backend.poses()[:, :2] - self.targets, axis=1)
        return np.where(np.isnan(dist), 0.0, -dist).tolist()

    def _collect(self, collisions: NDArray[np.int32], warnings: list[str], diverged: bool) -> None:
        obs = self.backend.observations()
        flat = np.concatenate(obs)
        if not (
            (np.abs(flat) <= self._high_flat).all()
            if self._symmetric
            else ((flat >= self._low_flat).all() and (flat <= self._high_flat).all())
        ):  # NaN fails too
            clipped = []
            for i, o in enumerate(obs):
                if not ((o >= self._low[i]).all() and (o <= self._high[i]).all()):
                    clipped.append(self.agent_names[i])
                    obs[i] = np.clip(np.nan_to_num(o), self._low[i], self._high[i]).astype(
                        np.float32
                    )
            warnings = [*warnings, f"observation out of bounds, clipped: {', '.join(clipped)}"]
        self.observations = obs
        self.rewards = self._rewards()
        if self.gate is not None:
            masks = self.gate.masks(self.backend.lidar(), self.backend.poses()[:, 2])
        else:
            masks = self._all_permitted.copy()
        diverged = bool(diverged)
        rows = (
            list(masks) if self._one_width else [m[:k] for m, k in zip(masks, self._n_actions_list)]
        )
        self.infos = [
            {"action_mask": mask, "collisions": c, "warnings": list(warnings), "diverged": diverged}
            for mask, c in zip(rows, collisions.tolist())
        ]


class _EnvFacade:
    """Members both PettingZoo forms share; they only forward to the ``_EnvCore``."""

    _core: _EnvCore

    def _build(self, kwargs: dict[str, Any]) -> None:
        self._core = _EnvCore(kwargs)
        self.render_mode = self._core.render_mode
        self.possible_agents = list(self._core.agent_names)
        self.agents: list[str] = []
        self._index = {name: i for i, name in enumerate(self.possible_agents)}
        self.num_cycles = 0

    @property
    def max_cycles(self) -> int:
        """Cycles after which every agent is truncated."""
        return self._core.max_cycles

    @max_cycles.setter
    def max_cycles(self, value: int) -> None:
        self._core.max_cycles = value

    @property
    def backend(self) -> Backend:
        """The simulator backend (MuJoCo or kinematic)."""
        return self._core.backend

    @property
    def config(self) -> WorldConfig:
        """The world the backend simulates."""
        return self._core.config

    def observation_space(self, agent: str) -> Box:
        return self._core.observation_spaces[agent]

    def action_space(self, agent: str) -> Discrete:
        return self._core.action_spaces[agent]

    def set_targets(self, targets: ArrayLike | None) -> None:
        """Target (x, y) per robot for the rewards, N×2 metres; NaN rows or None = no target."""
        self._core.set_targets(targets)

    def render(self) -> NDArray[np.uint8] | None:
        """The top-down frame (H×W×3 uint8) with targets and, if enabled, trails; None without render_mode."""
        return self._core.render()

    def close(self) -> None:
        """Free the backend's renderer and simulator."""
        self._core.backend.close()


class SwarmEnv(_EnvFacade, AECEnv):
    """The AEC form of nlswarm_v0 (see the module docstring)."""

    metadata = METADATA

    def __init__(self, **kwargs: Any) -> None:
        super().__init__()
        self._build(kwargs)
        self._actions = np.zeros(len(self.possible_agents), dtype=np.int64)

    def reset(self, seed: int | None = None, options: dict | None = None) -> None:
        self._core.reset(seed, options)
        self.agents = list(self.possible_agents)
        self.rewards = dict.fromkeys(self.agents, 0.0)
        self._cumulative_rewards = dict.fromkeys(self.agents, 0.0)
        self.terminations = dict.fromkeys(self.agents, False)
        self.truncations = dict.fromkeys(self.agents, False)
        self.infos = dict(zip(self.agents, self._core.infos))
        self.num_cycles = 0
        self._agent_selector = AgentSelector(self.agents)
        self.agent_selection = self._agent_selector.next()

    def observe(self, agent: str) -> NDArray[np.float32]:
        return self._core.observations[self._index[agent]]

    def step(self, action: Any) -> None:
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            self._was_dead_step(action)
            return
        self._actions[self._index[agent]] = self._core.check_action(agent, action)
        if self._agent_selector.is_last():
            diverged = self._core.step(self._actions)
            self.num_cycles += 1
            self.rewards = dict(zip(self.agents, self._core.rewards))
            self.infos = dict(zip(self.agents, self._core.infos))
            truncate = self.num_cycles >= self._core.max_cycles
            self.terminations = dict.fromkeys(self.agents, diverged)
            self.truncations = dict.fromkeys(self.agents, truncate)
        else:
            self._clear_rewards()
        self.agent_selection = self._agent_selector.next()
        self._cumulative_rewards[agent] = 0
        self._accumulate_rewards()


class SwarmParallelEnv(_EnvFacade, ParallelEnv):
    """The parallel form of nlswarm_v0: all agents act at once (see the module docstring)."""

    metadata = METADATA

    def __init__(self, **kwargs: Any) -> None:
        self._build(kwargs)

    def reset(self, seed: int | None = None, options: dict | None = None):
        self._core.reset(seed, options)
        self.agents = list(self.possible_agents)
        self.num_cycles = 0
        return dict(zip(self.agents, self._core.observations)), dict(
            zip(self.agents, self._core.infos)
        )

    def step(self, actions: dict[str, Any]):
        """Move every live agent by its action; all agents must be given one."""
        if not self.agents:
            return {}, {}, {}, {}, {}
        try:
            arr = np.array([actions[a] for a in self.agents])
        except KeyError:
            missing = [a for a in self.agents if a not in actions]
            raise ValueError(
                f"step() needs an action for every live agent; missing: {missing}"
            ) from None
        # int64 seen as uint64 puts negatives above every count: one comparison for both bounds
        if arr.dtype != np.int64 or np.count_nonzero(
            arr.view(np.uint64) >= self._core.n_actions_u
        ):
            for agent in self.agents:
                self._core.check_action(agent, actions[agent])
        diverged = self._core.step(arr.astype(np.int64, copy=False))
        self.num_cycles += 1
        truncate = self.num_cycles >= self._core.max_cycles
        agents = self.agents
        obs = dict(zip(agents, self._core.observations))
        rewards = dict(zip(agents, self._core.rewards))
        terminations = dict.fromkeys(agents, diverged)
        truncations = dict.fromkeys(agents, truncate)
        infos = dict(zip(agents, self._core.infos))
        if diverged or truncate:
            self.agents = []
        return obs, rewards, terminations, truncations, infos


def env(**kwargs: Any) -> AECEnv:
    """The AEC env nlswarm_v0, wrapped so that calls out of order fail clearly (see module docstring)."""
    return wrappers.OrderEnforcingWrapper(SwarmEnv(**kwargs))


def parallel_env(**kwargs: Any) -> SwarmParallelEnv:
    """The parallel env nlswarm_v0 (see module docstring)."""
    return SwarmParallelEnv(**kwargs)
