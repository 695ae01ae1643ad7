"""The tank detour's decision (``restrict``) row by row in Python: the same masks and memory as its array form,
on the shipped tank controller's map at random states, masks and detour memories."""

import numpy as np
import pytest

from nlswarm_mj.app import training
from nlswarm_mj.control.located import Located
from nlswarm_mj.control.piece import Decision, Period
from nlswarm_mj.control.tank_detour import (BACKWARD, BLOCKED, FORWARD, LOST, SPIN, UNKNOWN, TankDetour,
                                            _MOTIONS)


def _array_restrict(self: TankDetour, period: Period, decision: Decision, mask):
    """``TankDetour.restrict`` as it was before the row-by-row form (the reference)."""
    ids = decision.rows
    out = np.array(mask, dtype=np.int8, copy=True)
    nodes = period.nodes[ids]
    heading = nodes % 4
    rows = np.arange(len(ids))
    self.seen[ids, heading] = out[:, FORWARD] != 0
    self.seen[ids, (heading + 2) % 4] = out[:, BACKWARD] != 0
    self.seen_age[ids, heading] = self.seen_age[ids, (heading + 2) % 4] = 0
    codes = self.codes(nodes[:, None], _MOTIONS[None, :])
    scores = self.scores(decision, nodes)
    best = np.argmax(scores[rows[:, None], codes], axis=1)
    cells = period.where.cells[ids]
    on = self.move[ids] >= 0
    best_free = out[rows, best] != 0
    distance = leave = None
    if np.count_nonzero(on):
        distance = self._cell_distance(cells, decision.goals)
        leave = on & best_free & (distance < self.hit_distance[ids])
    else:
        leave = on.copy()
    timed_out = on & (self.periods[ids] >= self.max_periods)
    if np.count_nonzero(timed_out):
        self.side[ids[timed_out]] *= -1
        self.hit_distance[ids[timed_out]] = np.inf
        leave |= timed_out
    if np.count_nonzero(leave):
        self.move[ids[leave]] = -1
        on &= ~leave
    far = period.distances[ids] > self.min_distance
    vetoed = (best < 2) & ~best_free
    hit = ~on & vetoed & far
    if np.count_nonzero(hit):
        if distance is None:
            distance = self._cell_distance(cells, decision.goals)
        h = hit.nonzero()[0]
        self._hit(ids, h, np.where(best[h] == FORWARD, heading[h], (heading[h] + 2) % 4), distance, cells,
                  decision.goals, period.states[ids, :2])
        on |= hit
    spinning = ~on & far & (self.spin[ids] >= SPIN)
    if np.count_nonzero(spinning):
        on |= self._hit_spinning(ids, spinning.nonzero()[0], cells, decision.goals, period.states[ids, :2])
    wait = ~on & vetoed & ~far
    out[wait, :4] = 0
    if not np.count_nonzero(on):
        return out
    r = on.nonzero()[0]
    choice = np.array(self._follow(ids[r].tolist(), heading[r].tolist(), period.states[ids[r], :2].tolist()),
                      dtype=np.int64)
    r, choice = r[choice != LOST], choice[choice != LOST]
    out[r, :4] = 0
    go = choice >= 0
    out[r[go], choice[go]] = 1
    return out


STATE = ("move", "side", "hit_distance", "periods", "leg_start", "spin", "clear_turns", "seen", "seen_age",
         "driven")


@pytest.fixture(scope="module")
def controller():
    return training.load_default("tank", "kinematic").controller


def _memory(piece: TankDetour) -> dict[str, np.ndarray]:
    return {name: getattr(piece, name).copy() for name in STATE}


