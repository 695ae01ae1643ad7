"""FormationTracker: targets follow the object agent, assignments stay put for small moves."""

from __future__ import annotations

import numpy as np
import pytest

from tasks import (
    Command,
    FormationConfig,
    FormationTracker,
    assign,
    formation_targets,
    travel_costs,
)


def _swarm(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n, 2))


def test_small_moves_translate_the_targets_and_keep_every_agent_on_its_point() -> None:
    positions = _swarm(10)
    tracker = FormationTracker(Command("pentagon", "around", "agent 1"), positions)
    first = tracker.formation
    rng = np.random.default_rng(1)
    for _ in range(20):
        step = rng.uniform(-0.05, 0.05, 2)
        positions = positions + rng.uniform(-0.05, 0.05, positions.shape)
        positions[1] = first.centre + step
        moved = tracker.update(positions)
        np.testing.assert_array_equal(moved.assignment, first.assignment)
        np.testing.assert_allclose(
            moved.targets - moved.centre, first.targets - first.centre, equal_nan=True
        )
        np.testing.assert_allclose(moved.centre, positions[1])
        assert np.isnan(moved.targets[1]).all()


def test_the_tracker_agrees_with_a_fresh_formation_where_the_object_now_is() -> None:
    positions = _swarm(8)
    tracker = FormationTracker(Command("square", "left_of", "agent 4"), positions)
    positions[4] += (0.3, -0.2)
    moved = tracker.update(positions)
    fresh = formation_targets(Command("square", "left_of", "agent 4"), positions)
    np.testing.assert_allclose(np.sort(moved.points, axis=0), np.sort(fresh.points, axis=0))
    np.testing.assert_allclose(moved.outline, fresh.outline)


def test_a_long_move_reassigns_agents_optimally_from_where_they_are() -> None:
    positions = _swarm(9)
    config = FormationConfig(reassign_distance=1.0)
    tracker = FormationTracker(Command("circle", "around", "agent 0"), positions, config)
    # agents (not the object) mirrored: the old assignment now has each agent cross the circle
    positions[1:] = -positions[1:]
    positions[0] = (1.5, 0.5)
    moved = tracker.update(positions)
    agents = moved.formation_agents
    cost = travel_costs(positions[agents], moved.points)
    best = assign(positions[agents], moved.points, "optimal")
    kept_or_new = cost[np.arange(8), moved.assignment[agents]].sum()
    assert kept_or_new == pytest.approx(cost[np.arange(8), best].sum())


def test_a_formation_at_a_place_does_not_move() -> None:
    positions = _swarm(6)
    tracker = FormationTracker(Command("hexagon", "at", "top"), positions)
    moved = tracker.update(positions + 0.5)
    np.testing.assert_array_equal(moved.targets, tracker.formation.targets)


def test_a_move_where_even_the_smallest_shape_does_not_fit_keeps_the_old_targets() -> None:
    positions = _swarm(10)
    tracker = FormationTracker(Command("circle", "around", "agent 2"), positions)
    before = tracker.formation
    positions[2] = (4.2, 0.0)
    assert tracker.update(positions) is before
    assert tracker.formation is before
    assert tracker.refusal is not None and "does not fit in the arena" in tracker.refusal
    positions[2] = (0.0, 0.0)
    assert tracker.update(positions).scale == 1.0 and tracker.refusal is None
    with pytest.raises(ValueError, match="made for 10 agents, got positions for 9"):
        tracker.update(positions[:9])
