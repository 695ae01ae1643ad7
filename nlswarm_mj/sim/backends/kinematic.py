"""The kinematic baseline: the same world as the MuJoCo backend, with plain kinematics in numpy.

It is what the physics is compared against (the source paper's environment was kinematic), so it
keeps the physics backend's contract exactly: the same WorldConfig, actions, observations, lidar
geometry (rays from the robot's centre, ray r at body angle 2*pi*r/R, capped at lidar_range) and
a comparable top-down picture. A step is vectorised over agents and substeps; Python loops run
only over agents when rendering or placing them at reset.

Motion models (one control period = ``config.control_dt``, integrated in ``SUBSTEPS`` substeps,
all substeps of all agents at once):

- holonomic: a point whose world-frame velocity is set by the action (up +y, down -y,
  left -x, right +x at ``holonomic_speed``, stop 0); it never turns.
- tank: a unicycle; forward/backward set v = ±tank_speed with omega = 0, rotate_left/right set
  omega = ±tank_turn_rate with v = 0 (turning in place), stop v = omega = 0. Arcs are exact.
- bicycle: a kinematic bicycle with acceleration dynamics, referenced at the disc centre.
  Actions set a speed set-point (forward +bicycle_speed, backward -bicycle_speed, the steering
  primitives +bicycle_speed, stop 0) and a steering set-point (0 for forward, backward and stop,
  else ``BICYCLE_STEER_ANGLES``); speed and steering approach them at ``BICYCLE_ACCEL`` and
  ``BICYCLE_STEER_RATE``; heading rate = v / L * tan(steer), so a held steer drives a circle of
  radius L / tan(steer).

Robots are discs of ``agent_radius``. At the end of each period, overlaps with the walls (inner
faces at ±arena_size/2), box obstacles and other robots are pushed back out; a robot that was
pushed reports a collision for the period, and its measured velocity is what it really moved.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from nlswarm_mj.sim import overlay
from nlswarm_mj.agents import BICYCLE_STEER_ANGLES, SPECS
from nlswarm_mj.sim.backends.base import StepReport
from nlswarm_mj.sim.world import WorldConfig

SUBSTEPS = 10
"""Integration substeps per control period (vectorised over substeps too); contacts are resolved
once per period."""
BICYCLE_ACCEL = 4.0
"""Rate (m/s²) at which the bicycle's speed approaches its set-point."""
BICYCLE_STEER_RATE = 3.0
"""Rate (rad/s) at which the bicycle's steering angle approaches its set-point."""
PLACEMENT_GAP = 0.1
"""Free space (m) kept between robots, and from walls and obstacles, by random placement."""

# Columns of the full state matrix; each type's observation picks its columns (Table I order).
_STATE = ("x", "y", "theta", "steer", "v", "omega", "vx", "vy")
_OBS_COLUMNS: dict[str, NDArray[np.intp]] = {
    name: np.array([_STATE.index(c) for c in spec.observation]) for name, spec in SPECS.items()
}
_FLOOR = np.array([200, 200, 200], dtype=np.uint8)
_FLOOR_ALT = np.array([185, 185, 185], dtype=np.uint8)
_WALL = (115, 115, 128)


