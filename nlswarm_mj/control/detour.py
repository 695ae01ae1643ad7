"""Detours for gated holonomic robots: follow what blocks the CML's choice until the CML is closer.

Why. With lidar gating, the greedy CML's best action (eq. 5) may be vetoed: a box or a robot lies
ahead. Its next-best actions are the two sideways moves, and which of them is better flips as the
robot moves (the interpolated read-out makes eq. 5 a smooth function of position), so the robot
jitters left-right-left in front of the obstacle for ever: "gated agents sometimes got stuck".
Two robots meeting head-on do the same in mirror image.

What. A bug-style boundary follower on the holonomic robot's four world-frame moves, started and
ended by the CML:

- *hit*: the CML's ungated best motion p is gated (and the robot is farther than ``min_distance``
  from its target). The robot sidesteps to the side whose eq. 5 utility is larger; when the two
  are within ``tie`` of each other, to its right (facing p), so two robots meeting head-on pass
  each other instead of sidestepping into each other. A robot that hits again no closer than its
  closest hit keeps that hit's side (Bug2 keeps its side; alternating walks it back and forth).
  It remembers its closest latent distance to the goal at a hit, ‖s* − s‖.
- *follow*: each period it tries, in order, to turn toward the side the obstacle is on (only
  after ``min_run`` periods straight, else it circles on the spot where the gate sees nothing;
  at once where the way ahead is gated, else between two robots it reverses back and forth), to
  keep its direction, to turn away, to reverse: the first move the gate permits (the right- or
  left-hand rule on a 4-neighbour lattice), so it hugs the obstacle at the gate's clearance.
- *leave*: the CML's best motion is permitted again and its latent distance to the goal is below
  the hit's (the Bug2 rule, with the CML's own distance instead of a Euclidean one); or it is
  permitted again after ``leave_after`` periods of detour and the robot is no farther from its
  target than at this detour's hit (``retreat`` allowed for the sidestep itself): the sidestep has
  cleared the gate's cone, so the straight move closes in without going round the obstacle (Bug2
  alone walked each robot round every robot parked in its way); or the obstacle is lost (the move toward its side stayed free for a whole run: open space), except
  after a hit no closer than an earlier one (leaving there led straight back to it); or the
  detour has lasted ``max_periods``, or carried the robot ``give_up`` metres farther from its target
  than at its hit (it was following a robot that drives the wrong way beside it, or round a
  long wall on the far side): the next one then takes the other side. Then eq. 5 decides again.

Measured (bench/results/gating.md): with a 60° gate cone and 0.35 m clearance, 10 robots among
four boxes reach 98–99 % of their targets on both simulators, 1–2 % stuck, ~0 contacts. The leave
after a sidestep and the give-up distance (BENCHMARKS.md, "Gated holonomic robots and lines that
fit"): gated kinematic evaluate on development seeds 40–44, path-length ratio 1.24 → 1.15 (worst
seed 1.51 → 1.28), success 100 % → 99.8 %.

The follower only narrows the mask the CML plans under to one move; the gate and the planner are
unchanged, so a robot that never meets a vetoed best action behaves exactly as without it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.arrays import as_numpy, norms
from nlswarm_mj.control.piece import Decision, Period, Piece, grow_rows

if TYPE_CHECKING:
    from cml import CognitiveMapLearner

UP, DOWN, LEFT, RIGHT = 0, 1, 2, 3
"""The holonomic motion actions (``agents.SPECS['holonomic']``: up, down, left, right, stop)."""
CCW = np.array([LEFT, RIGHT, DOWN, UP])
"""A quarter turn counter-clockwise of each move (up -> left -> down -> right -> up)."""
CW = np.array([RIGHT, LEFT, UP, DOWN])
"""A quarter turn clockwise of each move."""
REVERSE = np.array([DOWN, UP, RIGHT, LEFT])
"""The opposite of each move."""


class Detour:
    """Per-robot boundary-following state for a swarm of holonomic robots.

    Rows are robot ids (the controller's row in the swarm); the state grows on demand.

    Args:
        tie: utilities (eq. 5) closer than this pick the right-hand sidestep.
        max_periods: periods after which a detour is abandoned (greedy again).
        min_distance: no detour starts within this distance (m) of the target (it has arrived
            as far as the evaluation is concerned; circling an arrived neighbour would lose it).
        min_run: periods straight before the follower turns toward the obstacle's side.
        leave_after: periods of detour after which a permitted best move ends it, if the robot
            is no more than ``retreat`` (m) farther from its target than at the hit.
        give_up: a detour that has carried the robot this much (m) farther from its target than
            at its hit ends, and the next one takes the other side.

    Raises:
        ValueError: negative tie, retreat or min_distance, max_periods, min_run or leave_after < 1,
            give_up <= 0.
    """

    def __init__(self, tie: float = 0.05, max_periods: int = 60, min_distance: float = 0.5, min_run: int = 5,
                 leave_after: int = 5, retreat: float = 0.15, give_up: float = 1.0) -> None:
        if (tie < 0 or max_periods < 1 or min_distance < 0 or min_run < 1 or leave_after < 1 or retreat < 0
                or give_up <= 0):
            raise ValueError(
                f"need tie >= 0, max_periods >= 1, min_distance >= 0 m, min_run >= 1, leave_after >= 1, "
                f"retreat >= 0 m and give_up > 0 m; got {tie}, {max_periods}, {min_distance}, {min_run}, "
                f"{leave_after}, {retreat}, {give_up}"
            )
        self.min_run = int(min_run)
        self.leave_after = int(leave_after)
        self.retreat = float(retreat)
        self.give_up = float(give_up)
        self.tie = float(tie)
        self.max_periods = int(max_periods)
        self.min_distance = float(min_distance)
        self.reset()

    def reset(self) -> None:
        """Forget every detour (a new episode)."""
        self.heading = np.full(0, -1, dtype=np.int64)
        """Current detour move per robot, −1 = not detouring."""
        self.side = np.zeros(0, dtype=np.int64)
        """+1: the obstacle is counter-clockwise of the move (left-hand wall), −1: clockwise."""
        self.hit_distance = np.zeros(0)
        """Latent distance at the robot's closest hit since its target was set (inf = none)."""
        self.periods = np.zeros(0, dtype=np.int64)
        self.run = np.zeros(0, dtype=np.int64)
        """Periods since the last change of direction."""
        self.flip = np.zeros(0, dtype=bool)
        """The robot's last detour timed out: its next one sidesteps the other way."""
        self.seen = np.zeros(0, dtype=bool)
        """The gate vetoed the move toward the obstacle's side since the last turn (it is still there)."""
        self.again = np.zeros(0, dtype=bool)
        """This detour began at a hit no closer than an earlier one: the obstacle did not go away."""
        self.target = np.zeros((0, 2))
        self.hit_at = np.zeros(0)
        """Distance (m) to the target where the current detour began."""

    @property
    def active(self) -> NDArray[np.bool_]:
        """Which robots are detouring."""
        return self.heading >= 0

    def restrict(
        self,
        ids: NDArray[np.int64],
        utilities: NDArray[np.float64],
        latent_distance: NDArray[np.float64],
        distance: NDArray[np.float64],
        targets: NDArray[np.float64],
        mask: NDArray[np.int8],
    ) -> NDArray[np.int8]:
        """The mask the CML plans under: the gate's, narrowed to one move for detouring robots.

        Args:
            ids: robot ids of the rows (B,).
            utilities: eq. 5 utilities of the four moves (B, 4), ungated.
            latent_distance: ‖s* − s‖ per row (B,).
            distance: Euclidean distance (m) to the target per row (B,).
            targets: target (x, y) per row (B, 2); a new target ends a detour.
            mask: the gate's mask (B, 5), 1 = permitted (moves, then stop).

        Returns:
            (B, 5) int8 mask.
        """
        self._grow(int(ids.max()) + 1 if len(ids) else 0)
        out = np.array(mask, dtype=np.int8, copy=True)
        free = out[:, :4] != 0
        if not free.any():
            return out
        rows = np.arange(len(ids))
        best = np.argmax(utilities, axis=1)
        best_free = free[rows, best]
        old = self.target[ids]
        if not (old == targets).all():  # some target moved (NaN: none yet): its detour ends
            # ~np.isclose(old, targets).all(axis=1) for finite targets (every row here has one), without its set-up
            moved = ~(np.abs(old - targets) <= 1e-8 + 1e-5 * np.abs(targets)).all(axis=1)
            self.heading[ids[moved]] = -1
            self.hit_distance[ids[moved]] = np.inf
        self.target[ids] = targets
        on = self.heading[ids] >= 0
        if on.any():
            # leave: the CML's choice is free again and the CML says it is closer than at the hit
            leave = on & best_free & (latent_distance < self.hit_distance[ids])
            # the sidestep cleared the gate's cone and the robot has not backed away: go straight
            leave |= on & best_free & (self.periods[ids] >= self.leave_after) & (
                distance <= self.hit_at[ids] + self.retreat)
            timed_out = on & ((self.periods[ids] >= self.max_periods) | (distance > self.hit_at[ids] + self.give_up))
            if timed_out.any():
                self.flip[ids[timed_out]] ^= True  # that side led nowhere: the next detour takes the other
                self.hit_distance[ids[timed_out]] = np.inf
                leave |= timed_out
            self.heading[ids[leave]] = -1
            on &= ~leave
        # hit: the CML's choice is gated, the robot is not at its target, and some move is free
        hit = ~(on | best_free) & (distance > self.min_distance) & free.any(axis=1)
        if hit.any():
            h = np.flatnonzero(hit)
            right, left = CW[best[h]], CCW[best[h]]  # facing p: its right is a clockwise quarter turn
            u_right, u_left = utilities[h, right], utilities[h, left]
            go_right = u_right >= u_left - self.tie
            go_right ^= self.flip[ids[h]]
            # hitting again no closer than before: the same obstacle, so the same side (Bug2 keeps
            # its side; alternating sides between hits walks a robot back and forth)
            again = latent_distance[h] >= self.hit_distance[ids[h]]
            go_right = np.where(again, self.side[ids[h]] > 0, go_right)
            go_right = np.where(free[h, right] & free[h, left], go_right, free[h, right])
            heading = np.where(go_right, right, left)
            # moving right of p, the obstacle (at p) is counter-clockwise of the move: side +1
            self.side[ids[h]] = np.where(go_right, 1, -1)
            self.heading[ids[h]] = heading
            self.hit_distance[ids[h]] = np.minimum(self.hit_distance[ids[h]], latent_distance[h])
            self.periods[ids[h]] = 0
            self.run[ids[h]] = 0
            self.seen[ids[h]] = True  # the vetoed best move is the obstacle's side
            self.again[ids[h]] = again
            self.hit_at[ids[h]] = distance[h]
            on |= hit
        if not on.any():
            return out
        r = np.flatnonzero(on)
        d = ids[r]
        heading, left_wall = self.heading[d], self.side[d] > 0
        toward = np.where(left_wall, CCW[heading], CW[heading])
        away = np.where(left_wall, CW[heading], CCW[heading])
        # turning toward the obstacle only after a straight run: where the gate sees nothing on
        # that side (a corner, or the obstacle out of range) it would otherwise circle on the spot;
        # or where the way ahead is gated too (else, between two obstacles, it reverses for ever)
        may_turn = (self.run[d] >= self.min_run) | ~free[r, heading]
        free_toward = free[r, toward]
        self.seen[d] |= ~free_toward
        # free toward the obstacle's side after a whole run without seeing it there: it is lost
        # (open space), so the follower would only circle; eq. 5 decides again. Not after a hit
        # no closer than an earlier one: leaving there led straight back (Bug2: follow until closer)
        lost = may_turn & free_toward & ~self.seen[d] & ~self.again[d]
        if lost.any():
            self.heading[d[lost]] = -1
            r, d, heading, toward, away, may_turn = (v[~lost] for v in (r, d, heading, toward, away, may_turn))
        # the first move the gate permits of: toward the obstacle (when it may turn), ahead, away, back
        options = np.stack([toward, heading, away, REVERSE[heading]], axis=1)
        permitted = free[r[:, None], options]
        permitted[:, 0] &= may_turn
        boxed = ~permitted.any(axis=1)  # nothing free: keep the detour, the controller makes it wait
        choice = np.where(boxed, -1, options[np.arange(len(r)), permitted.argmax(axis=1)])
        turned = ~boxed & (choice != heading)
        self.run[d] = np.where(turned, 0, self.run[d] + 1)
        self.seen[d[turned]] = False
        self.heading[d[~boxed]] = choice[~boxed]
        self.periods[d] += 1
        out[r, :4] = 0
        out[r[~boxed], choice[~boxed]] = 1
        return out

    def _grow(self, n: int) -> None:
        if n <= len(self.heading):  # every array has as many rows
            return
        grow_rows(self, n, {"heading": -1, "side": 0, "hit_distance": np.inf, "periods": 0, "run": 0,
                            "flip": False, "seen": False, "again": False, "target": np.nan, "hit_at": np.inf})


class DetourPiece(Piece):
    """The controller's hook for :class:`Detour` (``PlannerOptions.detour``): it narrows the gate's mask.

    Args:
        model: the CML (4 plain holonomic codes), for eq. 5 ungated; read live, as training replaces W_v.
        min_distance: as for :class:`Detour`.
        planner_scores: the planner computes eq. 5's utilities from these very arrays (greedy, the read-out's
            latent states passed to it): the utilities computed here stay on the decision, so the planner
            gates them instead of computing the same product again (``Planner.act(..., scores=)``).
    """

    def __init__(self, model: CognitiveMapLearner | Any, min_distance: float, planner_scores: bool = False) -> None:
        self.model = model
        self.state = Detour(min_distance=min_distance)
        self.planner_scores = bool(planner_scores)

    def reset(self) -> None:
        self.state.reset()

    def restrict(self, period: Period, decision: Decision,
                 mask: NDArray[np.integer] | None) -> NDArray[np.integer] | None:
        if mask is None:  # no gate: nothing vetoes the CML's choice
            return None
        rows = decision.rows
        gap = decision.goals - decision.latent
        scores = gap @ self.model.W_v  # eq. 5, ungated: the planner's (goal_states − s) @ W_v on the same arrays
        if self.planner_scores and decision.scores is None:
            decision.scores = scores
        latent_distance = as_numpy(norms(gap, 1))
        return self.state.restrict(rows, as_numpy(scores), latent_distance, period.distances[rows],
                                   period.targets[rows, :2], mask)
