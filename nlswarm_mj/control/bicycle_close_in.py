"""Closing in inside the goal cell (bicycles): an arc that passes through the target, or a straight
reverse that makes room for one.

Why. The CML plans between cells (0.5 m): a bicycle has arrived, for its map, in its target's cell,
and the approach piece lets it drive on only while its held motion still closes in. One that enters
the cell on a line passing the target 0.5 m off stops at that line's closest point, 0.50-0.55 m
away, just outside the success radius, for good ("stuck"). Tanks face the target and drive up to it
(``close_in.py``); a bicycle cannot turn in place: it turns only while driving forward, on an arc of
radius L / tan(steer) (0.61 m at 30°), and it reverses straight.

What. An arrived bicycle, not coasting, farther than ``radius`` from its target, looks each period at
where each motion would take it: straight forward or backward (the closest point of that line to the
target) or one of the four steering arcs (the closest point of the circle it drives). Of the motions
whose path passes within ``aim`` of the target within ``reach`` metres it takes the one that gets there
soonest (the motion it is already making is kept while its path passes within ``radius``, so that it does
not dither); when none does, it reverses straight, which moves the target ahead of it until an arc fits
(where the gate vetoes the reverse, or the target is farther than ``reach``, where reversing only takes it
farther, a longer path through the target will do, or else one that passes within ``radius``, where it stops;
with none of those a far target is reversed from all the same). Only motions the gate permits are taken; with none that helps it waits (stop)
rather than push into a neighbour. Within ``radius`` it stops; the settle piece
holds it. While it manoeuvres it counts as arrived (the CML is not asked to plan inside its goal cell),
for at most ``patience`` periods per target and within ``leash`` of the target; after that the
planner has it back.

Circling. Eq. 5 may pick the same hard steer at every node of a circle round the target that never
enters its cell nor comes within the settle radius (0.6-0.7 m off, lap after lap: the revisit memory is
shorter than the circle). A bicycle within ``leash`` of its target whose heading has turned a full
circle without getting ``PROGRESS`` m closer has arrived as near as its map takes it, and closes in as
above, while its patience for that target lasts: a bicycle whose manoeuvre timed out is not held
arrived by its laps (it stood still a metre off to the end of the command, MuJoCo development seed 97). A push does not turn a bicycle round, so a parked bicycle pushed off its point is the planner's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.agents import BICYCLE_STEER_ANGLES, BICYCLE_WHEELBASE, SPECS
from nlswarm_mj.control.node_hold import TARGET_MOVE
from nlswarm_mj.control.piece import Period, Piece, grow_rows

_ACTIONS = SPECS["bicycle"].actions
FORWARD, BACKWARD, STOP = _ACTIONS.index("forward"), _ACTIONS.index("backward"), _ACTIONS.index("stop")
STEERS = tuple(_ACTIONS.index(a) for a in ("steer_hard_left", "steer_left", "steer_right", "steer_hard_right"))
"""The steering motions, in the order of ``BICYCLE_STEER_ANGLES``."""

AIM = 0.2
"""Metres: a motion is started only if its path passes this close to the target."""
PATIENCE = 150
"""Control periods (15 s) a bicycle may manoeuvre for one target."""
REACH = 1.0
"""Metres: a path through the target longer than this (most of a circle) is taken only when reversing is vetoed
or the target is farther than this (reversing would only take it farther);
a short reverse brings the target ahead, where a quarter circle reaches it."""
PROGRESS = 0.02
"""Metres closer than its best that restart a bicycle's count of turning (as ``arrive_stalled``'s)."""
LEASH = 1.2
"""Metres from the target beyond which a manoeuvring bicycle is given back to the planner."""


def motion_paths(offsets: NDArray[np.float64], wheelbase: float = BICYCLE_WHEELBASE) -> tuple[NDArray, NDArray]:
    """For targets at ``offsets`` in the bicycle's frame (K × 2: ahead, left; m): how close each motion's
    path passes to the target and how far the bicycle drives until then (K × n_motions each, m; the
    columns are the env's motions: forward, backward, the four steers)."""
    ahead, left = offsets[:, 0], offsets[:, 1]
    distance = np.hypot(ahead, left)
    n = len(offsets)
    closest, travel = np.empty((n, 2 + len(STEERS))), np.empty((n, 2 + len(STEERS)))
    for column, sign in ((FORWARD, 1.0), (BACKWARD, -1.0)):
        along = sign * ahead
        closest[:, column] = np.where(along > 0, np.abs(left), distance)
        travel[:, column] = np.maximum(along, 0.0)
    for column, angle in zip(STEERS, BICYCLE_STEER_ANGLES):
        side = np.sign(angle)
        r = wheelbase / np.tan(abs(angle))
        # the circle's centre lies r to the steering side; the bicycle starts at angle -side·pi/2 about
        # it and sweeps counter-clockwise (left) or clockwise (right)
        closest[:, column] = np.abs(np.hypot(ahead, left - side * r) - r)
        at = np.arctan2(left - side * r, ahead)
        travel[:, column] = r * np.remainder(side * (at + side * np.pi / 2), 2 * np.pi)
    return closest, travel


class BicycleCloseIn(Piece):
    """Arrived bicycles farther than ``radius`` (m) from their target drive an arc through it, reversing
    first where none fits (``PlannerOptions.close_in`` for bicycles).

    Raises:
        ValueError: radius <= 0, aim outside (0, radius], patience < 1 or leash <= radius.
    """

    def __init__(self, radius: float, aim: float = AIM, patience: int = PATIENCE, leash: float = LEASH,
                 reach: float = REACH, wheelbase: float = BICYCLE_WHEELBASE) -> None:
        if not radius > 0 or not 0 < aim <= radius or patience < 1 or not leash > radius:
            raise ValueError(f"bicycle close_in needs radius > 0 m, 0 < aim <= radius, patience >= 1 and leash > radius; "
                             f"got {radius!r}, {aim!r}, {patience!r}, {leash!r}")
        self.radius, self.aim, self.patience, self.leash = float(radius), float(aim), int(patience), float(leash)
        self.reach, self.wheelbase = float(reach), float(wheelbase)
        self.reset()

    def reset(self) -> None:
        self.closing = np.zeros(0, dtype=bool)
        """Per robot, whether this piece moved it last period."""
        self.last = np.zeros(0, dtype=np.int64)
        """Per robot, the motion this piece sent last period (``STOP`` = none)."""
        self.spent = np.zeros(0, dtype=np.int64)
        """Per robot, periods manoeuvred for its current target."""
        self.target = np.zeros((0, 2))
        """Per robot, the target those periods were spent on (NaN: none yet)."""
        self.best = np.zeros(0)
        """Per robot, its closest distance (m) to that target since it last got ``PROGRESS`` closer."""
        self.turned = np.zeros(0)
        """Per robot, radians its heading has turned since then."""
        self.heading = np.zeros(0)
        """Per robot, its heading last period (NaN: none yet)."""

    def start(self, period: Period) -> None:
        n = len(period.arrived)
        grow_rows(self, n, {"closing": False, "last": STOP, "spent": 0, "target": np.nan, "best": np.inf,
                            "turned": 0.0, "heading": np.nan})
        closing, last, spent, target = self.closing[:n], self.last[:n], self.spent[:n], self.target[:n]
        moved = ~(np.hypot(*(period.targets - target).T) < TARGET_MOVE)  # NaN: a new target
        spent[moved], target[moved] = 0, period.targets[moved]
        distance = np.where(period.has_target, period.distances, np.nan)
        self._circling(period, moved, distance)
        mine = closing & period.has_target & (distance <= self.leash) & (spent < self.patience)
        period.arrived[mine] = True  # reversing takes it beyond the settle radius: it is still arriving
        done = mine & ~(distance > self.radius)  # within the radius: it stops, whatever the approach held
        period.actions[done], period.coasting[done] = STOP, False
        closing[:] = False
        rows = np.flatnonzero(period.arrived & (~period.coasting | mine) & (distance > self.radius)
                              & (spent < self.patience))
        if len(rows) == 0:
            return
        mask = None if period.action_mask is None else period.action_mask[rows]
        action = self._motions(period.states[rows], period.targets[rows], last[rows], mask)
        closing[rows], last[rows], spent[rows] = True, action, spent[rows] + 1
        period.actions[rows] = action
        period.coasting[rows] = action != STOP

    def _circling(self, period: Period, moved: NDArray[np.bool_], distance: NDArray[np.float64]) -> None:
        """Count each bicycle's turning since it last got closer; one that turned a full circle within the leash
        has arrived (``period.arrived``)."""
        n = len(distance)
        best, turned, heading = self.best[:n], self.turned[:n], self.heading[:n]
        theta = period.states[:, 2]
        turn = np.abs(np.remainder(theta - heading + np.pi, 2 * np.pi) - np.pi)
        turned += np.where(np.isnan(turn), 0.0, turn)
        heading[:] = theta
        closer = moved | (distance < best - PROGRESS)
        best[closer], turned[closer] = np.where(np.isnan(distance[closer]), np.inf, distance[closer]), 0.0
        # only while it may still manoeuvre for this target: once its patience is spent the planner has it back
        # (arrived by circling after that, it stood still where it was, a metre off, to the end of the command)
        circling = (period.has_target & ~period.arrived & (distance <= self.leash) & (turned >= 2 * np.pi)
                    & (self.spent[:n] < self.patience))
        period.arrived[circling] = True

    def _motions(self, states: NDArray[np.float64], targets: NDArray[np.float64], last: NDArray[np.int64],
                 mask: NDArray[np.integer] | None) -> NDArray[np.int64]:
        """The motion of each bicycle (rows of ``states``) toward its target this period, of those ``mask`` permits
        (K × n_env_actions, None = all), ``STOP`` when none helps."""
        gap = targets - states[:, :2]
        cos, sin = np.cos(states[:, 2]), np.sin(states[:, 2])
        offsets = np.stack([cos * gap[:, 0] + sin * gap[:, 1], -sin * gap[:, 0] + cos * gap[:, 1]], axis=1)
        closest, travel = motion_paths(offsets, self.wheelbase)
        n, m = closest.shape
        allowed = np.ones((n, m), dtype=bool) if mask is None else np.asarray(mask)[:, :m] > 0
        fits = (closest <= self.aim) & allowed
        near = (closest <= self.radius) & allowed
        kept = np.zeros((n, m), dtype=bool)
        keeps = (last != STOP) & (last != BACKWARD)
        kept[keeps, last[keeps]] = True
        kept &= near
        reverse = np.zeros((n, m), dtype=bool)
        reverse[:, BACKWARD] = allowed[:, BACKWARD]
        # a reverse brings a target within reach ahead of the bicycle; one farther than that (arrived by circling,
        # up to the leash) it only takes farther: it reversed out to the leash, was driven back in, and reversed
        # again, until its patience ran out (MuJoCo development seed 85)
        helps = reverse & (np.hypot(offsets[:, 0], offsets[:, 1]) <= self.reach)[:, None]
        # in order of preference: a path through the target soon, the motion it is making, a reverse that helps,
        # a long path, a path that only passes within the radius (it stops there), any reverse
        tiers = (fits & (travel <= self.reach), kept, helps, fits, near, reverse)
        action = np.full(n, STOP, dtype=np.int64)
        open_rows = np.ones(n, dtype=bool)
        for tier in tiers:
            take = open_rows & tier.any(axis=1)
            action[take] = np.argmin(np.where(tier, travel, np.inf), axis=1)[take]
            open_rows &= ~take
        return action
