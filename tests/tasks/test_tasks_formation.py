"""formation_targets: Commands in arena coordinates, the object agent, sizes, and clear errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tasks import PLACES, PREPOSITIONS, SHAPES, Command, FormationConfig, formation_targets
from tasks.shapes import MIN_POINTS

CONFIG = FormationConfig()
ROOM = CONFIG.arena_size / 2 - CONFIG.margin


def _swarm(n: int, seed: int = 0, spread: float = 1.0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-spread, spread, (n, 2))


def _inside(points: np.ndarray) -> bool:
    return bool(np.all(np.abs(points) <= ROOM + 1e-9))


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("place", PLACES)
def test_at_a_place_every_agent_gets_a_target_inside_the_arena(shape: str, place: str) -> None:
    positions = _swarm(8)
    formation = formation_targets(Command(shape, "at", place), positions)
    assert formation.object_agent is None
    assert not np.isnan(formation.targets).any()
    assert _inside(formation.outline) and _inside(formation.targets)
    assert sorted(formation.assignment) == list(range(8))


@pytest.mark.parametrize("place", [p for p in PLACES if p != "center"])
def test_at_a_corner_or_side_the_outline_touches_those_walls_less_the_margin(place: str) -> None:
    formation = formation_targets(Command("square", "at", place), _swarm(8))
    lo, hi = formation.outline.min(axis=0), formation.outline.max(axis=0)
    wants_x = {"left": lo[0] == pytest.approx(-ROOM), "right": hi[0] == pytest.approx(ROOM)}
    wants_y = {"bottom": lo[1] == pytest.approx(-ROOM), "top": hi[1] == pytest.approx(ROOM)}
    for word, touches in {**wants_x, **wants_y}.items():
        assert touches == (word in place), f"{place}: {word} wall"
    if place in ("top", "bottom"):
        assert formation.centre[0] == pytest.approx(0.0)
    if place in ("left", "right"):
        assert formation.centre[1] == pytest.approx(0.0)


def test_at_center_centres_the_shape_on_the_origin() -> None:
    formation = formation_targets(Command("hexagon", "at", "center"), _swarm(10))
    np.testing.assert_allclose(formation.centre, 0.0)
    np.testing.assert_allclose(formation.points.mean(axis=0), 0.0, atol=1e-9)


@settings(max_examples=60, derandomize=True)
@given(
    shape=st.sampled_from([s for s in SHAPES if s not in ("line", "star")]),
    n=st.integers(7, 12),
    k=st.integers(0, 6),
    x=st.floats(-0.8, 0.8),
    y=st.floats(-0.8, 0.8),
)
def test_around_agent_k_keeps_every_target_at_the_distance(
    shape: str, n: int, k: int, x: float, y: float
) -> None:
    positions = _swarm(n, seed=n)
    positions[k] = (x, y)
    formation = formation_targets(Command(shape, "around", f"agent {k}"), positions)
    assert np.isnan(formation.targets[k]).all() and formation.assignment[k] == -1
    others = np.delete(formation.targets, k, axis=0)
    assert not np.isnan(others).any()
    np.testing.assert_allclose(formation.centre, (x, y))
    assert formation.around_distance >= CONFIG.min_around_distance
    assert np.min(np.linalg.norm(others - (x, y), axis=1)) >= formation.around_distance - 1e-9
    assert _inside(formation.outline)


def test_circle_around_an_agent_is_exactly_at_the_distance() -> None:
    positions = _swarm(10)
    formation = formation_targets(Command("circle", "around", "agent 1"), positions)
    distances = np.linalg.norm(np.delete(formation.targets, 1, axis=0) - positions[1], axis=1)
    np.testing.assert_allclose(distances, CONFIG.around_distance, rtol=1e-12)


def test_a_large_circle_around_an_agent_keeps_the_spacing_instead() -> None:
    positions = _swarm(21, spread=0.5)
    formation = formation_targets(Command("circle", "around", "agent 0"), positions)
    arc = 2 * np.pi * formation.size / 20
    assert arc == pytest.approx(CONFIG.spacing)
    assert formation.size > CONFIG.around_distance


def test_star_around_an_agent_keeps_the_distance() -> None:
    positions = _swarm(11, spread=0.3)
    formation = formation_targets(Command("star", "around", "agent 3"), positions)
    others = np.delete(formation.targets, 3, axis=0)
    assert np.min(np.linalg.norm(others - positions[3], axis=1)) >= CONFIG.around_distance - 1e-9


def test_at_an_agent_is_read_as_around_it() -> None:
    positions = _swarm(8)
    at = formation_targets(Command("square", "at", "agent 3"), positions)
    around = formation_targets(Command("square", "around", "agent 3"), positions)
    np.testing.assert_array_equal(at.targets, around.targets)


def test_line_around_an_agent_is_a_row_with_the_agent_in_its_gap() -> None:
    positions = _swarm(7)
    formation = formation_targets(Command("line", "around", "agent 2"), positions)
    targets = np.delete(formation.targets, 2, axis=0)
    np.testing.assert_allclose(targets[:, 1], positions[2, 1])
    offsets = np.sort(targets[:, 0] - positions[2, 0])
    np.testing.assert_allclose(offsets, [-3.5, -2.5, -1.5, 1.5, 2.5, 3.5])


def test_spacing_between_neighbours_is_the_configured_one() -> None:
    config = FormationConfig(spacing=0.7)
    formation = formation_targets(Command("circle", "at", "center"), _swarm(12), config)
    assert 2 * np.pi * formation.size / 12 == pytest.approx(0.7)
    line = formation_targets(Command("line", "at", "center"), _swarm(6), config)
    np.testing.assert_allclose(np.diff(line.points[:, 0]), 0.7)


@pytest.mark.parametrize(
    "preposition,axis,sign",
    [("left_of", 0, -1), ("right_of", 0, 1), ("above", 1, 1), ("below", 1, -1)],
)
def test_side_of_an_agent_leaves_the_gap_and_gives_that_agent_no_target(
    preposition: str, axis: int, sign: int
) -> None:
    positions = _swarm(9, spread=0.4)
    formation = formation_targets(Command("triangle", preposition, "agent 5"), positions)
    assert np.isnan(formation.targets[5]).all()
    near_edge = (formation.outline[:, axis] * -sign).max() * -sign
    assert sign * (near_edge - positions[5, axis]) == pytest.approx(CONFIG.side_gap)
    assert formation.centre[1 - axis] == pytest.approx(positions[5, 1 - axis])
    assert _inside(formation.outline)


def test_side_of_a_place() -> None:
    left = formation_targets(Command("square", "left_of", "center"), _swarm(8))
    assert left.outline[:, 0].max() == pytest.approx(-CONFIG.side_gap)
    assert left.centre[1] == pytest.approx(0.0)
    below_top = formation_targets(Command("square", "below", "top_left"), _swarm(8))
    assert below_top.outline[:, 1].max() == pytest.approx(CONFIG.arena_size / 2 - CONFIG.side_gap)
    assert below_top.outline[:, 0].min() == pytest.approx(-ROOM)
    assert left.object_agent is None and not np.isnan(left.targets).any()


def test_an_agent_that_does_not_exist_is_refused() -> None:
    with pytest.raises(ValueError, match=r"agent 12 does not exist: agents are numbered 0\.\.9"):
        formation_targets(Command("circle", "around", "agent 12"), _swarm(10))
    with pytest.raises(ValueError, match=r"agent 10 does not exist"):
        formation_targets(Command("circle", "left_of", "agent 10"), _swarm(10))


def test_a_shape_that_does_not_fit_says_how_big_it_is_and_how_much_room_there_is() -> None:
    with pytest.raises(ValueError) as error:
        formation_targets(Command("line", "at", "center"), _swarm(40))
    message = str(error.value)
    assert "a line of 40 agents at center (centre 0.00, 0.00 m) at the smallest spacing 0.60 m" in (
        message
    )
    assert "23.40 m wide" in message and "-11.70..11.70" in message and "9.00 m" in message
    positions = _swarm(10)
    positions[1] = (4.0, 0.0)
    around = r"around agent 1 .* smallest spacing 0.60 m and around distance 0.60 m does not fit"
    with pytest.raises(ValueError, match=around):
        formation_targets(Command("circle", "around", "agent 1"), positions)
    with pytest.raises(ValueError, match="left of left"):
        formation_targets(Command("circle", "left_of", "left"), _swarm(6))


@pytest.mark.parametrize("shape", SHAPES)
def test_too_few_agents_are_refused_with_the_minimum(shape: str) -> None:
    needed = MIN_POINTS[shape]
    formation_targets(Command(shape, "at", "center"), _swarm(needed))
    too_few = f"a {shape} needs at least {needed} formation agents, got {needed - 1}"
    with pytest.raises(ValueError, match=too_few):
        formation_targets(Command(shape, "at", "center"), _swarm(needed - 1))
    with pytest.raises(ValueError, match=f"agent 0 is the object.*at least {needed + 1} agents"):
        formation_targets(Command(shape, "around", "agent 0"), _swarm(needed))


def test_bad_positions_and_config_are_refused() -> None:
    with pytest.raises(ValueError, match=r"N x 2 array .* got shape \(3, 3\)"):
        formation_targets(Command("circle", "at", "center"), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="finite"):
        formation_targets(Command("circle", "at", "center"), np.full((4, 2), np.nan))
    with pytest.raises(ValueError, match="spacing must be a number > 0"):
        FormationConfig(spacing=0.0)
    with pytest.raises(ValueError, match="'greedy'; allowed: optimal, bottleneck, fixed"):
        FormationConfig(assignment="greedy")


def test_fixed_assignment_is_the_papers_order() -> None:
    fixed = FormationConfig(assignment="fixed")
    formation = formation_targets(Command("pentagon", "around", "agent 2"), _swarm(6), fixed)
    np.testing.assert_array_equal(formation.assignment, [0, 1, -1, 2, 3, 4])
    np.testing.assert_allclose(np.delete(formation.targets, 2, axis=0), formation.points)


def test_same_input_same_targets() -> None:
    a = formation_targets(Command("star", "at", "center"), _swarm(10, seed=3))
    b = formation_targets(Command("star", "at", "center"), _swarm(10, seed=3))
    np.testing.assert_array_equal(a.targets, b.targets)


objects = st.one_of(st.sampled_from(PLACES), st.integers(0, 14).map(lambda k: f"agent {k}"))


@settings(max_examples=150, derandomize=True)
@given(
    shape=st.sampled_from(SHAPES),
    preposition=st.sampled_from(PREPOSITIONS),
    obj=objects,
    n=st.integers(1, 14),
    seed=st.integers(0, 2**16),
)
def test_any_command_gives_targets_inside_the_arena_or_a_value_error(
    shape: str, preposition: str, obj: str, n: int, seed: int
) -> None:
    command = Command(shape, preposition, obj)
    positions = np.random.default_rng(seed).uniform(-4.0, 4.0, (n, 2))
    try:
        formation = formation_targets(command, positions)
    except ValueError:
        return
    has_target = formation.assignment >= 0
    assert has_target.sum() == n - (command.agent is not None)
    assert _inside(formation.targets[has_target]) and _inside(formation.outline)
    assert np.isnan(formation.targets[~has_target]).all()
    chosen = formation.points[formation.assignment[has_target]]
    np.testing.assert_allclose(formation.targets[has_target], chosen)


@pytest.mark.parametrize("shape", ["square", "triangle", "pentagon", "hexagon", "diamond", "star"])
def test_polygon_neighbours_are_the_spacing_apart_along_the_outline(shape: str) -> None:
    formation = formation_targets(Command(shape, "at", "center"), _swarm(10))
    perimeter = np.linalg.norm(np.diff(formation.outline, axis=0), axis=1).sum()
    assert perimeter / len(formation.points) == pytest.approx(CONFIG.spacing)
