"""Layouts beside an object: standing lines, sliding along the side, a smaller gap, then refusal."""

from __future__ import annotations

import numpy as np
import pytest

from tasks import Command, FormationConfig, formation_targets
from tasks.layouts import Layout, layouts, slid_centre
from tasks.room import room_for

CONFIG = FormationConfig()
ROOM = CONFIG.arena_size / 2 - CONFIG.margin
LINE_LEFT_OF_7 = Command("line", "left_of", "agent 7")

BENCH_STARTS: dict[int, list[tuple[float, float]]] = {
    100: [(3.1488, 0.9076), (-1.9847, -4.2963), (4.4524, 0.9068), (2.7285, 3.8572), (1.7687, -2.9141),
          (4.5259, -2.0234), (1.2152, 0.7617), (0.9392, 0.3313), (4.6603, 0.0183), (2.5476, -0.0549)],
    101: [(4.1692, -1.3214), (2.6772, 0.858), (-1.9333, 3.9736), (3.4717, -1.2771), (4.4479, -2.5895),
          (2.8717, 1.7004), (-0.272, -4.4104), (3.7111, 0.6921), (-1.0311, -1.366), (1.4285, -1.4379)],
    102: [(-3.1961, 0.8079), (3.0441, -1.9058), (1.7381, -0.3395), (3.6788, 0.6098), (4.636, -2.4203),
          (-3.6726, -1.4518), (2.6246, 0.3727), (3.988, 4.647), (3.9691, -3.1743), (0.8467, 2.121)],
    103: [(-1.7608, -2.5914), (-2.9891, 3.3857), (3.3609, -3.7265), (-1.9826, 1.5188), (1.8922, -0.5764),
          (-0.1748, 2.2558), (-0.5737, 4.3228), (-1.7911, -3.649), (-2.3195, -4.1748), (3.9679, 1.3991)],
    104: [(3.1825, 1.8062), (-2.6688, -3.5211), (-1.1743, 2.3866), (2.2108, -0.8188), (1.3624, 3.0475),
          (-4.0769, 0.36), (2.4053, 3.0581), (-2.6403, -0.1511), (-1.2585, -2.2057), (2.8043, 0.5655)],
}  # fmt: skip
"""Start positions of ``nlswarm run "line up left of agent 7" --seed S`` (10 robots, any swarm type):
the bench's seeds, where the horizontal line of 9 was refused in 4 of 5 (all but 101)."""


def _swarm_with(agent: int, at: tuple[float, float], n: int = 10) -> np.ndarray:
    positions = np.stack([np.linspace(-1.0, 1.0, n), np.full(n, -1.0)], axis=1)
    positions[agent] = at
    return positions


def _inside(points: np.ndarray) -> bool:
    return bool(np.all(np.abs(points) <= ROOM + 1e-9))


@pytest.mark.parametrize("seed", sorted(BENCH_STARTS))
def test_the_benchs_line_left_of_agent_7_fits_where_agent_7_started(seed: int) -> None:
    positions = np.array(BENCH_STARTS[seed])
    agent = positions[7]
    formation = formation_targets(LINE_LEFT_OF_7, positions)
    points = formation.points
    assert room_for(LINE_LEFT_OF_7, positions, CONFIG) is None  # agent 7 need not move
    assert _inside(formation.outline) and len(points) == 9
    assert np.ptp(points[:, 0]) == pytest.approx(0.0)  # a column beside agent 7
    assert agent[0] - points[0, 0] >= CONFIG.min_side_gap - 1e-9
    gaps = np.diff(np.sort(points[:, 1]))
    assert gaps.min() >= CONFIG.min_spacing - 1e-9
    assert formation.scale == 1.0  # at the preferred 1 m spacing on every one of these seeds


def test_a_line_beside_stands_across_the_relation_and_a_line_above_lies_along_it() -> None:
    positions = _swarm_with(3, (0.5, 0.2))
    left = formation_targets(Command("line", "left_of", "agent 3"), positions)
    assert np.ptp(left.points[:, 0]) == pytest.approx(0.0)
    assert left.points[0, 0] == pytest.approx(0.5 - CONFIG.side_gap)
    assert left.centre[1] == pytest.approx(0.2) and not left.layout.slid
    right = formation_targets(Command("line", "right_of", "agent 3"), positions)
    assert right.points[0, 0] == pytest.approx(0.5 + CONFIG.side_gap)
    above = formation_targets(Command("line", "above", "agent 3"), positions)
    assert np.ptp(above.points[:, 1]) == pytest.approx(0.0)
    assert above.points[0, 1] == pytest.approx(0.2 + CONFIG.side_gap)
    assert above.centre[0] == pytest.approx(0.5) and not above.layout.vertical


