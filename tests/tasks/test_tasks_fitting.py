"""Fitting: a formation too big at its preferred lengths shrinks to the largest that fits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tasks import Command, FormationConfig, FormationTracker, formation_targets
from tasks.fitting import largest_fitting_scale, shrunk_lengths, smallest_scale

CONFIG = FormationConfig()
ROOM = CONFIG.arena_size / 2 - CONFIG.margin


def _swarm(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n, 2))


def _arc_positions(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Arc length along ``polyline`` at each point, which must lie on it."""
    start, end = polyline[:-1], polyline[1:]
    lengths = np.linalg.norm(end - start, axis=1)
    walked = np.concatenate([[0.0], np.cumsum(lengths)])
    arcs = []
    for point in points:
        t = np.clip(np.einsum("ij,ij->i", point - start, end - start) / lengths**2, 0.0, 1.0)
        gaps = np.linalg.norm(start + t[:, None] * (end - start) - point, axis=1)
        edge = int(np.argmin(gaps))
        assert gaps[edge] < 1e-9, "a formation point is off its outline"
        arcs.append(walked[edge] + t[edge] * lengths[edge])
    return np.array(arcs)


def _neighbour_spacings(formation) -> np.ndarray:
    """Distances between neighbouring points along the outline (m), the line-around gap left out."""
    shape = formation.command.shape
    if shape == "line":
        gaps = np.diff(np.sort(formation.points[:, 0]))
        if formation.command.agent is not None:
            middle = int(np.argmax(gaps))
            assert gaps[middle] == pytest.approx(2 * formation.around_distance)
            gaps = np.delete(gaps, middle)
        return gaps
    if shape == "circle":
        offsets = formation.points - formation.centre
        np.testing.assert_allclose(np.linalg.norm(offsets, axis=1), formation.size)
        arcs = np.sort(np.arctan2(offsets[:, 1], offsets[:, 0]) * formation.size)
        perimeter = 2 * np.pi * formation.size
    else:
        arcs = np.sort(_arc_positions(formation.points, formation.outline))
        perimeter = np.linalg.norm(np.diff(formation.outline, axis=0), axis=1).sum()
    return np.diff(np.concatenate([arcs, [arcs[0] + perimeter]]))


def _positions_with(agent: int, xy: tuple[float, float]) -> np.ndarray:
    positions = _swarm(10)
    positions[agent] = xy
    return positions


USER_COMMANDS = {
    "line at the top": (Command("line", "at", "top"), _swarm(10)),
    "line around agent 3": (Command("line", "around", "agent 3"), _positions_with(3, (0.5, -1.0))),
    "star around agent 1 at (3, 2)": (
        Command("star", "around", "agent 1"),
        _positions_with(1, (3, 2)),
    ),
    "circle around agent 1 at (3.5, 3.5)": (
        Command("circle", "around", "agent 1"),
        _positions_with(1, (3.5, 3.5)),
    ),
}


@pytest.mark.parametrize("name", USER_COMMANDS)
def test_ten_agent_commands_fit_inside_the_arena_evenly_spaced(name: str) -> None:
    command, positions = USER_COMMANDS[name]
    formation = formation_targets(command, positions)
    has_target = formation.assignment >= 0
    assert has_target.sum() == 10 - (command.agent is not None)
    assert np.all(np.abs(formation.outline) <= ROOM + 1e-9)
    assert np.all(np.abs(formation.targets[has_target]) <= ROOM + 1e-9)
    assert formation.spacing >= CONFIG.min_spacing
    spacings = _neighbour_spacings(formation)
    assert spacings.min() >= CONFIG.min_spacing - 1e-9
    assert spacings.max() <= 1.02 * spacings.min()
    if command.agent is not None:
        np.testing.assert_array_equal(formation.centre, positions[command.agent])
        assert formation.around_distance >= CONFIG.min_around_distance
    if formation.scale < 1.0:
        reach = np.abs(formation.outline).max()
        assert reach == pytest.approx(ROOM, abs=1e-6), "a shrunk formation touches the room"


def test_star_near_a_wall_shrinks_to_the_largest_that_fits() -> None:
    command, positions = USER_COMMANDS["star around agent 1 at (3, 2)"]
    formation = formation_targets(command, positions)
    # the star's right tips reach size * cos 18°; agent 1 is 1.5 m from the room's right edge
    assert formation.size == pytest.approx(1.5 / math.cos(math.radians(18)), rel=1e-8)
    assert formation.scale < 1.0 and formation.spacing == pytest.approx(CONFIG.min_spacing)
    others = np.delete(formation.targets, 1, axis=0)
    assert np.linalg.norm(others - (3, 2), axis=1).min() >= formation.around_distance - 1e-9


