"""The tank detour's period start row by row in Python: the same state and hold requests as its array form."""

import numpy as np

from nlswarm_mj.control.discretise import Discretiser
from nlswarm_mj.control.hold import Hold
from nlswarm_mj.control.located import Located
from nlswarm_mj.control.node_hold import TARGET_MOVE
from nlswarm_mj.control.piece import Period
from nlswarm_mj.control.tank_detour import BLOCKED, FORGET, SPIN_STILL, UNKNOWN, TankDetour


def _array_start(self: TankDetour, period: Period) -> None:
    """``TankDetour.start`` as it was before the row-by-row form (the reference)."""
    n = len(period.nodes)
    self._grow(n)
    moved = ~(np.hypot(*(period.targets[:, :2] - self.target[:n]).T) < TARGET_MOVE)
    self.move[:n][moved | ~period.active] = -1
    if np.count_nonzero(moved):
        self.hit_distance[:n][moved] = np.inf
        self.side[:n][moved] = 0
        self.target[:n][moved] = period.targets[moved, :2]
    cells = period.where.cells
    new_cell = cells != self.cell[:n]
    self.seen[:n][new_cell] = UNKNOWN
    self.seen_age[:n] += 1
    self.seen[:n][(self.seen[:n] == BLOCKED) & (self.seen_age[:n] >= FORGET)] = UNKNOWN
    self.cell[:n] = cells
    on = self.move[:n] >= 0
    self.periods[:n][on] += 1
    pose = period.states[:, :3]
    turned = np.abs((pose[:, 2] - self.pose[:n, 2] + np.pi) % (2 * np.pi) - np.pi)
    still = ~new_cell & (np.hypot(*(pose[:, :2] - self.pose[:n, :2]).T) < SPIN_STILL) & period.active & ~on & ~moved
    self.spin[:n] = np.where(still, self.spin[:n] + turned, 0.0)
    self.pose[:n] = pose
    self.hold.due |= on & self.hold.scheduled


STATE = ("move", "side", "hit_distance", "periods", "spin", "pose", "seen", "seen_age", "cell", "target")


def test_row_by_row_start_equals_the_array_form() -> None:
    d = Discretiser("tank", 10.0, 0.5, n_headings=4)
    rng = np.random.default_rng(0)
    spun = asked = forgot = 0
    for _ in range(12):
        n = int(rng.integers(1, 11))
        pieces = [TankDetour(Hold(d, align=True), None, None, None, None, 4) for _ in range(2)]
        pose = np.column_stack([rng.uniform(-4, 4, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
        target = rng.uniform(-4, 4, (n, 2))
        for _ in range(60):
            pose[:, :2] += np.where(rng.random((n, 1)) < 0.5, rng.normal(0, 0.005, (n, 2)), rng.normal(0, 0.15, (n, 2)))
            pose[:, 2] += rng.choice([-0.2, 0.2, 0.0], n)
            target += np.where(rng.random((n, 1)) < 0.1, rng.uniform(-1, 1, (n, 2)), rng.normal(0, 0.02, (n, 2)))
            targets = np.where(rng.random((n, 1)) < 0.05, np.nan, target)
            has_target = np.isfinite(targets).all(axis=1)
            arrived = has_target & (rng.random(n) < 0.2)
            detouring, way = rng.random(n) < 0.4, rng.integers(0, 4, n)  # as if restrict had started detours
            scheduled, due = rng.random(n) < 0.5, rng.random(n) < 0.3
            seen = np.where(rng.random((n, 4)) < 0.3, BLOCKED, UNKNOWN)
            age = rng.integers(FORGET - 3, FORGET + 3, (n, 4))
            for piece, start in zip(pieces, (TankDetour.start, _array_start)):
                piece._grow(n)
                piece.move[:n] = np.where(detouring, way, piece.move[:n])
                piece.seen[:n], piece.seen_age[:n] = seen, age  # as if restrict had seen ways blocked
                piece.hold.scheduled, piece.hold.due = scheduled.copy(), due.copy()
                where = Located(d, pose.copy(), targets, partial_targets=True)
                period = Period(pose.copy(), targets, where.nodes, None, has_target, arrived.copy(),
                                np.zeros(n, dtype=np.int64), np.zeros(n, dtype=bool), where)
                start(piece, period)
            new, old = pieces
            for name in STATE:
                a, b = getattr(new, name), getattr(old, name)
                assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name
            assert np.array_equal(new.hold.due, old.hold.due)
            forgot += int(((seen == BLOCKED) & (old.seen[:n] == UNKNOWN)).sum())
            spun += int((old.spin > 0).sum())
            asked += int((old.hold.due & ~due).sum())
    assert spun > 0 and asked > 0 and forgot > 0
