"""Lidar gating: which discrete actions would drive a robot into something close.

The CML proposes actions from its map alone; gating vetoes those that the rangefinders say
would hit a wall, an obstacle or another robot (the source paper's "lidar gating"). It reads the
simulator's real lidar ranges only, never the world's geometry, so the physics' sensor noise and
blind spots are part of what is being evaluated.

An action moves the robot in a direction in its body frame (ray r points at body angle
2*pi*r/R, ray 0 along the heading):

- holonomic up/down/left/right move along world +y/-y/-x/+x: body angle = world angle - heading;
- tank/bicycle forward is body angle 0, backward pi; tank rotations and every type's ``stop``
  move nothing and are always permitted;
- a bicycle steering primitive drives an arc of radius L / tan(steer); its direction is the chord
  to the point reached after the look-ahead distance (the threshold below): body angle
  threshold * tan(steer) / (2 L).

The rays within ``cone`` of that direction "cover" it, and the action is forbidden when any of
them reads less than ``agent_radius + clearance`` (ranges are measured from the robot's centre,
so the radius is added to the free gap that ``clearance`` asks for).

``stop`` is always permitted. If every other action of a robot would be forbidden (boxed in), the
actions whose covering rays read farthest stay permitted as well, so a robot always has a
least-bad way out rather than being frozen in place by its own sensors.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.agents import BICYCLE_STEER_ANGLES, HOLONOMIC_WORLD_ANGLE, SPECS

DEFAULT_CONE = np.pi / 4
"""Half-angle (rad) of the sector of rays that cover a direction of motion: ±45°."""



class LidarGate:
    """Vectorised action masks for a whole swarm, with the direction tables built once.

    Args:
        agent_types: one type name per agent.
        lidar_rays: rays per robot (R).
        clearance: free gap (m) wanted between the robot's hull and anything ahead.
        agent_radius: robot footprint radius (m).
        bicycle_wheelbase: the bicycle's L (m), for the direction of its steering arcs.
        cone: half-angle (rad) of the rays that cover a direction.

    Raises:
        ValueError: negative clearance, non-positive radius or wheelbase, fewer than 1 ray, a cone
            outside (0, pi], or an unknown agent type.
    """

    def __init__(
        self,
        agent_types: Sequence[str],
        lidar_rays: int,
        clearance: float,
        agent_radius: float = 0.2,
        bicycle_wheelbase: float = 0.35,
        cone: float = DEFAULT_CONE,
    ) -> None:
        if clearance < 0:
            raise ValueError(f"clearance must be >= 0 m, got {clearance}")
        if agent_radius <= 0 or bicycle_wheelbase <= 0:
            raise ValueError(
                f"agent_radius and bicycle_wheelbase must be > 0 m, got {agent_radius}, {bicycle_wheelbase}"
            )
        if not isinstance(lidar_rays, int) or lidar_rays < 1:
            raise ValueError(f"lidar_rays must be a whole number >= 1, got {lidar_rays!r}")
        if not 0 < cone <= np.pi:
            raise ValueError(f"cone must be in (0, pi] rad, got {cone}")
        unknown = sorted({t for t in agent_types if t not in SPECS})
        if unknown:
            raise ValueError(f"unknown agent type(s) {unknown}; allowed: {', '.join(SPECS)}")
        self.agent_types = tuple(agent_types)
        self.threshold = agent_radius + clearance
        """Range (m, from the robot's centre) below which a covering ray forbids an action."""
        self.n_actions = np.array([len(SPECS[t].actions) for t in self.agent_types])
        n, width = len(self.agent_types), int(self.n_actions.max())
        # Direction of each action: body-frame angle, plus a world-frame flag (holonomic); NaN = no motion.
        body = np.full((n, width), np.nan)
        world = np.zeros((n, width), dtype=bool)
        for i, t in enumerate(self.agent_types):
            body[i, : self.n_actions[i]] = _action_directions(t, self.threshold, bicycle_wheelbase)
            world[i] = t == "holonomic"
        self._direction = body
        self._valid = np.arange(width)[None, :] < self.n_actions[:, None]
        self._moves = (
            np.arange(width)[None, :] < self.n_actions[:, None] - 1
        )  # every action but the trailing stop
        self._ray_angles = 2.0 * np.pi * np.arange(lidar_rays) / lidar_rays
        self._cone = cone + 1e-9  # rays exactly at the cone's edge count
        # Body-frame directions do not change: their covering rays are found once.
        self._static_rows = ~world.any(axis=1)
        self._all_static = bool(self._static_rows.all())
        self._holo_rows = np.flatnonzero(~self._static_rows)
        # the holonomic rows as a slice when they are the whole swarm: views instead of gathers
        self._holo_sel = slice(None) if len(self._holo_rows) == n else self._holo_rows
        self._static_covered = self._covers(np.where(world, np.nan, body))
        # Holonomic rows: their covering rays are kept while each heading stays within the slack
        # (rad) that leaves every ray-to-direction gap on the same side of the cone (see masks).
        self._cached_headings = np.full(len(self._holo_rows), np.nan)
        self._slack = np.zeros(len(self._holo_rows))
        self._covered = self._static_covered.copy()

    def _gaps(self, direction: NDArray[np.float64]) -> NDArray[np.float64]:
        """Angle (…×R, rad) from each body-frame direction to each ray (NaN for no direction)."""
        return np.abs((direction[..., None] - self._ray_angles + np.pi) % (2.0 * np.pi) - np.pi)

    def _covers(self, direction: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Which rays (…×R) lie within the cone of each body-frame direction (NaN: none)."""
        return self._gaps(direction) <= self._cone  # NaN compares False: no motion, never gated

    def _holonomic_covered(self, headings: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Covering rays of every row, the holonomic rows' turned into their body frame.

        A gap |wrap(direction - heading - ray)| moves by at most |dh| when the heading moves by
        dh, so while every heading stays closer to the one the rays were found for than the
        smallest |gap - cone| of its row, the same rays cover each direction. Held headings (the
        holonomic robots' yaw is servoed) then cost one comparison instead of the angle algebra.
        """
        held = np.abs(headings[self._holo_sel] - self._cached_headings) < self._slack
        if not held.all():
            moved = ~held  # NaN (not cached yet, or a NaN heading) counts as moved
            rows = self._holo_rows[moved]
            gaps = self._gaps(self._direction[rows] - headings[rows, None])
            self._covered[rows] = gaps <= self._cone
            slack = np.abs(gaps - self._cone)
            # less a margin far above the rounding of the angle algebra (~1e-15 rad)
            self._slack[moved] = np.where(np.isnan(slack), np.inf, slack).min(axis=(1, 2)) - 1e-12
            self._cached_headings[moved] = headings[rows]
        return self._covered

    def masks(self, lidar: NDArray[np.float64], headings: NDArray[np.float64]) -> NDArray[np.int8]:
        """Action masks of all robots.

        Args:
            lidar: N×R rangefinder readings (m) from the simulator.
            headings: N robot headings (rad); used only to turn world-frame directions into body frame.

        Returns:
            N×A int8 array (A = most actions of any type), 1 = permitted; columns beyond a robot's
            own action count are 0. Row i's first ``n_actions[i]`` entries are its mask.

        Raises:
            ValueError: arrays whose shapes do not match the swarm.
        """
        lidar = np.asarray(lidar, dtype=np.float64)
        headings = np.asarray(headings, dtype=np.float64)
        n, r = len(self.agent_types), len(self._ray_angles)
        if lidar.shape != (n, r) or headings.shape != (n,):
            raise ValueError(
                f"need lidar of shape {(n, r)} and headings of shape {(n,)}; got {lidar.shape}, {headings.shape}"
            )
        if self._all_static:
            covered = self._static_covered
        else:  # world-frame directions into the body frame
            covered = self._holonomic_covered(headings)
        far = lidar >= self.threshold  # N×R; a NaN reading is not far
        blocked = np.greater(covered, far[:, None, :]).any(axis=2)  # a covering ray is close
        permitted = np.greater(self._valid, blocked)  # (N, A): valid and not blocked
        can_move = (permitted & self._moves).any(axis=1)
        if not can_move.all():
            boxed = np.flatnonzero(~can_move)  # only these rows change
            moves = self._moves[boxed]
            # the covering rays' nearest reading per action (inf = nothing to hit)
            nearest = np.where(covered[boxed], lidar[boxed, None, :], np.inf).min(axis=2)
            best = np.where(moves, nearest, -np.inf).max(axis=1, keepdims=True)
            permitted[boxed] |= (nearest >= best) & moves
        return permitted.astype(np.int8)


def _action_directions(agent_type: str, lookahead: float, wheelbase: float) -> NDArray[np.float64]:
    """Body-frame direction (rad) of each action of ``agent_type`` (world frame for holonomic)."""
    if agent_type == "holonomic":
        return np.array([HOLONOMIC_WORLD_ANGLE[a] for a in SPECS["holonomic"].actions])
    if agent_type == "tank":
        return np.array(
            [0.0, np.pi, np.nan, np.nan, np.nan]
        )  # rotations in place and stop move nothing
    arcs = [lookahead * np.tan(s) / (2.0 * wheelbase) for s in BICYCLE_STEER_ANGLES]
    return np.array([0.0, np.pi, *arcs, np.nan])


def action_mask(
    agent_type: str,
    lidar_ranges: NDArray[np.float64],
    heading: float,
    clearance: float,
    agent_radius: float = 0.2,
    bicycle_wheelbase: float = 0.35,
    cone: float = DEFAULT_CONE,
) -> NDArray[np.int8]:
    """Action mask of one robot from its own lidar (see the module docstring for the rule).

    Args:
        agent_type: ``holonomic``, ``tank`` or ``bicycle``.
        lidar_ranges: its R readings (m), ray r at body angle 2*pi*r/R.
        heading: its heading (rad).
        clearance: free gap (m) wanted ahead of its hull.
        agent_radius: its footprint radius (m).
        bicycle_wheelbase: the bicycle's L (m).
        cone: half-angle (rad) of the rays that cover a direction.

    Returns:
        int8 array with one entry per action of the type, 1 = permitted.
    """
    ranges = np.asarray(lidar_ranges, dtype=np.float64).reshape(1, -1)
    gate = LidarGate(
        [agent_type], ranges.shape[1], clearance, agent_radius, bicycle_wheelbase, cone
    )
    return gate.masks(ranges, np.array([heading], dtype=np.float64))[0, : gate.n_actions[0]]
