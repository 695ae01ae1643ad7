"""B kinematic swarms stepped in one vectorised call: the single kinematic backend's dynamics, batched.

The state of every robot of every swarm lives in (B, N) arrays. Motion is the single backend's
``kinematic_motion.Motion`` over the B*N robots laid end to end; contacts and lidar are
``kinematic_world.KinematicWorld`` with a leading batch axis, so swarm b behaves exactly as a
``KinematicBackend`` started from the same poses and given the same actions (robots of different
swarms never meet). It knows nothing of targets, rewards or episodes (``sim/batched_env.py``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.sim.backends.kinematic_motion import STATE, Motion, wrap
from nlswarm_mj.sim.backends.kinematic_world import KinematicWorld
from nlswarm_mj.sim.world import WorldConfig


class BatchedKinematicBackend:
    """B copies of the world of ``config``, each with its own swarm of N robots.

    Args:
        config: the world of every swarm (types, speeds, arena, obstacles, lidar).
        num_envs: B, the number of swarms.
    """

    def __init__(self, config: WorldConfig, num_envs: int) -> None:
        self.config = config
        self.num_envs = num_envs
        b, n = num_envs, config.n_agents
        self.world = KinematicWorld(config)
        self._motion = Motion(config, config.agent_types * num_envs)
        self._pos = np.zeros((b, n, 2))
        self._theta = np.zeros((b, n))
        self._vel = np.zeros((b, n, 2))
        self._v = np.zeros((b, n))
        self._omega = np.zeros((b, n))
        self._steer = np.zeros((b, n))
        self._lidar: NDArray[np.float64] | None = None

    def place(self, swarms: NDArray[np.intp], poses: NDArray[np.float64]) -> None:
        """Put the robots of ``swarms`` (k indices) at rest at ``poses`` (k×N×3: x, y, theta), checked by the caller."""
        self._pos[swarms] = poses[..., :2]
        self._theta[swarms] = wrap(poses[..., 2])
        for state in (self._vel, self._v, self._omega, self._steer):
            state[swarms] = 0.0
        self._lidar = None

    def step(self, actions: NDArray[np.int64]) -> NDArray[np.bool_]:
        """Hold one valid action per robot (B×N) for one control period; return who collided (B×N)."""
        shape = self._theta.shape
        move = self._motion.advance(
            actions.reshape(-1), self._theta.reshape(-1), self._v.reshape(-1), self._steer.reshape(-1)
        )
        new_pos, hit = self.world.resolve(self._pos + move.displacement.reshape(*shape, 2))
        self._vel = (new_pos - self._pos) / self.config.control_dt
        self._pos = new_pos
        self._theta = wrap(self._theta + move.turn.reshape(shape))
        v_end = self._motion.blocked_speed(
            self._vel.reshape(-1, 2), self._theta.reshape(-1), hit.reshape(-1), move.v
        )
        self._v = v_end.reshape(shape)
        self._omega = move.omega.reshape(shape)
        self._steer = move.steer.reshape(shape)
        self._lidar = None
        return hit

    def state(self) -> NDArray[np.float64]:
        """B×N×8 robot states, columns ``kinematic_motion.STATE`` (x, y, theta, steer, v, omega, vx, vy)."""
        out = np.empty((*self._theta.shape, len(STATE)))
        out[..., 0:2] = self._pos
        out[..., 2] = self._theta
        out[..., 3] = self._steer
        out[..., 4] = self._v
        out[..., 5] = self._omega
        out[..., 6:8] = self._vel
        return out

    def positions(self) -> NDArray[np.float64]:
        """B×N×2 robot centres (m); the backend's own array, not to be written."""
        return self._pos

    def headings(self) -> NDArray[np.float64]:
        """B×N headings (rad, in [-pi, pi)); the backend's own array, not to be written."""
        return self._theta

    def lidar(self) -> NDArray[np.float64]:
        """B×N×R ranges (m), ray r at body angle 2*pi*r/R; no hit reads lidar_range. Cached per step; not to be written."""
        if self._lidar is None:
            self._lidar = self.world.cast_rays(self._pos, self._theta)
        return self._lidar