def _wrap(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    """Angles wrapped into [-pi, pi)."""
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def _arc(
    theta: NDArray[np.float64], distance: NDArray[np.float64], turn: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Displacement (dx, dy) after driving ``distance`` on a circle while the heading turns by ``turn``.

    Exact for a constant curvature: the chord 2R sin(turn/2) = distance * sin(h)/h (h = turn/2),
    along the mean heading; a straight line when turn = 0.
    """
    half = 0.5 * turn
    straight = half == 0.0
    chord = distance * np.where(straight, 1.0, np.sin(half) / np.where(straight, 1.0, half))
    mid = theta + half
    return chord * np.cos(mid), chord * np.sin(mid)


def _rows_of(mask: NDArray[np.bool_]) -> slice | NDArray[np.intp] | None:
    if not mask.any():
        return None
    return slice(None) if mask.all() else np.flatnonzero(mask)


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
        self._holo = types == "holonomic"
        self._tank = types == "tank"
        self._bike = types == "bicycle"
        self._n_actions = np.array([len(SPECS[t].actions) for t in config.agent_types])
        # Rows of each type: a slice when one type fills the swarm (views, no gathering), None when absent.
        self._holo_idx, self._tank_idx, self._bike_idx = (
            _rows_of(m) for m in (self._holo, self._tank, self._bike)
        )
        self._rows = np.arange(n)
        self._obs_groups = [
            (np.flatnonzero(types == name), cols)
            for name, cols in _OBS_COLUMNS.items()
            if (types == name).any()
        ]
        self._dt = config.control_dt / self.substeps
        k = np.arange(1, self.substeps + 1)[None, :]
        self._dv_max = k * (BICYCLE_ACCEL * self._dt)
        self._ds_max = k * (BICYCLE_STEER_RATE * self._dt)
        self._half = config.arena_size / 2.0
        self._radius = config.agent_radius

        # Command of action a for agent i: holonomic (vx, vy), tank (v, omega), bicycle (v_set, steer_set).
        s, w, b = config.holonomic_speed, config.tank_turn_rate, config.bicycle_speed
        tables = {
            "holonomic": [[0.0, s], [0.0, -s], [-s, 0.0], [s, 0.0], [0.0, 0.0]],
            "tank": [
                [config.tank_speed, 0.0],
                [-config.tank_speed, 0.0],
                [0.0, w],
                [0.0, -w],
                [0.0, 0.0],
            ],
            "bicycle": [[b, 0.0], [-b, 0.0]]
            + [[b, a] for a in BICYCLE_STEER_ANGLES]
            + [[0.0, 0.0]],
        }
        cmd = np.zeros((n, int(self._n_actions.max()), 2))
        for i, t in enumerate(config.agent_types):
            cmd[i, : len(tables[t])] = tables[t]
        self._cmd = cmd

        r = np.arange(config.lidar_rays)
        self._ray_angles = 2.0 * np.pi * r / config.lidar_rays
        obs = config.obstacles
        self._box_lo = np.array([[o.x - o.half_x, o.y - o.half_y] for o in obs]).reshape(-1, 2)
        self._box_hi = np.array([[o.x + o.half_x, o.y + o.half_y] for o in obs]).reshape(-1, 2)
        self._off_diag = ~np.eye(n, dtype=bool)
        self._disc_offset = np.where(self._off_diag, -(config.agent_radius**2), np.inf)[:, :, None]
        self._order = np.sign(np.arange(n)[:, None] - np.arange(n)[None, :]).astype(np.float64)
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
            poses = self._random_poses(rng)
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
        self._theta = _wrap(poses[:, 2].copy())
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
        cmd = self._cmd[self._rows, actions]
        T = self.config.control_dt
        moved = np.zeros((n, 2))
        turn = np.zeros(n)
        v_end = np.zeros(n)
        omega_end = np.zeros(n)
        steer_end = np.zeros(n)
        h, t, b = self._holo_idx, self._tank_idx, self._bike_idx
        if h is not None:
            moved[h] = cmd[h] * T
        if t is not None:
            # Constant v and omega over the period: the arc is exact in one go.
            v, omega = cmd[t, 0], cmd[t, 1]
            turn[t] = omega * T
            moved[t, 0], moved[t, 1] = _arc(self._theta[t], v * T, turn[t])
            v_end[t], omega_end[t] = v, omega
        if b is not None:
            # Speed and steering after each substep (Nb×K): the set-points are constant over the
            # period, so rate-limited approach after k substeps clips the gap at k times the rate.
            v0, s0 = self._v[b, None], self._steer[b, None]
            dv = np.minimum(np.maximum(cmd[b, :1] - v0, -self._dv_max), self._dv_max)
            ds = np.minimum(np.maximum(cmd[b, 1:] - s0, -self._ds_max), self._ds_max)
            v, steer = v0 + dv, s0 + ds
            dturn = v * np.tan(steer) * (self._dt / self.config.bicycle_wheelbase)
            start = self._theta[b, None] + np.cumsum(dturn, axis=1) - dturn
            dx, dy = _arc(start, v * self._dt, dturn)
            moved[b, 0], moved[b, 1] = dx.sum(axis=1), dy.sum(axis=1)
            turn[b] = dturn.sum(axis=1)
            v_end[b], steer_end[b] = v[:, -1], steer[:, -1]
            omega_end[b] = dturn[:, -1] / self._dt
        # One control period moves a robot at most ~0.1 m, under its radius, so resolving contacts
        # once at the end of the period cannot tunnel through a wall or another robot.
        new_pos, hit = self._resolve(self._pos + moved)
        self._vel = (new_pos - self._pos) / T
        self._pos = new_pos
        self._theta = _wrap(self._theta + turn)
        if (
            hit.any()
        ):  # blocked robots move (and the bicycle keeps rolling) only as far as they could
            along = self._vel[:, 0] * np.cos(self._theta) + self._vel[:, 1] * np.sin(self._theta)
            v_end = np.where(hit & ~self._holo, along, v_end)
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
            self._lidar = self._cast_rays()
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

    def _resolve(self, p: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Push discs out of walls, obstacles and each other; return new centres and who was pushed."""
        r = self._radius
        limit = self._half - r
        p0 = p
        if len(self._box_lo):
            p = p + self._box_push(p)
        if len(p) > 1:
            dx = p[:, 0:1] - p[:, 0]  # (N, N): from robot j to robot i
            dy = p[:, 1:2] - p[:, 1]
            d2 = dx * dx + dy * dy
            overlap = (d2 < 4.0 * r * r) & self._off_diag
            if overlap.any():
                dist = np.sqrt(d2)
                apart = dist > 1e-12
                safe = np.where(apart, dist, 1.0)
                # Each robot of an overlapping pair moves half the overlap along the line of centres;
                # coincident centres split along x by index.
                depth = np.where(overlap, 0.5 * (2.0 * r - dist), 0.0)
                nx = np.where(apart, dx / safe, self._order)
                ny = np.where(apart, dy / safe, 0.0)
                p = p + np.stack([(depth * nx).sum(axis=1), (depth * ny).sum(axis=1)], axis=1)
        p = np.minimum(np.maximum(p, -limit), limit)
        pushed = (p != p0).any(axis=1)
        return p, pushed

    def _box_push(self, p: NDArray[np.float64]) -> NDArray[np.float64]:
        """Displacement (N×2) that moves each disc out of every box obstacle it overlaps."""
        r = self._radius
        lo, hi = self._box_lo[None], self._box_hi[None]
        q = np.clip(p[:, None, :], lo, hi)
        d = p[:, None, :] - q
        dist = np.sqrt(np.einsum("ijk,ijk->ij", d, d))
        outside = dist > 1e-12
        push = np.where(
            (outside & (dist < r))[..., None],
            d / np.where(outside, dist, 1.0)[..., None] * (r - dist)[..., None],
            0.0,
        )
        inside = ~outside
        if inside.any():
            # Centre inside a box: leave through the nearest face.
            gaps = np.concatenate(
                [p[:, None, :] - lo, hi - p[:, None, :]], axis=2
            )  # (N, M, 4): -x, -y, +x, +y
            face = np.argmin(gaps, axis=2)
            amount = np.take_along_axis(gaps, face[..., None], axis=2)[..., 0] + r
            axis = face % 2
            sign = np.where(face < 2, -1.0, 1.0)
            out = np.zeros_like(push)
            np.put_along_axis(out, axis[..., None], (sign * amount)[..., None], axis=2)
            push = np.where(inside[..., None], out, push)
        return push.sum(axis=1)

    def _cast_rays(self) -> NDArray[np.float64]:
        """Ranges of all rays against walls, boxes and other robots' discs, capped at lidar_range."""
        cfg = self.config
        x, y = self._pos[:, 0:1], self._pos[:, 1:2]
        ang = self._theta[:, None] + self._ray_angles  # (N, R)
        c, s = np.cos(ang), np.sin(ang)
        # No exact zeros (sin 0 is 0.0): a ray parallel to a slab then reaches it at ~1e300 m, finite.
        c += 1e-300
        s += 1e-300
        h = self._half
        # Walls: exit distance through the slabs |x| <= h and |y| <= h (inner faces of the walls).
        best = np.minimum((np.copysign(h, c) - x) / c, (np.copysign(h, s) - y) / s)
        np.minimum(best, cfg.lidar_range, out=best)
        if len(self._box_lo):
            ic, is_ = (1.0 / c)[..., None], (1.0 / s)[..., None]  # (N, R, 1) against M boxes
            tx1, tx2 = (
                (self._box_lo[:, 0] - x[..., None]) * ic,
                (self._box_hi[:, 0] - x[..., None]) * ic,
            )
            ty1, ty2 = (
                (self._box_lo[:, 1] - y[..., None]) * is_,
                (self._box_hi[:, 1] - y[..., None]) * is_,
            )
            t_near = np.maximum(np.minimum(tx1, tx2), np.minimum(ty1, ty2))
            t_far = np.minimum(np.maximum(tx1, tx2), np.maximum(ty1, ty2))
            hit = t_far >= np.maximum(t_near, 0.0)
            np.minimum(best, np.where(hit, np.maximum(t_near, 0.0), np.inf).min(axis=2), out=best)
        if cfg.n_agents > 1:
            # Layout (N_j, N_i, R): the minimum over the other robots j is then one elementwise
            # minimum over contiguous N×R slabs rather than a reduction along a short last axis.
            rx = (self._pos[:, 0:1] - self._pos[:, 0])[:, :, None]  # (N, N, 1): robot i to robot j
            ry = (self._pos[:, 1:2] - self._pos[:, 1])[:, :, None]
            # b (N, N, R): distance along ray r of robot i to its closest approach to robot j's centre
            b = c * rx + s * ry
            q = rx * rx + ry * ry + self._disc_offset  # |rel|^2 - r^2; +inf where j = i: no self-hits
            with np.errstate(invalid="ignore"):
                t = b - np.sqrt(b * b - q)  # NaN where the ray's line misses the disc
            # Outside a disc (q >= 0) the root is at most |b|, so t < 0 exactly when the disc lies
            # behind (b < 0); a miss (NaN) fails the test too.
            t = np.where(t >= 0.0, t, np.inf)
            if (q < 0.0).any():  # inside another robot's disc (overlap): contact at range 0
                t = np.where(q < 0.0, 0.0, t)
            np.minimum(best, t.min(axis=0), out=best)
        return best

    def _random_poses(self, rng: np.random.Generator) -> NDArray[np.float64]:
        """Free random poses: robots apart from each other, the walls and the obstacles."""
        n, r, gap = self.config.n_agents, self._radius, PLACEMENT_GAP
        limit = self._half - r - gap
        placed: list[NDArray[np.float64]] = []
        for i in range(n):
            for _ in range(2000):
                xy = rng.uniform(-limit, limit, size=2)
                if placed and (np.linalg.norm(np.asarray(placed) - xy, axis=1) < 2 * r + gap).any():
                    continue
                if len(self._box_lo):
                    q = np.clip(xy, self._box_lo, self._box_hi)
                    if (np.linalg.norm(q - xy, axis=1) < r + gap).any():
                        continue
                placed.append(xy)
                break
            else:
                raise ValueError(
                    f"could not place robot {i} of {n} (radius {r} m) freely in a {self.config.arena_size} m "
                    f"arena with {len(self._box_lo)} obstacles; use fewer robots or a larger arena"
                )
        theta = rng.uniform(-np.pi, np.pi, size=n)
        return np.column_stack([np.asarray(placed), theta])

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
