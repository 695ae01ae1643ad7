"""Detours for gated tanks: follow what blocks the CML's drive, probing with the gate, until the CML is closer.

Why. A gated tank whose drive toward its target is vetoed (a neighbour parked at its own target,
or two tanks face to face) takes eq. 5's next-best action, a turn (turns are never gated); in the
headings whose drive is free the CML does not want to drive, so it turns back and spins in place
for ever (bench/results/controllers-findings.md, "Gated tanks still spin"): the holonomic robots'
"stuck behind an obstacle" in a tank's body.

What. The holonomic boundary follower (``nlswarm_mj.control.detour``) on the tank's four world
moves: with 4 heading bins a heading *is* a world move (bin h = east, north, west, south), driven
forward when facing it or backward when facing away. The gate says only whether the two moves
along the current heading are free (its forward and backward entries), so the follower uses it as
a probing sensor: what it has seen in the current cell is remembered (free, blocked, unknown), and
a move not seen yet is probed by turning to face it. A way seen blocked is forgotten after
``FORGET`` periods without seeing it again: what blocked it (a neighbour driving to its own point)
may have gone, and a tank that remembered every way blocked waited in its cell to the end of the
command beside ways that had opened (development seeds 67 and 70: tanks stood still for 40-60 s
with a way to their target free). Started and ended by the CML:

- *hit*: at a decision, eq. 5's best action, ungated (the planner's own scores over the node's
  codes), is a drive that the gate vetoes, farther than ``min_distance`` from the target. The
  robot takes the side (a quarter turn right or left of the vetoed move) whose drive the CML's map
  predicts to end closer to the goal, to its right on a tie (two tanks face to face pass each
  other); every later hit for the same target keeps that side (Bug2 keeps its side), until a
  detour times out, which flips it. It remembers its closest latent distance at a hit.
- *spin*: a tank that turned a full turn on the spot (``SPIN``) far from its target without a hit
  (eq. 5's best action a turn each time, never the vetoed drive: it turns left and right in front
  of a parked robot for ever) hits as if the drive along the way it saw blocked in this cell that
  the CML's map predicts to end closest to the goal had been vetoed; spinning where nothing is
  blocked is left to the CML.
- *follow*: at each decision it takes the first of: the move toward the obstacle's side (only
  after ``min_leg`` metres driven along the current move: counted in cells entered, a tank beside a
  cell corner crossed an edge every 0.1 m and circled that corner for ever), the current move, the
  move away, the reverse — before its first drive: its side, the other side (where a wall
  blocks the side it took), back off — and last the obstacle's side before a leg is driven (the only way
  out of a dead end: an object agent in an arena corner beside a parked line waited there until its walk
  to room timed out, development seed 64) — skipping moves seen blocked in this cell — driving it if it is along
  its heading and free, else turning toward it (the turn is held to the bin centre by the hold's
  ``align``; the next decision sees whether that way is free).
- *fenced*: where every world move is seen blocked but the gate showed a drive free at a heading between
  the bins while the robot turned (two walls in an arena corner, parked neighbours), it turns to that
  heading and drives out of its cell (``nlswarm_mj.control.tank_gap``) instead of waiting.
- *wait*: within ``min_distance`` of the target a vetoed drive stops the robot instead (turning
  away from it is the spin on the spot, next to its target).
- *lost*: it turned toward the obstacle's side ``LOST_TURNS`` times in a row with no way it would
  have taken seen blocked (three quarters of a circle around nothing): the detour ends and eq. 5
  decides (the side and the hit's distance are kept for the next hit).
- *leave*: eq. 5's best action is permitted and the latent distance of the robot's cell to the
  goal (nearest heading, nearest goal member, so turning on the spot is not progress) is below the
  hit's; or the detour has lasted ``max_periods``. Then eq. 5 decides again.

Every move is a tank primitive the CML was trained on (turn to a bin centre, drive one cell); the
follower only narrows the mask the CML plans under to one action, and needs the hold piece, which
asks it at every node (commit's "keep driving" would skip its checks).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.arrays import amin, as_numpy, nearest_distance, norms, one_of
from nlswarm_mj.control.hold import Hold
from nlswarm_mj.control.latent_goal import LatentGoal
from nlswarm_mj.control.node_hold import TARGET_MOVE
from nlswarm_mj.control.piece import Decision, Period, Piece, grow_rows
from nlswarm_mj.control.row_memo import RowMemo
from nlswarm_mj.control.tank_gap import DONE, GapMemory

FORWARD, BACKWARD, LEFT, RIGHT = 0, 1, 2, 3
"""The tank's motion actions (``agents.SPECS['tank']``: forward, backward, rotate_left, rotate_right, stop)."""
_MOTIONS = np.arange(4)
"""The four motion actions, in order."""
UNKNOWN, BLOCKED, FREE = -1, 0, 1
"""What the follower has seen of a world move in the current cell."""
_WORLD_MOVES = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))
"""The unit vector of each world move (heading bin): east, north, west, south."""
SPIN = 2 * np.pi
"""Radians a tank turns on the spot, far from its target and not detouring, before its spin counts as a hit."""
SPIN_STILL = 0.02
"""Metres a tank may move in a period and still count as turning on the spot."""
LOST = -2
"""The follower's answer for a robot whose obstacle is lost: not following any more."""
FORGET = 30
"""Periods (3 s) after which a way seen blocked, and not seen since, counts as not seen (probed again).
Longer than the quarter turns a probe takes (about 8 periods each), so a follower does not forget a
way while it turns to look at the others."""
LOST_TURNS = 3
"""Turns toward the obstacle's side in a row into free space (three quarters of a circle touching
nothing) after which the obstacle is lost."""