def test_row_by_row_restrict_equals_the_array_form(controller) -> None:
    piece = next(p for p in controller.pieces if isinstance(p, TankDetour))
    d, rng = controller.discretiser, np.random.default_rng(0)
    seen_rows = {"left": 0, "timed out": 0, "hit": 0, "spin hit": 0, "waited": 0, "followed": 0, "lost": 0}
    for _ in range(150):
        n = int(rng.integers(1, 11))
        states = np.column_stack([rng.uniform(-4, 4, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
        near = rng.random((n, 1)) < 0.25  # some within min_distance of their targets: a vetoed drive waits
        targets = np.where(near, states[:, :2] + rng.uniform(-0.3, 0.3, (n, 2)), rng.uniform(-4, 4, (n, 2)))
        where = Located(d, states, targets, partial_targets=True)
        mask = np.ones((n, 5), dtype=np.int8)
        mask[:, :2] = rng.random((n, 2)) < 0.5  # the gate vetoes forward and backward drives
        mask[:, 2:4] = rng.random((n, 2)) < 0.9  # (never turns; a mask that does tells a drive from a turn)
        rows = np.sort(rng.choice(n, int(rng.integers(1, n + 1)), replace=False))
        period = Period(states, targets, where.nodes, mask, np.ones(n, dtype=bool), np.zeros(n, dtype=bool),
                        np.zeros(n, dtype=np.int64), np.zeros(n, dtype=bool), where)
        piece.reset()
        piece._grow(n)
        goals = controller.latent.goal_states(states[rows], targets[rows], where.take(rows))
        distance = piece._cell_distance(where.cells[rows], goals)
        # a memory as if earlier periods had started detours: some following, some about to time out or leave
        detouring = rng.random(n) < 0.5
        piece.move[:n] = np.where(detouring, rng.integers(0, 4, n), -1)
        piece.side[:n] = np.where(detouring | (rng.random(n) < 0.5), rng.choice([-1, 1], n), 0)
        far_hit = rng.random(len(rows)) < 0.2  # no hit yet for this target
        piece.hit_distance[rows] = np.where(far_hit, np.inf, distance * rng.uniform(0.8, 1.2, len(rows)))
        piece.periods[:n] = rng.integers(piece.max_periods - 20, piece.max_periods + 3, n)
        piece.leg_start[:n] = states[:, :2] + rng.normal(0, 0.2, (n, 2))
        piece.spin[:n] = np.where(rng.random(n) < 0.4, rng.uniform(SPIN, SPIN + 1, n), rng.uniform(0, SPIN, n))
        piece.clear_turns[:n] = rng.integers(0, 3, n)
        piece.seen[:n] = rng.choice([UNKNOWN, BLOCKED, 1], (n, 4), p=[0.5, 0.3, 0.2])
        piece.seen_age[:n] = rng.integers(0, 40, (n, 4))
        piece.driven[:n] = rng.random(n) < 0.5
        before = _memory(piece)
        outs, memories = [], []
        for restrict in (TankDetour.restrict, _array_restrict):
            for name, value in before.items():
                getattr(piece, name)[...] = value
            decision = Decision(rows, goals, controller.latent.latent_states(states[rows], where.take(rows)))
            outs.append(restrict(piece, period, decision, mask[rows]))
            memories.append(_memory(piece))
        new, old = memories
        assert np.array_equal(outs[0], outs[1]) and outs[0].dtype == outs[1].dtype
        for name in STATE:
            assert np.array_equal(new[name], old[name], equal_nan=new[name].dtype.kind == "f"), name
        was_on, now_on = before["move"][rows] >= 0, old["move"][rows] >= 0
        narrowed = (outs[1][:, :4] != mask[rows, :4]).any(axis=1)
        seen_rows["left"] += int((was_on & ~now_on).sum())
        seen_rows["timed out"] += int((was_on & (before["side"][rows] == -old["side"][rows]) & (old["side"][rows] != 0)).sum())
        seen_rows["hit"] += int((~was_on & now_on & (before["spin"][rows] < SPIN)).sum())
        seen_rows["spin hit"] += int((~was_on & now_on & (before["spin"][rows] >= SPIN)).sum())
        seen_rows["waited"] += int((~now_on & narrowed & (where.distances[rows] <= piece.min_distance)).sum())
        seen_rows["followed"] += int((now_on & narrowed).sum())
        seen_rows["lost"] += int((was_on & ~now_on & (old["clear_turns"][rows] >= 3)).sum())
    assert all(count > 0 for count in seen_rows.values()), seen_rows