def test_near_a_wall_the_shape_slides_along_the_side_at_its_preferred_spacing() -> None:
    positions = _swarm_with(3, (2.0, 4.0))
    formation = formation_targets(Command("line", "left_of", "agent 3"), positions)
    assert formation.layout.slid and formation.scale == 1.0
    assert formation.outline[:, 1].max() == pytest.approx(ROOM)  # slid down just far enough
    assert formation.points[0, 0] == pytest.approx(2.0 - CONFIG.side_gap)
    square = formation_targets(Command("square", "below", "agent 3"), _swarm_with(3, (4.2, 2.0)))
    assert square.layout.slid and square.scale == 1.0
    assert square.outline[:, 0].max() == pytest.approx(ROOM)
    assert square.outline[:, 1].max() == pytest.approx(2.0 - CONFIG.side_gap)


def test_where_the_gap_does_not_fit_the_shape_moves_toward_the_object_down_to_the_minimum_gap() -> None:
    positions = _swarm_with(3, (-3.8, 0.0))
    formation = formation_targets(Command("line", "left_of", "agent 3"), positions)
    assert formation.layout == Layout(vertical=True, slid=True, side_gap=CONFIG.min_side_gap)
    assert formation.points[0, 0] == pytest.approx(-3.8 - CONFIG.min_side_gap)
    assert _inside(formation.outline)


def test_the_preferred_spacing_slid_wins_over_a_shrunk_shape_in_place() -> None:
    # in place, the column beside (4.4, 1.7) would shrink to 0.69 m; slid it keeps 1 m
    formation = formation_targets(LINE_LEFT_OF_7, _swarm_with(7, (4.39, 1.72)))
    assert formation.scale == 1.0 and formation.layout.slid


def test_where_no_layout_fits_it_is_refused_saying_what_was_tried_and_the_agent_is_sent_to_room() -> None:
    positions = _swarm_with(3, (-4.3, 0.0))
    command = Command("line", "left_of", "agent 3")
    with pytest.raises(ValueError, match=r"line of 9 agents left of agent 3 .*nor slid along the side, "
                                         r"gap 1.00 m; slid along the side, gap 0.60 m\) does not fit"):
        formation_targets(command, positions)
    point = room_for(command, positions, CONFIG)
    assert point is not None and point[0] > -4.3
    moved = positions.copy()
    moved[3] = point
    assert _inside(formation_targets(command, moved).outline)


def test_shapes_around_or_at_have_one_layout_and_the_minimum_gap_is_tried_only_below_the_gap() -> None:
    assert layouts(Command("circle", "around", "agent 1"), CONFIG) == (Layout(),)
    assert layouts(Command("star", "at", "center"), CONFIG) == (Layout(),)
    beside = layouts(Command("triangle", "below", "agent 2"), CONFIG)
    assert [(lay.slid, lay.side_gap) for lay in beside] == [(False, 1.0), (True, 1.0), (True, 0.6)]
    assert not any(lay.vertical for lay in beside)
    tight = FormationConfig(side_gap=0.5, min_side_gap=0.6)
    assert [lay.side_gap for lay in layouts(Command("line", "above", "agent 2"), tight)] == [0.5, 0.5]


def test_slid_centre_moves_only_across_the_relation_and_only_as_far_as_needed() -> None:
    bounds = (-1.0, 1.0, -2.0, 2.0)
    assert slid_centre(np.array([3.0, 3.0]), "left_of", bounds, 10.0, 0.5) == pytest.approx([3.0, 2.5])
    assert slid_centre(np.array([3.0, 3.0]), "above", bounds, 10.0, 0.5) == pytest.approx([3.0, 3.0])
    assert slid_centre(np.array([4.0, 0.0]), "below", bounds, 10.0, 0.5) == pytest.approx([3.5, 0.0])
    assert slid_centre(np.array([-1.0, 0.5]), "left_of", bounds, 10.0, 0.5) == pytest.approx([-1.0, 0.5])
