"""The MuJoCo physics backend: real robots with wheels, contact, friction and rangefinders.

The world is composed by :mod:`nlswarm_mj.sim.composition` from the single-agent MJCF files. One
discrete action is held for one control period (``config.control_dt``) of ``substeps`` physics
steps of about 5 ms. Actions map onto actuator set-points as follows:

- holonomic (velocity actuators on world-frame slides; the heading is held by a position
  actuator at its reset value): up (vx, vy) = (0, +s), down (0, -s), left (-s, 0), right (+s, 0),
  s = ``holonomic_speed``.
- tank (velocity actuators on the wheel hinges, wheel radius r, track T): forward both wheels
  +v/r, backward both -v/r (v = ``tank_speed``); rotate_left left -w*T/(2r), right +w*T/(2r);
  rotate_right the opposite (w = ``tank_turn_rate``), so it turns in place.
- bicycle (position actuator on the steering hinge, velocity actuator on the rear wheel):
  forward steer 0, rear wheel +v/r; backward steer 0, -v/r (v = ``bicycle_speed``); actions 2..5
  steer to ``agents.BICYCLE_STEER_ANGLES[k-2]`` and drive forward at +v/r.

Observations (``agents.SPECS``) come from the physics state: x, y and heading theta of the
chassis, v the forward speed in the body frame, omega the yaw rate, steer the steering hinge's
actual angle, vx, vy world-frame velocity. The lidar is the sensordata of the rangefinder ring
each robot's MJCF carries (rebuilt by the composer for another ``lidar_rays``), measured from the
robot's centre; a ray that hits nothing (-1) reads ``lidar_range``. The rangefinders
are computed in the last substep of each period only (MuJoCo computes sensors at the start of a
step, so a reading is one substep, ~5 ms, old); the other substeps skip them, which is most of
the cost of a step with many rays.

A collision is a contact between one of an agent's geoms and a wall, an obstacle or another
agent in any substep of the period (wheel/caster-floor contact does not count). Every substep is
checked, so a graze that starts and ends inside the period is still reported: after each
``mj_step`` the shim reads ``data.ncon``; in a swarm whose every possible contact is a collision
(holonomic: hulls and walls only) it just records the contacts' geoms, otherwise it compares
their first geoms with the floor (floor contacts, the only kind wheeled robots have while driving
freely, never count) and only when some contact is off the floor looks the pairs up in a table
built once. The price is one Python-level ``mj_step`` call per substep instead of one ``nstep``
call per period (about 0.4 µs each, 3.5 % of a 10-robot holonomic period); checking only at the
end of the period would be cheaper but would miss contacts that are over by then. MuJoCo
warnings that fired during the period are reported (``data.warning.number`` compared as bytes,
then as an array); a non-finite state or MuJoCo's bad-acceleration
reset marks the run diverged, and later steps refuse to run until ``reset``.

The physics state is turned into features (x, y, theta, ...) once per state and cached, so that
observations, poses and the gating's headings share one computation: ``observations`` and
``poses`` describe the state after the last ``step`` or ``reset`` (or whenever ``data.time``
changed since), not a hand edit of ``data.qpos`` made in between.
"""

from __future__ import annotations

import logging
import math
import os

os.environ.setdefault("MUJOCO_GL", "egl")  # off-screen rendering without a display (Mesa on CPU)

import mujoco
import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from nlswarm_mj.sim import model_paths as mp
from nlswarm_mj.sim import overlay
from nlswarm_mj.agents import BICYCLE_STEER_ANGLES, SPECS
from nlswarm_mj.sim.backends.base import CAMERAS, StepReport
from nlswarm_mj.sim.world import WorldConfig
from nlswarm_mj.sim.composition import compile_swarm

log = logging.getLogger(__name__)

PHYSICS_TIMESTEP = 0.005
"""Target physics step (s); the actual one divides control_dt exactly."""

_FEATURES = ("x", "y", "theta", "v", "omega", "steer", "vx", "vy")
_DIVERGENCE_WARNINGS = {
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
}
_SPAWN_TRIES = 2000

