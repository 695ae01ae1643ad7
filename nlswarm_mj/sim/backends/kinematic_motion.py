"""The kinematic motion models, vectorised over a flat list of robots (one swarm, or B swarms laid end to end).

Both kinematic backends (``kinematic.KinematicBackend`` for one swarm, ``batched_kinematic`` for
B swarms) move their robots through this one class, so the batched env steps exactly the single
env's dynamics. Motion is per robot, so B swarms of N robots are simply B*N rows here; contacts
and lidar, which couple robots of one swarm, live in ``kinematic_world``.

Motion models (one control period = ``config.control_dt``, integrated in ``SUBSTEPS`` substeps,
all substeps of all robots at once):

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
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.agents import BICYCLE_STEER_ANGLES, SPECS
from nlswarm_mj.sim.world import WorldConfig

SUBSTEPS = 10
"""Integration substeps per control period (vectorised over substeps too); contacts are resolved
once per period."""
BICYCLE_ACCEL = 4.0
"""Rate (m/s²) at which the bicycle's speed approaches its set-point."""
BICYCLE_STEER_RATE = 3.0
"""Rate (rad/s) at which the bicycle's steering angle approaches its set-point."""
STATE = ("x", "y", "theta", "steer", "v", "omega", "vx", "vy")
"""The full state of a kinematic robot of any type, in the order of the state matrices; each
type's Table I observation picks its columns (a holonomic robot's v, omega, steer stay 0, a
tank's steer 0)."""


def wrap(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    """Angles wrapped into [-pi, pi)."""
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def arc(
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


@dataclass
class Moved:
    """What one control period of motion did, per robot, before contacts."""

    displacement: NDArray[np.float64]
    """M×2 (m), world frame."""
    turn: NDArray[np.float64]
    """M heading change (rad)."""
    v: NDArray[np.float64]
    """M forward speed at the end of the period (m/s; 0 for holonomic robots)."""
    omega: NDArray[np.float64]
    """M yaw rate at the end of the period (rad/s)."""
    steer: NDArray[np.float64]
    """M steering angle at the end of the period (rad; 0 but for bicycles)."""


class Motion:
    """Action commands and motion of M robots, each of a fixed type (see the module docstring).

    Args:
        config: the world (speeds, turn rate, wheelbase, control period).
        agent_types: one type per robot row; ``config.agent_types`` for one swarm, that tuple
            repeated B times for B swarms.
    """

    def __init__(self, config: WorldConfig, agent_types: Sequence[str]) -> None:
        types = np.array(agent_types)
        self.n_actions = np.array([len(SPECS[t].actions) for t in agent_types])
        self.holonomic = types == "holonomic"
        # Rows of each type: a slice when one type fills the rows (views, no gathering), None when absent.
        self._holo_idx, self._tank_idx, self._bike_idx = (
            _rows_of(types == name) for name in ("holonomic", "tank", "bicycle")
        )
        self._rows = np.arange(len(types))
        self._T = config.control_dt
        self._dt = config.control_dt / SUBSTEPS
        self._wheelbase = config.bicycle_wheelbase
        k = np.arange(1, SUBSTEPS + 1)[None, :]
        self._dv_max = k * (BICYCLE_ACCEL * self._dt)
        self._ds_max = k * (BICYCLE_STEER_RATE * self._dt)
        # Command of action a for robot i: holonomic (vx, vy), tank (v, omega), bicycle (v_set, steer_set).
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
        cmd = np.zeros((len(types), int(self.n_actions.max()), 2))
        for name, table in tables.items():
            if (types == name).any():
                cmd[types == name, : len(table)] = table
        self._cmd = cmd

    def advance(
        self,
        actions: NDArray[np.int64],
        theta: NDArray[np.float64],
        v: NDArray[np.float64],
        steer: NDArray[np.float64],
    ) -> Moved:
        """Hold one (valid) action per robot for one control period from headings, speeds, steering."""
        cmd = self._cmd[self._rows, actions]
        T = self._T
        m = len(self._rows)
        moved = np.zeros((m, 2))
        turn = np.zeros(m)
        v_end = np.zeros(m)
        omega_end = np.zeros(m)
        steer_end = np.zeros(m)
        h, t, b = self._holo_idx, self._tank_idx, self._bike_idx
        if h is not None:
            moved[h] = cmd[h] * T
        if t is not None:
            # Constant v and omega over the period: the arc is exact in one go.
            vt, omega = cmd[t, 0], cmd[t, 1]
            turn[t] = omega * T
            moved[t, 0], moved[t, 1] = arc(theta[t], vt * T, turn[t])
            v_end[t], omega_end[t] = vt, omega
        if b is not None:
            # Speed and steering after each substep (Mb×K): the set-points are constant over the
            # period, so rate-limited approach after k substeps clips the gap at k times the rate.
            v0, s0 = v[b, None], steer[b, None]
            dv = np.minimum(np.maximum(cmd[b, :1] - v0, -self._dv_max), self._dv_max)
            ds = np.minimum(np.maximum(cmd[b, 1:] - s0, -self._ds_max), self._ds_max)
            vb, sb = v0 + dv, s0 + ds
            dturn = vb * np.tan(sb) * (self._dt / self._wheelbase)
            start = theta[b, None] + np.cumsum(dturn, axis=1) - dturn
            dx, dy = arc(start, vb * self._dt, dturn)
            moved[b, 0], moved[b, 1] = dx.sum(axis=1), dy.sum(axis=1)
            turn[b] = dturn.sum(axis=1)
            v_end[b], steer_end[b] = vb[:, -1], sb[:, -1]
            omega_end[b] = dturn[:, -1] / self._dt
        return Moved(moved, turn, v_end, omega_end, steer_end)

    def blocked_speed(
        self,
        vel: NDArray[np.float64],
        theta: NDArray[np.float64],
        hit: NDArray[np.bool_],
        v_end: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """Forward speeds after contacts: a pushed tank or bicycle keeps only the speed it really moved at.

        ``vel`` (M×2) is the measured velocity over the period, ``theta`` the new headings.
        """
        if not hit.any():
            return v_end
        along = vel[:, 0] * np.cos(theta) + vel[:, 1] * np.sin(theta)
        return np.where(hit & ~self.holonomic, along, v_end)
