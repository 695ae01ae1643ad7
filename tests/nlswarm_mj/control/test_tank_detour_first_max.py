"""The tank detour's ungated best action, picked in Python from a row's four scores, is numpy's argmax."""

import numpy as np

from nlswarm_mj.control.tank_detour import _first_max


def test_first_max_is_argmax_with_ties_infinities_and_nans() -> None:
    rng = np.random.default_rng(0)
    values = np.array([-np.inf, np.inf, np.nan, 0.0, -0.0, 1.0, 2.0, -1.0], dtype=np.float32)
    for _ in range(5000):
        row = rng.choice(values, 4)
        assert _first_max(row.tolist()) == int(np.argmax(row)), row
    assert _first_max([1.0, 3.0, 3.0, 2.0]) == 1  # the first of equal scores