def test_circle_near_a_corner_shrinks_to_the_largest_that_fits() -> None:
    command, positions = USER_COMMANDS["circle around agent 1 at (3.5, 3.5)"]
    formation = formation_targets(command, positions)
    assert formation.size == pytest.approx(1.0, rel=1e-8)
    distances = np.linalg.norm(np.delete(formation.targets, 1, axis=0) - (3.5, 3.5), axis=1)
    np.testing.assert_allclose(distances, 1.0, rtol=1e-8)


def test_line_around_an_agent_shrinks_both_lengths_by_one_scale() -> None:
    command, positions = USER_COMMANDS["line around agent 3"]
    formation = formation_targets(command, positions)
    # five agents right of agent 3: the around distance and four spacings reach the room's edge
    scale = (ROOM - 0.5) / (1.5 + 4 * 1.0)
    assert formation.scale == pytest.approx(scale, rel=1e-8)
    assert formation.spacing == pytest.approx(scale * CONFIG.spacing, rel=1e-8)
    assert formation.around_distance == pytest.approx(scale * CONFIG.around_distance, rel=1e-8)
    np.testing.assert_allclose(formation.points[:, 1], -1.0)


def test_a_formation_that_fits_at_its_preferred_lengths_is_not_shrunk() -> None:
    formation = formation_targets(Command("line", "at", "top"), _swarm(10))
    assert formation.scale == 1.0 and formation.spacing == CONFIG.spacing
    np.testing.assert_allclose(np.diff(formation.points[:, 0]), CONFIG.spacing)
    np.testing.assert_allclose(formation.points[:, 1], ROOM)


def test_a_circle_centred_one_metre_from_two_walls_is_refused_not_moved() -> None:
    # nine agents 0.6 m apart need a 0.86 m radius; 0.5 m is all the margin leaves around (4, 4)
    with pytest.raises(ValueError) as error:
        formation_targets(Command("circle", "around", "agent 1"), _positions_with(1, (4, 4)))
    message = str(error.value)
    assert "around agent 1 (centre 4.00, 4.00 m) at the smallest spacing 0.60 m" in message
    assert "1.72 m wide" in message and "x 3.14..4.86 m" in message and "-4.50..4.50 m" in message


def test_a_preferred_spacing_below_the_minimum_is_never_shrunk() -> None:
    config = FormationConfig(spacing=0.5)
    fits = formation_targets(Command("line", "at", "center"), np.zeros((19, 2)), config)
    assert fits.scale == 1.0 and fits.spacing == 0.5
    with pytest.raises(ValueError, match="line of 20 agents .* smallest spacing 0.50 m"):
        formation_targets(Command("line", "at", "center"), np.zeros((20, 2)), config)


def test_the_scale_schedule_clamps_each_length_at_its_minimum() -> None:
    assert shrunk_lengths(CONFIG, 1.0) == (CONFIG.spacing, CONFIG.around_distance)
    assert shrunk_lengths(CONFIG, 0.8) == pytest.approx((0.8, 1.2))
    assert shrunk_lengths(CONFIG, 0.5) == pytest.approx((0.6, 0.75))
    assert smallest_scale(CONFIG) == pytest.approx(0.4)
    assert shrunk_lengths(CONFIG, smallest_scale(CONFIG)) == pytest.approx((0.6, 0.6))
    assert largest_fitting_scale(lambda scale: scale <= 0.7, 0.4) == pytest.approx(0.7, abs=1e-8)
    assert largest_fitting_scale(lambda scale: scale <= 0.3, 0.4) is None
    with pytest.raises(ValueError, match="min_spacing must be a number > 0"):
        FormationConfig(min_spacing=0.0)


def test_tracking_an_object_walking_to_a_wall_shrinks_and_keeps_assignments() -> None:
    positions = _swarm(10)
    positions[2] = (0.0, 0.0)
    config = FormationConfig(reassign_distance=math.inf)
    tracker = FormationTracker(Command("circle", "around", "agent 2"), positions, config)
    first = tracker.formation
    smallest_radius = 9 * CONFIG.min_spacing / (2 * math.pi)
    sizes = []
    for x in np.arange(0.0, 4.45, 0.05):
        positions[2] = (x, 0.0)
        moved = tracker.update(positions)
        np.testing.assert_array_equal(moved.assignment, first.assignment)
        assert np.all(np.abs(moved.outline) <= ROOM + 1e-9)
        if x <= ROOM - smallest_radius:
            assert tracker.refusal is None
            assert moved.size == pytest.approx(min(CONFIG.around_distance, ROOM - x), rel=1e-8)
            np.testing.assert_allclose(moved.centre, (x, 0.0))
        else:
            assert "does not fit" in tracker.refusal and moved.centre[0] < x
        sizes.append(moved.size)
    assert np.all(np.diff(sizes) <= 1e-12) and sizes[-1] < CONFIG.around_distance
    positions[2] = (0.0, 0.0)
    assert tracker.update(positions).size == pytest.approx(CONFIG.around_distance)
