"""The kinematic baseline: the same world as the MuJoCo backend, with plain kinematics in numpy.

It is what the physics is compared against (the source paper's environment was kinematic), so it
keeps the physics backend's contract exactly: the same WorldConfig, actions, observations, lidar
geometry (rays from the robot's centre, ray r at body angle 2*pi*r/R, capped at lidar_range) and
a comparable top-down picture. A step is vectorised over agents and substeps; Python loops run
only over agents when rendering or placing them at reset.

The motion models are ``kinematic_motion`` (documented there) and the contacts, lidar and free
placement ``kinematic_world``: the batched env (``batched_kinematic``) steps the same code.

Robots are discs of ``agent_radius``. At the end of each period, overlaps with the walls (inner
faces at ±arena_size/2), box obstacles and other robots are pushed back out; a robot that was
pushed reports a collision for the period, and its measured velocity is what it really moved.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from nlswarm_mj.sim import overlay
from nlswarm_mj.agents import SPECS
from nlswarm_mj.sim.backends.base import StepReport
from nlswarm_mj.sim.backends.kinematic_motion import BICYCLE_ACCEL, STATE, SUBSTEPS, Motion, wrap  # noqa: F401 (BICYCLE_ACCEL: public here too)
from nlswarm_mj.sim.backends.kinematic_world import KinematicWorld
from nlswarm_mj.sim.world import WorldConfig

# Columns of the full state matrix; each type's observation picks its columns (Table I order).
_STATE = STATE
_OBS_COLUMNS: dict[str, NDArray[np.intp]] = {
    name: np.array([_STATE.index(c) for c in spec.observation]) for name, spec in SPECS.items()
}
_FLOOR = np.array([200, 200, 200], dtype=np.uint8)
_FLOOR_ALT = np.array([185, 185, 185], dtype=np.uint8)
_WALL = (115, 115, 128)


class KinematicBackend:
    """Vectorised kinematic simulator of a swarm (see the module docstring for the models).

    Args:
        config: the world; its agent types, speeds, control period, lidar and arena.
    """

    substeps: int = SUBSTEPS

    def __init__(self, config: WorldConfig) -> None:
        self.config = config
        types = np.array(config.agent_types)
        n = config.n_agents
        self._n_actions = np.array([len(SPECS[t].actions) for t in config.agent_types])
        self._obs_groups = [
            (np.flatnonzero(types == name), cols)
            for name, cols in _OBS_COLUMNS.items()
            if (types == name).any()
        ]
        self._motion = Motion(config, config.agent_types)
        self._world = KinematicWorld(config)
        self._half = config.arena_size / 2.0
        self._radius = config.agent_radius
        self._background: dict[tuple[int, int], Image.Image] = {}

        self._pos = np.zeros((n, 2))
        self._theta = np.zeros(n)
        self._vel = np.zeros((n, 2))
        self._v = np.zeros(n)
        self._omega = np.zeros(n)
        self._steer = np.zeros(n)
        self._lidar: NDArray[np.float64] | None = None

    # --- Backend protocol ----------------------------------------------------------------------

    def reset(self, rng: np.random.Generator, poses: NDArray[np.float64] | None = None) -> None:
        """Place the robots at ``poses`` (N×3: x, y, theta) or at random free poses drawn from ``rng``.

        Raises:
            ValueError: poses of the wrong shape, non-finite, or outside the walls; or no free
                random placement found (too many robots or obstacles for the arena).
        """
        n = self.config.n_agents
        if poses is None:
            poses = self._world.random_poses(rng)
        poses = np.asarray(poses, dtype=np.float64)
        if poses.shape != (n, 3) or not np.isfinite(poses).all():
            raise ValueError(
                f"poses must be a finite {n}×3 array of x, y, theta; got shape {poses.shape}"
            )
        limit = self._half - self._radius
        if (np.abs(poses[:, :2]) > limit + 1e-9).any():
            raise ValueError(
                f"poses must keep every robot inside the walls, |x|, |y| <= {limit} m; got {poses[:, :2].tolist()}"
            )
        self._pos = poses[:, :2].copy()
        self._theta = wrap(poses[:, 2].copy())
        self._vel[:] = 0.0
        self._v[:] = 0.0
        self._omega[:] = 0.0
        self._steer[:] = 0.0
        self._lidar = None

    def step(self, actions: NDArray[np.int64]) -> StepReport:
        """Hold one action per agent for one control period; return per-agent collisions."""
        actions = np.asarray(actions)
        n = self.config.n_agents
        if actions.shape != (n,) or not np.issubdtype(actions.dtype, np.integer):
            raise ValueError(f"actions must be {n} integers, one per agent; got {actions!r}")
        bad = (actions < 0) | (actions >= self._n_actions)
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(
                f"action {int(actions[i])} is not in 0..{self._n_actions[i] - 1} for agent {i} "
                f"({self.config.agent_types[i]})"
            )
        move = self._motion.advance(actions, self._theta, self._v, self._steer)
        T = self.config.control_dt
        # One control period moves a robot at most ~0.1 m, under its radius, so resolving contacts
        # once at the end of the period cannot tunnel through a wall or another robot.
        new_pos, hit = self._world.resolve(self._pos + move.displacement)
        self._vel = (new_pos - self._pos) / T
        self._pos = new_pos
        self._theta = wrap(self._theta + move.turn)
        # blocked robots move (and the bicycle keeps rolling) only as far as they could
        v_end = self._motion.blocked_speed(self._vel, self._theta, hit, move.v)
        omega_end, steer_end = move.omega, move.steer
        self._v, self._omega, self._steer = v_end, omega_end, steer_end
        self._lidar = None
        report = StepReport(collisions=hit.astype(np.int32))
        if not (
            np.isfinite(self._pos).all()
            and np.isfinite(self._theta).all()
            and np.isfinite(v_end).all()
        ):
            report.diverged = True
            report.warnings.append("kinematic state became non-finite")
        return report

    def observations(self) -> list[NDArray[np.float32]]:
        """One float32 observation per agent, components as ``agents.SPECS[type].observation``."""
        state = np.empty((self.config.n_agents, len(_STATE)), dtype=np.float32)
        state[:, 0:2] = self._pos
        state[:, 2] = self._theta
        state[:, 3] = self._steer
        state[:, 4] = self._v
        state[:, 5] = self._omega
        state[:, 6:8] = self._vel
        out: list[NDArray[np.float32]] = [None] * self.config.n_agents  # type: ignore[list-item]
        for rows, cols in self._obs_groups:  # one gather per agent type, then row views
            block = state[rows][:, cols]
            for i, row in zip(rows.tolist(), block):
                out[i] = row
        return out

    def poses(self) -> NDArray[np.float64]:
        """N×3 array of x, y (m) and heading theta (rad, in [-pi, pi))."""
        return np.column_stack([self._pos, self._theta])

    def lidar(self) -> NDArray[np.float64]:
        """N×R ranges (m) by ray casting from each robot's centre; no hit reads lidar_range."""
        if self._lidar is None:
            self._lidar = self._world.cast_rays(self._pos, self._theta)
        return self._lidar.copy()

    def render(
        self,
        width: int,
        height: int,
        targets: NDArray[np.float64] | None = None,
        trails: list[NDArray[np.float64]] | None = None,
        camera: str = "top",
    ) -> NDArray[np.uint8]:
        """Top-down picture drawn with ``overlay``: floor, walls, obstacles, trails, targets, robots.

        Robots are discs in their type's colour with a white heading mark at the front and their
        index K just above, as the MuJoCo renderer draws them. There is no perspective view: a
        kinematic robot is a disc, with no body to look at.

        Raises:
            ValueError: a camera other than "top".
        """
        if camera != "top":
            raise ValueError(
                f"the kinematic simulator draws only the top view, not camera {camera!r}; "
                "use the mujoco simulator for the perspective view"
            )
        cfg = self.config
        image = self._static_background(width, height).copy()
        draw = ImageDraw.Draw(image)
        project = overlay.top_view(cfg.arena_size, width, height)
        overlay.draw_floor_marks(draw, project, cfg.agent_types, targets, trails)
        r = cfg.agent_radius
        r_px = max(2.0, r * overlay.pixels_per_metre(cfg.arena_size, width, height, overlay.TOP_VIEW_MARGIN))
        heading = np.column_stack([np.cos(self._theta), np.sin(self._theta)]) * r
        tails, tips = project(self._pos + 0.55 * heading), project(self._pos + 0.95 * heading)
        for i, (cx, cy) in enumerate(project(self._pos)):
            overlay.draw_disc(draw, cx, cy, r_px, overlay.AGENT_COLORS[cfg.agent_types[i]])
            draw.line([tuple(tails[i]), tuple(tips[i])], fill=(242, 242, 242), width=max(1, int(r_px // 4)))
        beside = np.column_stack([self._pos[:, 0], self._pos[:, 1] + r, np.zeros(len(self._pos))])
        overlay.draw_labels(draw, project, beside)
        return np.array(image)

    def close(self) -> None:
        """Nothing to free: the kinematic world is plain arrays."""

    # --- internals -----------------------------------------------------------------------------

    def _static_background(self, width: int, height: int) -> Image.Image:
        """Floor (1 m checker), walls and obstacles at this size, drawn once and cached."""
        key = (width, height)
        if key not in self._background:
            cfg = self.config
            margin = overlay.TOP_VIEW_MARGIN
            scale = overlay.pixels_per_metre(cfg.arena_size, width, height, margin)
            cols = (np.arange(width) + 0.5 - width / 2.0) / scale
            rows = (height / 2.0 - np.arange(height) - 0.5) / scale
            checker = (np.floor(cols)[None, :] + np.floor(rows)[:, None]) % 2 == 1
            image = Image.fromarray(np.where(checker[..., None], _FLOOR_ALT, _FLOOR).astype(np.uint8))
            draw = ImageDraw.Draw(image)
            h, t = self._half, 0.1
            walls = [
                (-h - t, -h - t, h + t, -h),
                (-h - t, h, h + t, h + t),
                (-h - t, -h, -h, h),
                (h, -h, h + t, h),
            ]
            boxes = walls + [
                (o.x - o.half_x, o.y - o.half_y, o.x + o.half_x, o.y + o.half_y)
                for o in cfg.obstacles
            ]
            for x0, y0, x1, y1 in boxes:
                (a, b), (c, d) = overlay.world_to_pixel(
                    [[x0, y1], [x1, y0]], cfg.arena_size, width, height, margin
                )
                draw.rectangle([a, b, c, d], fill=_WALL)
            self._background[key] = image
        return self._background[key]