PERSPECTIVE_ELEVATION_DEG = 55.0
"""How far the perspective camera looks down (degrees): steep enough to see the whole floor,
low enough to see the robots' sides and wheels."""
SHADOW_MAP_PX = 2048
"""Side of the perspective view's shadow map (px): a robot's shadow spans ~40 texels."""
LABEL_HEIGHT = 0.3
"""Height (m) above the floor at which the perspective view writes each robot's number: above
every robot's body."""
_SUN_DIR = np.array([0.45, -0.35, -1.0]) / np.linalg.norm([0.45, -0.35, -1.0])
"""The sun's direction in the perspective view: from behind the camera's left shoulder, so the
shadows fall forward and right, where the camera sees them."""
_ZERO = np.zeros(1)


def _quat_terms() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """M (16×5) and c (5) with [q_a q_b]_ab @ M + c = (2(wz+xy), 1-2(yy+zz), R20, R21, R22).

    For a unit quaternion (w, x, y, z): yaw = atan2 of the first two; the last three are the
    rotation matrix's bottom row, which turns the body-frame angular velocity into the world yaw
    rate. Every column sums two products scaled by ±2, so it rounds as the written formula does.
    """
    w, x, y, z = range(4)
    cols = (
        {(w, z): 2.0, (x, y): 2.0},
        {(y, y): -2.0, (z, z): -2.0},
        {(x, z): 2.0, (w, y): -2.0},
        {(y, z): 2.0, (w, x): 2.0},
        {(x, x): -2.0, (y, y): -2.0},
    )
    m = np.zeros((16, len(cols)))
    for k, col in enumerate(cols):
        for (a, b), coef in col.items():
            m[4 * a + b, k] = coef
    return m, np.array([0.0, 1.0, 0.0, 0.0, 1.0])


_QUAT_TERMS, _QUAT_OFFSET = _quat_terms()


