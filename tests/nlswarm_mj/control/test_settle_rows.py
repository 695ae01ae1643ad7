"""Settle row by row in Python: the same arrivals and kept distances as its array form, on random periods."""

import numpy as np

from nlswarm_mj.control.settle import Settle


def _array_form(settle: Settle, distances, has_target, arrived):
    """``Settle.arrived`` as it was before the row-by-row form (the reference)."""
    n = len(distances)
    if len(settle.keep) != n:
        settle.keep = np.full(n, np.nan)
    distance = np.where(has_target, distances, np.inf)
    held = distance <= settle.keep
    arrived = has_target & (arrived | (distance <= settle.radius) | held)
    newly = arrived & ~held
    settle.keep[newly] = np.maximum(distance[newly], settle.radius) + settle.margin
    settle.keep[~arrived] = np.nan
    return arrived


def test_row_by_row_settle_equals_the_array_form() -> None:
    rng = np.random.default_rng(0)
    held = 0
    for _ in range(20):
        new, old = Settle(0.4), Settle(0.4)
        n = int(rng.integers(1, 11))
        distance = rng.uniform(0, 1.5, n)
        for _ in range(50):
            distance = np.abs(distance + rng.normal(0, 0.05, n))  # drifting in and out of the radius and margin
            has_target = rng.random(n) < 0.9
            distances = np.where(has_target, distance, np.nan)
            arrived = rng.random(n) < 0.2
            got = new.arrived(distances, has_target, arrived)
            want = _array_form(old, distances, has_target, arrived)
            assert got.dtype == bool and np.array_equal(got, want)
            assert np.array_equal(new.keep, old.keep, equal_nan=True)
            held += int((got & ~arrived & (distance > 0.4)).sum())  # kept arrived beyond the radius
    assert held > 0