class TankDetour(Piece):
    """Per-robot boundary following for gated tanks with 4 heading bins (``PlannerOptions.detour``).

    Args:
        hold: the hold piece (decide once per node); the follower asks at every node.
        latent: s and s* of the controller (goal states, cell embeddings).
        scores: eq. 5 scores of every code, ungated: (decision, nodes) -> (K, n_codes) (kept on the decision for the planner).
        codes: (nodes, env actions) -> CML codes (the heading-conditioned coding).
        predicted: code -> W_v column (dim,), the CML's predicted change of that code.
        n_headings: heading bins of the discretiser; must be 4.
        min_distance: no detour starts within this distance (m) of the target.
        max_periods: periods after which a detour is abandoned (and the next takes the other side).
        min_leg: metres driven along a move before the follower turns toward the obstacle's side.

    Raises:
        ValueError: not 4 heading bins, max_periods < 1 or negative min_distance.
    """

    def __init__(self, hold: Hold, latent: LatentGoal, scores, codes, predicted, n_headings: int,
                 min_distance: float = 0.5, max_periods: int = 150, min_leg: float = 0.25) -> None:
        if n_headings != 4:
            raise ValueError(f"the tank detour needs 4 heading bins (a heading is a world move), got {n_headings}")
        if max_periods < 1 or min_distance < 0:
            raise ValueError(f"need max_periods >= 1 and min_distance >= 0 m; got {max_periods}, {min_distance}")
        self.hold, self.latent, self.scores, self.codes, self.predicted = hold, latent, scores, codes, predicted
        self.min_distance, self.max_periods = float(min_distance), int(max_periods)
        self.min_leg = float(min_leg)
        w_q = getattr(getattr(latent, "model", None), "W_q", None)
        self._kept_distances = RowMemo() if isinstance(w_q, np.ndarray) and not w_q.flags.writeable else None
        """Each (cell, goal)'s latent distance this episode, where the matrices never change (``cml.edge``)."""
        self.gaps = GapMemory(self.min_leg)
        """Free drives the gate showed between the bins, and the escape through one (``tank_gap``)."""
        self.reset()

    def reset(self) -> None:
        if self._kept_distances is not None:
            self._kept_distances.clear()
        self.move = np.full(0, -1, dtype=np.int64)
        """World move (heading bin) the robot follows along, −1 = not detouring."""
        self.side = np.zeros(0, dtype=np.int64)
        """+1: the obstacle is counter-clockwise of the move (on the left), −1: clockwise, 0: no
        hit yet for this target."""
        self.hit_distance = np.zeros(0)
        """Latent distance of the robot's cell at its closest hit since its target was set."""
        self.periods = np.zeros(0, dtype=np.int64)
        self.leg_start = np.zeros((0, 2))
        """Where the robot was when it last changed its move (m): the leg it drove along the move so far."""
        self.spin = np.zeros(0)
        """Radians turned on the spot (same cell, not driving, not detouring) since the robot last drove."""
        self.pose = np.zeros((0, 3))
        """Each robot's (x, y, theta) in the previous period."""
        self.clear_turns = np.zeros(0, dtype=np.int64)
        """Turns toward the obstacle's side in a row with no way it would have taken seen blocked."""
        self.seen = np.zeros((0, 4), dtype=np.int64)
        """What the gate said of each world move in the robot's current cell."""
        self.seen_age = np.zeros((0, 4), dtype=np.int64)
        """Periods since the gate last said it (a blocked way older than ``FORGET`` is unknown again)."""
        self.cell = np.zeros(0, dtype=np.int64)
        self.driven = np.zeros(0, dtype=bool)
        """The robot drove since its hit (before that, a blocked side gives way to the other)."""
        self.waited = np.zeros(0, dtype=bool)
        """The robot waits behind a vetoed drive within ``min_distance`` of its target (its last decision)."""
        self.target = np.zeros((0, 2))
        self.gaps.reset()

    @property
    def active(self) -> NDArray[np.bool_]:
        """Which robots are detouring."""
        return self.move >= 0

    def start(self, period: Period) -> None:
        n = len(period.nodes)
        self._grow(n)
        targets, pose, cells = period.targets[:, :2], period.states[:, :3], period.where.cells
        gap, step = targets - self.target[:n], pose - self.pose[:n]  # the same elementwise differences, two calls
        drift = np.hypot(gap[:, 0], gap[:, 1]).tolist()
        shift = np.hypot(step[:, 0], step[:, 1]).tolist()
        turn = step[:, 2].tolist()
        move, periods, spin = self.move[:n].tolist(), self.periods[:n].tolist(), self.spin[:n].tolist()
        # row by row in Python: a few robots, some twenty numpy calls fewer than the array form, the same operations
        moved_rows, new_rows, on_rows, pi = [], [], [], np.pi
        for i, (active, cell, last) in enumerate(zip(period.active.tolist(), cells.tolist(), self.cell[:n].tolist())):
            moved = not drift[i] < TARGET_MOVE  # NaN: moved
            if moved:
                moved_rows.append(i)
            if moved or not active:
                move[i] = -1
            new_cell = cell != last
            if new_cell:
                new_rows.append(i)
            on = move[i] >= 0
            if on:
                periods[i] += 1
                on_rows.append(i)
            still = not new_cell and shift[i] < SPIN_STILL and active and not on and not moved
            spin[i] = spin[i] + abs((turn[i] + pi) % (2 * pi) - pi) if still else 0.0
        self.move[:n], self.periods[:n], self.spin[:n] = move, periods, spin
        if moved_rows:  # most periods no target moves
            self.gaps.escaping[moved_rows] = -1  # (rows not grown yet are not escaping)
            self.hit_distance[moved_rows] = np.inf
            self.side[moved_rows] = 0
            self.target[moved_rows] = targets[moved_rows]
        if new_rows:
            self.seen[new_rows] = UNKNOWN
        self.waited[:n] &= period.active
        self.seen_age[:n] += 1
        self.seen[:n][(self.seen[:n] == BLOCKED) & (self.seen_age[:n] >= FORGET)] = UNKNOWN
        self.cell[:n] = cells
        self.pose[:n] = pose
        self.gaps.see(pose, targets, period.action_mask, period.active, new_rows + moved_rows)
        if self.gaps.any_escaping():  # an escape turns to a heading between bins and drives it: it decides every period
            self.hold.due[self.gaps.escaping[:n] >= 0] = True
        if on_rows:  # the follower decides at every node, and again where its held drive became gated
            self.hold.due[on_rows] |= self.hold.scheduled[on_rows]

    def restrict(self, period: Period, decision: Decision,
                 mask: NDArray[np.integer] | None) -> NDArray[np.integer] | None:
        if mask is None:  # no gate: nothing vetoes the CML's choice
            return None
        ids = decision.rows
        out = np.array(mask, dtype=np.int8, copy=True)
        nodes = period.nodes[ids]
        codes = self.codes(nodes[:, None], _MOTIONS[None, :]).tolist()  # (K, 4)
        scores = self.scores(decision, nodes).tolist()
        best = [_first_max([row[c] for c in four]) for row, four in zip(scores, codes)]  # env action, ungated
        # row by row in Python: a few robots, some thirty numpy calls fewer than the array form, the same operations
        move, periods, hit_distance = self.move.tolist(), self.periods.tolist(), self.hit_distance.tolist()
        spin, far_from, seen, seen_age = self.spin.tolist(), period.distances[ids].tolist(), self.seen, self.seen_age
        rows, headings, on, best_free = ids.tolist(), [], [], []
        xy, cells = period.states[:, :2].tolist(), period.where.cells[ids]
        escape = self._escape(rows, period.states[ids, 2].tolist(), out, xy, cells.tolist()) \
            if self.gaps.any_escaping() else [False] * len(rows)
        for k, (i, node, permitted) in enumerate(zip(rows, nodes.tolist(), out.tolist())):
            heading = node % 4
            if escape[k]:  # its action is the escape's; off the bin centre the gate's reading is not the bin's
                headings.append(heading)
                on.append(False)
                best_free.append(False)
                continue
            seen[i, heading] = FREE if permitted[FORWARD] != 0 else BLOCKED
            seen[i, (heading + 2) % 4] = FREE if permitted[BACKWARD] != 0 else BLOCKED
            seen_age[i, heading] = seen_age[i, (heading + 2) % 4] = 0
            headings.append(heading)
            on.append(move[i] >= 0)
            best_free.append(permitted[best[k]] != 0)
        # the cell's latent distance is read by the detouring robots' leave test and by a hit: neither, not computed
        distance = self._cell_distance(cells, decision.goals) if any(on) else None
        cell_distance = None if distance is None else distance.tolist()
        hits, vetoed_moves, spinning, waiting = [], [], [], []
        for k, i in enumerate(rows):
            if escape[k]:
                continue
            if on[k]:
                leave = best_free[k] and cell_distance[k] < hit_distance[i]
                if periods[i] >= self.max_periods:  # timed out: that side led nowhere, the next detour takes the other
                    self.side[i] = -self.side[i]
                    self.hit_distance[i] = np.inf
                    leave = True
                if leave:
                    self.move[i] = -1
                    on[k] = False
            far = far_from[k] > self.min_distance
            vetoed = best[k] < 2 and not best_free[k]  # best is a motion, 0-3: FORWARD or BACKWARD
            if on[k]:
                continue
            if vetoed and far:
                hits.append(k)
                vetoed_moves.append(headings[k] if best[k] == FORWARD else (headings[k] + 2) % 4)
            elif far and spin[i] >= SPIN:  # a hit's spin was zeroed, and it is on: never both
                spinning.append(k)
            elif vetoed:  # within min_distance, a vetoed drive means waiting: turning instead is the spin on the spot
                waiting.append(k)
        positions = period.states[ids, :2] if hits or spinning else None
        if hits:
            if distance is None:
                distance = self._cell_distance(cells, decision.goals)
            self._hit(ids, np.array(hits, dtype=np.int64), np.array(vetoed_moves, dtype=np.int64), distance, cells,
                      decision.goals, positions)
            for k in hits:
                on[k] = True
        if spinning:
            for k in self._hit_spinning(ids, np.array(spinning, dtype=np.int64), cells, decision.goals,
                                        positions).nonzero()[0].tolist():
                on[k] = True
        self.waited[ids] = False
        if waiting:
            out[waiting, :4] = 0
            self.waited[ids[waiting]] = True
        r = [k for k in range(len(rows)) if on[k]]
        if not r:
            return out
        choices = self._follow([rows[k] for k in r], [headings[k] for k in r], [xy[rows[k]] for k in r])
        blocked = []
        for k, choice in zip(r, choices):
            if choice == LOST:  # the obstacle lost: the gate's mask, eq. 5 decides
                continue
            out[k, :4] = 0
            if choice >= 0:
                out[k, choice] = 1
            elif self.gaps.can_escape(rows[k]):  # every way seen blocked, but a drive between the bins was free
                blocked.append(k)
        if blocked:
            for k in blocked:
                self.gaps.begin(rows[k], xy[rows[k]], int(cells[k]))
            self._escape(rows, period.states[ids, 2].tolist(), out, xy, cells.tolist(), blocked)
        return out  # no action left: the controller makes it wait

    def _escape(self, rows: list[int], theta: list[float], out: NDArray[np.int8], xy: list[list[float]],
                cells: list[int], among: list[int] | None = None) -> list[bool]:
        """Narrow ``out`` to the escape's action for the escaping robots (of ``among``, default all);
        returns which rows now escape (``tank_gap``)."""
        escape = [False] * len(rows)
        gaps = self.gaps
        for k in range(len(rows)) if among is None else among:
            i = rows[k]
            if gaps.escaping[i] < 0:
                continue
            action = gaps.step(i, theta[k], out[k].tolist(), xy[i], cells[k])
            if action != DONE:
                out[k, :4] = 0
                out[k, action] = 1
                escape[k] = True
        return escape

    def finish(self, period: Period, rows: NDArray[np.int64]) -> None:
        """Send each escape's action as it is: the hold's alignment would square a drive up to the bin
        centre, back into the fence."""
        if not len(rows) or not self.gaps.any_escaping():
            return
        action = self.gaps.action[rows]
        going = action >= 0
        if going.any():
            period.actions[rows[going]] = action[going]
            self.hold.state.keep(rows[going], action[going])

    def _hit_spinning(self, ids, s, cells, goals, positions) -> NDArray[np.bool_]:
        """Start detours for the spinning rows ``s`` that have seen a way blocked in this cell, as if the CML's
        drive along the blocked way its map likes best had been vetoed; returns which rows (of all) now detour."""
        blocked = self.seen[ids[s]] == BLOCKED  # (S, 4)
        hit = np.zeros(len(ids), dtype=bool)
        if not blocked.any():  # spinning in free space: nothing to go around, the CML's own choice stands
            return hit
        after = np.stack([self._after_drive(cells[s], np.full(len(s), m), goals[s]) for m in range(4)], axis=1)
        keep = blocked.any(axis=1)
        s, vetoed = s[keep], np.argmin(np.where(blocked, after, np.inf), axis=1)[keep]
        self._hit(ids, s, vetoed, self._cell_distance(cells, goals), cells, goals, positions)
        hit[s] = True
        return hit

    def _hit(self, ids, h, vetoed, distance, cells, goals, period_positions) -> None:
        """Start detours for rows ``h`` from their ``vetoed`` world moves: the side, the hit distance."""
        right, left = (vetoed - 1) % 4, (vetoed + 1) % 4
        d_right = self._after_drive(cells[h], right, goals[h])
        d_left = self._after_drive(cells[h], left, goals[h])
        go_right = d_right <= d_left + 0.05
        # the side is chosen once per target (Bug2 keeps its side: alternating sides between hits
        # walks a tank back and forth along a row of parked robots); a timed-out detour flips it
        go_right = np.where(self.side[ids[h]] != 0, self.side[ids[h]] > 0, go_right)
        move = np.where(go_right, right, left)
        self.move[ids[h]] = move
        self.side[ids[h]] = np.where(go_right, 1, -1)  # going right of the vetoed move, it is on the left
        self.hit_distance[ids[h]] = np.minimum(self.hit_distance[ids[h]], distance[h])
        self.periods[ids[h]] = 0
        self.leg_start[ids[h]] = period_positions[h]
        self.spin[ids[h]] = 0.0
        self.clear_turns[ids[h]] = 0
        self.driven[ids[h]] = False

    def _follow(self, ids: list[int], heading: list[int], positions: list[list[float]]) -> list[int]:
        """The one action of each detouring robot: drive along the first way not seen blocked, or turn to it;
        ``LOST`` where the obstacle is lost (the detour ends there and eq. 5 decides).

        Integer logic on a few robots: row by row in Python (the vectorised form made some 50 numpy calls on
        one or two rows, a tenth of a tank's decision)."""
        choices = []
        for i, h, (x, y) in zip(ids, heading, positions):
            move, side, seen, driven = int(self.move[i]), int(self.side[i]), self.seen[i].tolist(), bool(self.driven[i])
            toward, away, reverse = (move + side) % 4, (move - side) % 4, (move + 2) % 4
            dx, dy = _WORLD_MOVES[move]
            along = (x - self.leg_start[i, 0]) * dx + (y - self.leg_start[i, 1]) * dy
            may_turn = (along >= self.min_leg or seen[move] == BLOCKED) and driven
            # before its first drive, the side it took may be blocked too (a wall): then the other side;
            # last, the obstacle's side even before a leg is driven: it is the only way out of a dead end
            options = ((toward, may_turn), (move, True), (reverse, True), (away, True), (toward, True)) if not driven \
                else ((toward, may_turn), (move, True), (away, True), (reverse, True), (toward, True))
            choice = way = -1
            touched = False
            for option, allowed in options:
                if allowed and seen[option] != BLOCKED:
                    if option == h and seen[option] == FREE:
                        choice = FORWARD
                    elif option == (h + 2) % 4 and seen[option] == FREE:
                        choice = BACKWARD
                    else:  # face the way: a quarter turn left (counter-clockwise) or right; half a turn: left
                        choice = RIGHT if option == (h - 1) % 4 else LEFT
                    way = option
                    break
                touched |= allowed  # a way it would have taken is blocked: the obstacle is there
            if choice in (FORWARD, BACKWARD):
                if not driven and way == reverse:  # the other side: the obstacle is on the other hand
                    self.side[i] = -side
                self.driven[i] = True
                if way != move:
                    self.leg_start[i] = (x, y)
                    self.clear_turns[i] = self.clear_turns[i] + 1 if way == toward and not touched else 0
                elif touched:
                    self.clear_turns[i] = 0
                self.move[i] = way
                if self.clear_turns[i] >= LOST_TURNS:  # turned toward the obstacle's side again and again into
                    self.move[i] = -1  # free space: nothing is there any more (it circled a cell corner)
                    choice = LOST
            choices.append(choice)
        return choices

    def _cell_distance(self, cells: NDArray[np.int64], goals: Any) -> NDArray[np.float64]:
        """min over the cell's headings and the goal's members of ‖s* − s‖: the CML's cost-to-go of the cell (a
        (cell, goal) asked before in this episode is not computed again, where the matrices are fixed)."""
        if self._kept_distances is None:
            return self._nearest_distance(cells, goals)
        return self._kept_distances.rows(cells.tolist(), goals,
                                         lambda rows: self._nearest_distance(cells[rows], goals[rows]))

    def _nearest_distance(self, cells: NDArray[np.int64], goals: Any) -> NDArray[np.float64]:
        """:meth:`_cell_distance`, computed."""
        every = self.latent._embeddings(self.latent._cell_nodes(cells))  # (K, H, dim)
        g = goals if goals.ndim == 3 else goals[:, None, :]  # (K, G, dim)
        return as_numpy(nearest_distance(every, g))

    def _after_drive(self, cells: NDArray[np.int64], move: NDArray[np.int64], goals: Any) -> NDArray[np.float64]:
        """Latent distance to the goal after driving forward one cell along ``move`` (eq. 2, the CML's map), from ``cells``."""
        nodes = self.latent._cell_nodes(cells)[np.arange(len(cells)), move]
        s = self.latent._embeddings(nodes) + self.predicted(self.codes(nodes, np.full(len(nodes), FORWARD)))
        g = goals if goals.ndim == 3 else goals[:, None, :]
        return as_numpy(amin(norms(g - s[:, None, :], 2), 1))

    def _grow(self, n: int) -> None:
        self.gaps.grow(n)
        if len(self.move) >= n:
            return
        grow_rows(self, n, {"move": -1, "side": 0, "hit_distance": np.inf, "periods": 0, "leg_start": np.nan,
                            "clear_turns": 0, "spin": 0.0, "pose": np.nan,
                            "seen": UNKNOWN, "seen_age": 0, "cell": -1, "driven": False, "waited": False,
                            "target": np.nan})


def _first_max(values: list[float]) -> int:
    """``np.argmax`` of a few floats: the first largest, or the first NaN (which numpy's argmax takes as largest)."""
    best = 0
    for k, value in enumerate(values):
        if value != value:  # NaN
            return k
        if value > values[best]:
            best = k
    return best