def _wrap(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def _rows_of(mask: NDArray[np.bool_]) -> slice | NDArray[np.int64] | None:
    """Rows where ``mask`` holds: a slice when it holds everywhere (views, no gathering), None if nowhere."""
    if not mask.any():
        return None
    return slice(None) if mask.all() else np.flatnonzero(mask)


def _projection(gl_camera: mujoco.MjvGLCamera, width: int, height: int) -> overlay.Projection:
    """The map from world to pixels of the camera MuJoCo just rendered with (the frustum's
    half-width is derived from the aspect ratio when MuJoCo leaves it 0, as mjr_render does)."""
    bottom, top = float(gl_camera.frustum_bottom), float(gl_camera.frustum_top)
    centre = float(gl_camera.frustum_center)
    half = float(gl_camera.frustum_width) or 0.5 * (width / height) * (top - bottom)
    return overlay.Projection(
        np.array(gl_camera.pos, dtype=np.float64), np.array(gl_camera.forward, dtype=np.float64),
        np.array(gl_camera.up, dtype=np.float64), centre - half, centre + half, bottom, top,
        float(gl_camera.frustum_near), bool(gl_camera.orthographic), width, height,
    )  # fmt: skip


def _use_egl_if_asked() -> None:
    """Honour MUJOCO_GL=egl even when mujoco was imported before it was set.

    mujoco picks its GL backend once, at import; a program that imported mujoco before this
    module set MUJOCO_GL would otherwise try GLFW and fail without a display.
    """
    if os.environ.get("MUJOCO_GL", "").lower() != "egl":
        return
    from mujoco.rendering.classic import gl_context

    if getattr(gl_context.GLContext, "__module__", "") != "mujoco.egl":
        from mujoco.egl import GLContext

        gl_context.GLContext = GLContext


class MujocoBackend:
    """All agents of a WorldConfig in one MuJoCo model, stepped together.

    Attributes:
        config: the world.
        model: the compiled ``mujoco.MjModel``.
        data: its ``mujoco.MjData``.
        substeps: physics steps per control period; one ``step`` equals
            ``mujoco.mj_step(model, data, nstep=substeps)`` plus bookkeeping.
    """

    def __init__(self, config: WorldConfig) -> None:
        self.config = config
        self.model = compile_swarm(config)
        self.substeps = max(1, round(config.control_dt / PHYSICS_TIMESTEP))
        self.model.opt.timestep = config.control_dt / self.substeps
        self.data = mujoco.MjData(self.model)
        self._renderers: dict[tuple[int, int, str], mujoco.Renderer] = {}
        self._free_cameras: dict[tuple[int, int], mujoco.MjvCamera] = {}
        self._scene_option = mujoco.MjvOption()
        self._scene_option.flags[mujoco.mjtVisFlag.mjVIS_RANGEFINDER] = False
        self._gl_logged = False
        self._diverged = False
        self._sensor_bit = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        self._feat: NDArray[np.float64] | None = None
        self._feat_time = 0.0
        self._lookup_ids()
        self._build_action_tables()
        self._warn_counts = self._warning_counts()
        self._warn_bytes = self._warn_counts.tobytes()
        self.reset(np.random.default_rng(0), poses=self._grid_poses())

    # --- ids and addresses, once ---------------------------------------------------------------
    def _lookup_ids(self) -> None:
        m, cfg = self.model, self.config
        n = cfg.n_agents
        self._types = np.array(cfg.agent_types)
        self._is_holo = self._types == "holonomic"
        self._qpos_adr = np.zeros(n, dtype=np.int64)
        self._qvel_adr = np.zeros(n, dtype=np.int64)
        self._steer_qpos = np.full(n, -1, dtype=np.int64)
        self._root_z = np.zeros(n)
        root_body = np.zeros(n, dtype=np.int64)
        for i, t in enumerate(cfg.agent_types):
            pre = mp.agent_prefix(i)
            root_body[i] = m.body(pre + mp.ROOT_BODY).id
            joint = m.joint(pre + (mp.HOLONOMIC_JOINTS[0] if t == "holonomic" else "root"))
            self._qpos_adr[i] = m.jnt_qposadr[joint.id]
            self._qvel_adr[i] = m.jnt_dofadr[joint.id]
            if t != "holonomic":
                self._root_z[i] = m.qpos0[self._qpos_adr[i] + 2]
            if t == "bicycle":
                self._steer_qpos[i] = m.jnt_qposadr[m.joint(pre + mp.BICYCLE_STEER_JOINT).id]
        rays = cfg.lidar_rays
        self._lidar_adr = np.array(
            [
                [
                    m.sensor_adr[m.sensor(mp.agent_prefix(i) + mp.LIDAR_SENSOR.format(r=r)).id]
                    for r in range(rays)
                ]
                for i in range(n)
            ],
            dtype=np.int64,
        )
        # geom -> owning agent (-1: world); walls/obstacles are world geoms other than the floor
        body_agent = np.full(m.nbody, -1, dtype=np.int64)
        body_agent[root_body] = np.arange(n)
        self._geom_agent = body_agent[m.body_rootid[m.geom_bodyid]]
        floor = m.geom(mp.FLOOR_GEOM).id
        self._floor = floor
        self._geom_static = (self._geom_agent < 0) & (np.arange(m.ngeom) != floor)
        # pair_hit[g1, g2]: a contact between these geoms is a collision (of an agent with a wall,
        # an obstacle or another agent); looked up per substep, so built once as a table
        owner, static = self._geom_agent, self._geom_static
        hit = (owner[:, None] >= 0) & (
            static[None, :] | ((owner[None, :] >= 0) & (owner[None, :] != owner[:, None]))
        )
        self._pair_hit = hit | hit.T
        # When every pair MuJoCo may collide (contype/conaffinity match, different bodies, no
        # explicit <pair>) is a collision pair, as in a holonomic swarm, any contact is one.
        compat = (m.geom_contype[:, None] & m.geom_conaffinity[None, :]) | (
            m.geom_contype[None, :] & m.geom_conaffinity[:, None]
        )
        may_touch = (compat != 0) & (m.geom_bodyid[:, None] != m.geom_bodyid[None, :])
        self._every_contact_hits = m.npair == 0 and bool(self._pair_hit[may_touch].all())
        self._camera = m.camera(mp.TOP_CAMERA).id
        self._free_idx = np.flatnonzero(~self._is_holo)
        self._holo_idx = np.flatnonzero(self._is_holo)
        self._bike_idx = np.flatnonzero(self._types == "bicycle")
        self._holo_yaw_ctrl = np.array(
            [m.actuator(mp.agent_prefix(i) + mp.HOLONOMIC_ACTUATORS[2]).id for i in self._holo_idx],
            dtype=np.int64,
        )
        # rows of each group as a slice when the group is the whole swarm (a view, no gather)
        self._holo_rows = _rows_of(self._is_holo)
        self._free_rows = _rows_of(~self._is_holo)
        qf, vf = self._qpos_adr[self._free_idx], self._qvel_adr[self._free_idx]
        self._free_q, self._free_v = qf[:, None] + np.arange(7), vf[:, None] + np.arange(6)
        # _feature_gather[i, k]: where feature k of agent i sits in [qpos, qvel, 0] (last = 0)
        nq, zero = m.nq, m.nq + m.nv
        gather = np.full((n, len(_FEATURES)), zero, dtype=np.int64)
        gather[:, 0], gather[:, 1] = self._qpos_adr, self._qpos_adr + 1
        gather[:, 6], gather[:, 7] = nq + self._qvel_adr, nq + self._qvel_adr + 1
        gather[self._holo_idx, 2] = self._qpos_adr[self._holo_idx] + 2
        gather[self._holo_idx, 4] = nq + self._qvel_adr[self._holo_idx] + 2
        gather[self._bike_idx, 5] = self._steer_qpos[self._bike_idx]
        self._feature_gather = gather
        self._obs_groups = []
        for t in ("holonomic", "tank", "bicycle"):
            rows = np.flatnonzero(self._types == t)
            if len(rows):
                cols = np.array([_FEATURES.index(c) for c in SPECS[t].observation])
                self._obs_groups.append((rows, rows.tolist(), cols))

    def _build_action_tables(self) -> None:
        """Per type: actuator ids (n_t × 2) and a table action -> the two set-points."""
        cfg, m = self.config, self.model
        s = cfg.holonomic_speed
        wheel_v = cfg.tank_speed / mp.TANK_WHEEL_RADIUS
        wheel_w = cfg.tank_turn_rate * mp.TANK_TRACK / (2.0 * mp.TANK_WHEEL_RADIUS)
        bike_v = cfg.bicycle_speed / mp.BICYCLE_WHEEL_RADIUS
        tables = {
            "holonomic": np.array([[0.0, s], [0.0, -s], [-s, 0.0], [s, 0.0], [0.0, 0.0]]),
            "tank": np.array(
                [
                    [wheel_v, wheel_v],
                    [-wheel_v, -wheel_v],
                    [-wheel_w, wheel_w],
                    [wheel_w, -wheel_w],
                    [0.0, 0.0],
                ]
            ),
            "bicycle": np.array(
                [[0.0, bike_v], [0.0, -bike_v]]
                + [[a, bike_v] for a in BICYCLE_STEER_ANGLES]
                + [[0.0, 0.0]]
            ),
        }
        names = {
            "holonomic": mp.HOLONOMIC_ACTUATORS[:2],
            "tank": mp.TANK_ACTUATORS,
            "bicycle": mp.BICYCLE_ACTUATORS,
        }
        self._n_actions = np.array([len(SPECS[t].actions) for t in cfg.agent_types])
        self._n_actions_u = self._n_actions.astype(np.uint64)
        # one table for the whole swarm: _ctrl_table[i, a] are agent i's two set-points for action a
        n = cfg.n_agents
        self._agent_rows = np.arange(n)
        self._ctrl_ids = np.array(
            [
                [m.actuator(mp.agent_prefix(i) + a).id for a in names[t]]
                for i, t in enumerate(cfg.agent_types)
            ],
            dtype=np.int64,
        )
        self._ctrl_table = np.zeros((n, int(self._n_actions.max()), 2))
        for i, t in enumerate(cfg.agent_types):
            self._ctrl_table[i, : len(tables[t])] = tables[t]

    # --- reset ---------------------------------------------------------------------------------
    def _footprint(self) -> float:
        reach = (
            self.config.bicycle_wheelbase / 2.0 + mp.BICYCLE_WHEEL_RADIUS
            if "bicycle" in self.config.agent_types
            else 0.0
        )
        return max(self.config.agent_radius, reach)

    def _grid_poses(self) -> NDArray[np.float64]:
        n = self.config.n_agents
        side = math.ceil(math.sqrt(n))
        pitch = min(self.config.arena_size / (side + 1), 1.0)
        k = np.arange(n)
        xy = (np.stack([k % side, k // side], axis=1) - (side - 1) / 2.0) * pitch
        return np.column_stack([xy, np.zeros(n)])

    def _random_poses(self, rng: np.random.Generator) -> NDArray[np.float64]:
        cfg = self.config
        r = self._footprint()
        gap = 0.1
        lim = cfg.arena_size / 2.0 - r - gap
        placed: list[NDArray[np.float64]] = []
        for i in range(cfg.n_agents):
            for _ in range(_SPAWN_TRIES):
                p = rng.uniform(-lim, lim, size=2)
                if any(
                    abs(p[0] - o.x) < o.half_x + r + gap and abs(p[1] - o.y) < o.half_y + r + gap
                    for o in cfg.obstacles
                ):
                    continue
                if placed and np.min(np.linalg.norm(np.asarray(placed) - p, axis=1)) < 2 * r + gap:
                    continue
                placed.append(p)
                break
            else:
                raise ValueError(
                    f"could not place agent {i} of {cfg.n_agents} (footprint {r:.2f} m) in a "
                    f"{cfg.arena_size} m arena with {len(cfg.obstacles)} obstacles; use fewer agents or a larger arena"
                )
        theta = rng.uniform(-np.pi, np.pi, size=cfg.n_agents)
        return np.column_stack([np.asarray(placed), theta])

    def _check_poses(self, poses: NDArray[np.float64]) -> NDArray[np.float64]:
        arr = np.asarray(poses, dtype=np.float64)
        n = self.config.n_agents
        if arr.shape != (n, 3) or not np.isfinite(arr).all():
            raise ValueError(
                f"poses must be a finite {n}×3 array of x, y, theta; got shape {arr.shape}"
            )
        half = self.config.arena_size / 2.0
        if np.abs(arr[:, :2]).max() >= half:
            raise ValueError(
                f"poses must lie inside the arena (|x|, |y| < {half} m); got {arr[:, :2].tolist()}"
            )
        return arr

    def reset(self, rng: np.random.Generator, poses: NDArray[np.float64] | None = None) -> None:
        """Place the robots at ``poses`` (N×3) or at random non-overlapping free poses; zero velocities."""
        poses = self._random_poses(rng) if poses is None else self._check_poses(poses)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        h = self._holo_idx
        if len(h):
            a = self._qpos_adr[h]
            d.qpos[a], d.qpos[a + 1], d.qpos[a + 2] = poses[h, 0], poses[h, 1], poses[h, 2]
            d.ctrl[self._holo_yaw_ctrl] = _wrap(poses[h, 2])
        f = self._free_idx
        if len(f):
            a = self._qpos_adr[f]
            half = poses[f, 2] / 2.0
            d.qpos[a], d.qpos[a + 1], d.qpos[a + 2] = poses[f, 0], poses[f, 1], self._root_z[f]
            d.qpos[a + 3], d.qpos[a + 4], d.qpos[a + 5], d.qpos[a + 6] = (
                np.cos(half),
                0.0,
                0.0,
                np.sin(half),
            )
        mujoco.mj_forward(m, d)
        self._feat = None
        self._diverged = False
        self._warn_counts = self._warning_counts()
        self._warn_bytes = self._warn_counts.tobytes()

    # --- step ----------------------------------------------------------------------------------
    def _warning_counts(self) -> NDArray[np.int32]:
        return self.data.warning.number.copy()

    def _check_actions(self, actions: NDArray[np.int64]) -> NDArray[np.int64]:
        a = np.asarray(actions)
        if a.shape != (self.config.n_agents,) or a.dtype.kind not in "iu":
            raise ValueError(
                f"actions must be {self.config.n_agents} integers, one per agent; got {actions!r}"
            )
        # int64 seen as uint64 puts negatives above every count: one comparison for both bounds
        if a.dtype == np.int64 and not np.count_nonzero(a.view(np.uint64) >= self._n_actions_u):
            return a
        bad = (a < 0) | (a >= self._n_actions)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"action {int(a[i])} of agent {i} ({self._types[i]}) is outside 0..{self._n_actions[i] - 1} "
                f"({', '.join(SPECS[self._types[i]].actions)})"
            )
        return a

    def step(self, actions: NDArray[np.int64]) -> StepReport:
        """Hold one action per agent for one control period; report collisions, warnings, divergence."""
        a = self._check_actions(actions)
        n = self.config.n_agents
        collisions = np.zeros(n, dtype=np.int32)
        if self._diverged:
            return StepReport(collisions, ["physics diverged earlier; call reset()"], diverged=True)
        m, d = self.model, self.data
        d.ctrl[self._ctrl_ids] = self._ctrl_table[self._agent_rows, a]
        self._feat = None
        floor, pair_hit, every_contact_hits = self._floor, self._pair_hit, self._every_contact_hits
        hits: list[NDArray[np.int32]] = []  # (k, 2) geom pairs of the collision contacts seen
        step, count = mujoco.mj_step, np.count_nonzero
        sensors_on = int(m.opt.disableflags) & ~self._sensor_bit
        m.opt.disableflags = sensors_on | self._sensor_bit
        last = self.substeps - 1
        for k in range(self.substeps):
            if k == last:
                # the rangefinders (the costliest part of a step) are read once per period
                m.opt.disableflags = sensors_on
            step(m, d)
            if d.ncon:
                contact = d.contact
                if every_contact_hits:
                    hits.append(contact.geom.copy())
                    continue
                g1 = contact.geom1
                if count(g1 != floor):  # only a contact off the floor can be a collision
                    hit = pair_hit[g1, contact.geom2]
                    if count(hit):
                        hits.append(contact.geom[hit])
        if hits:
            agents = self._geom_agent[np.concatenate(hits).ravel()]
            collisions[agents[agents >= 0]] = 1
        counts = d.warning.number
        fired: NDArray[np.int64] | tuple[()] = ()
        warnings: list[str] = []
        if counts.tobytes() != self._warn_bytes:  # one memcmp when nothing fired
            fired = np.flatnonzero(counts > self._warn_counts)
            self._warn_counts, self._warn_bytes = counts.copy(), counts.tobytes()
            warnings = [mujoco.mjtWarning(int(k)).name for k in fired]
        # MuJoCo itself resets a state past mjMAXVAL (and warns); the sum is a cheap NaN/inf probe
        finite = math.isfinite(float(d.qpos.sum()) + float(d.qvel.sum()))
        if not finite:
            warnings.append("non-finite qpos/qvel")
        self._diverged = (not finite) or any(int(k) in _DIVERGENCE_WARNINGS for k in fired)
        return StepReport(collisions, warnings, diverged=self._diverged)

    # --- state ---------------------------------------------------------------------------------
    def _features(self) -> NDArray[np.float64]:
        """N × len(_FEATURES) physics state: x, y, theta, v, omega, steer, vx, vy (cached per state).

        v (forward speed in the body frame) is filled for the wheeled robots only, the types whose
        observation has it.
        """
        d = self.data
        if self._feat is not None and self._feat_time == d.time:
            return self._feat
        # One gather copies every feature that is a plain coordinate (x, y, vx, vy, the holonomic
        # yaw and yaw rate, the steering angle) out of [qpos, qvel, 0]; the rest is filled below.
        out = np.concatenate((d.qpos, d.qvel, _ZERO))[self._feature_gather]
        h = self._holo_rows
        if h is not None:  # v stays 0: no holonomic observation uses a forward speed
            out[h, 2] = _wrap(out[h, 2])
        f = self._free_rows
        if f is not None:
            q, v = d.qpos[self._free_q], d.qvel[self._free_v]  # (nf, 7) and (nf, 6) free joints
            quat = q[:, 3:7]
            # the heading's atan2 arguments and the world-z row of the rotation matrix, as sums of
            # two quaternion products each: one outer product and one constant matrix
            terms = (quat[:, :, None] * quat[:, None, :]).reshape(-1, 16) @ _QUAT_TERMS
            terms += _QUAT_OFFSET
            theta = np.arctan2(terms[:, 0], terms[:, 1])
            out[f, 2] = theta
            out[f, 3] = v[:, 0] * np.cos(theta) + v[:, 1] * np.sin(theta)
            out[f, 4] = (terms[:, 2:5] * v[:, 3:6]).sum(axis=1)  # world yaw rate from body-frame w
        self._feat, self._feat_time = out, d.time
        return out

    def observations(self) -> list[NDArray[np.float32]]:
        """One float32 observation per agent, components as ``agents.SPECS[type].observation``."""
        feats = self._features()
        if len(self._obs_groups) == 1:  # one type: one gather, rows as views
            return list(feats[:, self._obs_groups[0][2]].astype(np.float32))
        out: list[NDArray[np.float32]] = [None] * self.config.n_agents  # type: ignore[list-item]
        for rows, row_list, cols in self._obs_groups:  # one gather per agent type, then row views
            block = feats[rows][:, cols].astype(np.float32)
            for i, row in zip(row_list, block):
                out[i] = row
        return out

    def poses(self) -> NDArray[np.float64]:
        """N×3: x, y (m) and heading theta in [-pi, pi) of each chassis."""
        return self._features()[:, :3].copy()

    def lidar(self) -> NDArray[np.float64]:
        """N×R rangefinder readings (m) from each robot's centre; no hit reads lidar_range."""
        ranges = self.data.sensordata[self._lidar_adr]
        return np.where(ranges < 0.0, self.config.lidar_range, ranges)

    # --- rendering -----------------------------------------------------------------------------
    def _renderer(self, width: int, height: int, camera: str) -> mujoco.Renderer:
        key = (width, height, camera)
        if key not in self._renderers:
            _use_egl_if_asked()
            vis = self.model.vis
            if not (0 < width <= vis.global_.offwidth and 0 < height <= vis.global_.offheight):
                raise ValueError(
                    f"render size {width}×{height} px outside "
                    f"1..{vis.global_.offwidth}×1..{vis.global_.offheight}"
                )
            # the shadow map is made with the GL context, so only the perspective one gets it
            flat = vis.quality.shadowsize
            vis.quality.shadowsize = SHADOW_MAP_PX if camera == "perspective" else 0
            try:
                renderer = mujoco.Renderer(self.model, height=height, width=width)
            finally:
                vis.quality.shadowsize = flat
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = camera == "perspective"
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = False
            self._renderers[key] = renderer
            if not self._gl_logged:
                self._gl_logged = True
                self._log_gl_renderer()
        return self._renderers[key]

    @staticmethod
    def _log_gl_renderer() -> None:
        try:
            from OpenGL import GL

            log.debug("GL_RENDERER: %s", GL.glGetString(GL.GL_RENDERER))
        except Exception as exc:  # noqa: BLE001 - a diagnostic log line must never fail a render
            log.debug("GL_RENDERER unknown (%s)", exc)

    def _perspective_camera(self, width: int, height: int) -> mujoco.MjvCamera:
        """A free camera south of the arena, PERSPECTIVE_ELEVATION_DEG above the floor, as close
        as it can be with the whole arena (walls included) in a ``width``×``height`` frame, the
        arena centred in it."""
        half = self.config.arena_size / 2.0 + mp.WALL_THICKNESS
        corners = np.array([[x, y, z] for x in (-half, half) for y in (-half, half)
                            for z in (0.0, mp.WALL_HEIGHT)])  # fmt: skip
        el = math.radians(PERSPECTIVE_ELEVATION_DEG)
        forward = np.array([0.0, math.cos(el), -math.sin(el)])
        up = np.array([0.0, math.sin(el), math.cos(el)])
        near = self.model.vis.map.znear * self.model.stat.extent
        top = near * math.tan(math.radians(self.model.vis.global_.fovy) / 2.0)
        side = top * width / height
        lo, hi = 0.02 * np.array([width, height]), 0.98 * np.array([width, height])
        distance, shift = self.config.arena_size, 0.0
        while distance < 10.0 * self.config.arena_size:
            for _ in range(3):  # slide the look-at point along y until the arena sits centred
                lookat = np.array([0.0, shift, 0.0])
                project = overlay.Projection(lookat - distance * forward, forward, up, -side,
                                             side, -top, top, near, False, width, height)  # fmt: skip
                rows = project(corners)[:, 1]
                shift -= (0.5 * (rows.min() + rows.max()) - height / 2.0) / height * half
            px = project(corners)
            if (px >= lo).all() and (px <= hi).all():
                break
            distance *= 1.02
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        camera.lookat[:] = lookat
        camera.distance = distance
        camera.azimuth = 90.0
        camera.elevation = -PERSPECTIVE_ELEVATION_DEG
        return camera

    def render(
        self,
        width: int,
        height: int,
        targets: NDArray[np.float64] | None = None,
        trails: list[NDArray[np.float64]] | None = None,
        camera: str = "top",
    ) -> NDArray[np.uint8]:
        """A frame (H×W×3 uint8) of the arena; labels, targets and trails drawn over it.

        ``camera="top"``: the orthographic camera shows the arena plus ``overlay.TOP_VIEW_MARGIN``
        on its shorter image side, the same view as ``overlay.world_to_pixel``.
        ``"perspective"``: a camera south of the arena looking down at
        PERSPECTIVE_ELEVATION_DEG, the sun tilted so that each robot casts a shadow in front of
        it. Either way the marks are projected through the camera MuJoCo used, so they land on
        the robots and on the floor where they belong.

        Raises:
            ValueError: an unknown camera or a size beyond the model's offscreen buffer.
        """
        cfg = self.config
        width, height = int(width), int(height)
        renderer = self._scene(width, height, camera)
        image = Image.fromarray(renderer.render())
        project = _projection(renderer.scene.camera[0], width, height)
        draw = ImageDraw.Draw(image)
        overlay.draw_floor_marks(draw, project, cfg.agent_types, targets, trails)
        xy = self.poses()[:, :2]
        if camera == "top":
            label_at = np.column_stack([xy[:, 0], xy[:, 1] + cfg.agent_radius, np.zeros(len(xy))])
        else:
            label_at = np.column_stack([xy, np.full(len(xy), LABEL_HEIGHT)])
        overlay.draw_labels(draw, project, label_at)
        return np.array(image)

    def projection(self, width: int, height: int, camera: str = "top") -> overlay.Projection:
        """Where world points land in a ``width``×``height`` :meth:`render` from ``camera``
        (the camera MuJoCo sets up for it; nothing is drawn).

        Raises:
            ValueError: as :meth:`render`.
        """
        renderer = self._scene(int(width), int(height), camera)
        return _projection(renderer.scene.camera[0], int(width), int(height))

    def _scene(self, width: int, height: int, camera: str) -> mujoco.Renderer:
        """The renderer of this view with the current state in its scene, lit for the view."""
        if camera not in CAMERAS:
            raise ValueError(f"unknown camera {camera!r}; allowed: {', '.join(CAMERAS)}")
        cfg = self.config
        renderer = self._renderer(width, height, camera)
        if camera == "top":
            extent = cfg.arena_size + 2.0 * overlay.TOP_VIEW_MARGIN
            self.model.cam_fovy[self._camera] = extent * max(1.0, height / width)
            view: int | mujoco.MjvCamera = self._camera
        else:
            if (width, height) not in self._free_cameras:
                self._free_cameras[(width, height)] = self._perspective_camera(width, height)
            view = self._free_cameras[(width, height)]
        renderer.update_scene(self.data, camera=view, scene_option=self._scene_option)
        if camera == "perspective":
            for light in renderer.scene.lights[: renderer.scene.nlight]:
                if not light.headlight:
                    light.castshadow = 1
                    light.dir[:] = _SUN_DIR
                    light.pos[:] = -10.0 * _SUN_DIR
        return renderer

    def close(self) -> None:
        """Free the renderers (their GL contexts)."""
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()
