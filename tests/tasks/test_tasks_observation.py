"""target_observation: (x, y) from the target, every other component masked to its current value."""

from __future__ import annotations

import numpy as np
import pytest

from tasks import target_observation

TANK = ("x", "y", "theta", "v", "omega")
BICYCLE = ("x", "y", "theta", "steer", "v", "omega")


def test_only_x_and_y_change() -> None:
    current = np.array([1.0, 2.0, 0.3, 0.5, -0.1])
    target = target_observation(current, [3.0, -4.0], TANK)
    np.testing.assert_array_equal(target, [3.0, -4.0, 0.3, 0.5, -0.1])
    np.testing.assert_array_equal(current, [1.0, 2.0, 0.3, 0.5, -0.1])  # the input is not changed


def test_x_and_y_are_found_by_name_not_position() -> None:
    layout = ("theta", "y", "x")
    result = target_observation([0.2, 1.0, 2.0], [5.0, 6.0], layout)
    np.testing.assert_array_equal(result, [0.2, 6.0, 5.0])


def test_a_batch_with_the_object_agents_nan_target_keeps_its_current_observation() -> None:
    current = np.arange(12, dtype=float).reshape(2, 6)
    targets = np.array([[9.0, 9.5], [np.nan, np.nan]])
    result = target_observation(current, targets, BICYCLE)
    np.testing.assert_array_equal(result[0], [9.0, 9.5, 2, 3, 4, 5])
    np.testing.assert_array_equal(result[1], current[1])


def test_bad_layouts_and_shapes_are_refused() -> None:
    with pytest.raises(ValueError, match="has no y component"):
        target_observation([0.0, 0.0], [1.0, 1.0], ("x", "vx"))
    with pytest.raises(ValueError, match="last axis must have the 4 components"):
        target_observation([0.0, 0.0, 0.0], [1.0, 1.0], ("x", "y", "vx", "vy"))
    with pytest.raises(ValueError, match=r"target_xy has shape \(3,\)"):
        target_observation([0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0], ("x", "y", "vx", "vy"))
