"""Shapes: points on the outline, evenly spaced by arc length, in the documented orientation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tasks.command import SHAPES
from tasks.shapes import (
    MIN_POINTS,
    STAR_INNER_RATIO,
    outline,
    shape_points,
    size_around,
    size_for_spacing,
    unit_inradius,
    unit_perimeter,
)

CLOSED_POLYGONS = ("square", "triangle", "pentagon", "hexagon", "diamond", "star")


def _segment_projection(point: np.ndarray, polyline: np.ndarray) -> tuple[float, float]:
    """(distance to the polyline, arc length at the nearest point), computed independently."""
    best = (math.inf, 0.0)
    walked = 0.0
    for a, b in zip(polyline[:-1], polyline[1:]):
        edge = b - a
        length = float(np.hypot(*edge))
        t = min(max(float(np.dot(point - a, edge)) / length**2, 0.0), 1.0)
        distance = float(np.hypot(*(a + t * edge - point)))
        if distance < best[0]:
            best = (distance, walked + t * length)
        walked += length
    return best


@pytest.mark.parametrize("shape", CLOSED_POLYGONS)
@pytest.mark.parametrize("n", [5, 7, 9, 10, 16])
def test_polygon_points_lie_on_the_outline_evenly_spaced_along_it(shape: str, n: int) -> None:
    size = 2.3
    polyline = outline(shape, size)
    perimeter = float(np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum())
    projections = [_segment_projection(p, polyline) for p in shape_points(shape, n, size)]
    assert max(d for d, _ in projections) < 1e-9
    arcs = np.array([s for _, s in projections])
    gaps = np.diff(np.concatenate([arcs, [arcs[0] + perimeter]]))
    np.testing.assert_allclose(gaps, perimeter / n, rtol=0.02)


@pytest.mark.parametrize("n", [3, 9, 20])
def test_circle_points_are_on_the_circle_at_equal_angles_from_the_top(n: int) -> None:
    points = shape_points("circle", n, 1.7)
    np.testing.assert_allclose(np.hypot(points[:, 0], points[:, 1]), 1.7, atol=1e-12)
    np.testing.assert_allclose(points[0], [0.0, 1.7], atol=1e-12)
    chords = np.linalg.norm(points - np.roll(points, -1, axis=0), axis=1)
    np.testing.assert_allclose(chords, chords[0], rtol=1e-9)
    angles = np.unwrap(np.arctan2(points[:, 1], points[:, 0]))
    assert np.all(np.diff(angles) > 0), "counter-clockwise"


def test_line_is_horizontal_left_to_right_with_both_endpoints() -> None:
    points = shape_points("line", 5, 2.0)
    np.testing.assert_allclose(points[:, 1], 0.0)
    np.testing.assert_allclose(points[:, 0], [-2.0, -1.0, 0.0, 1.0, 2.0])


def test_orientations_are_the_documented_ones() -> None:
    triangle = outline("triangle", 1.0)[:-1]
    np.testing.assert_allclose(triangle[np.argmax(triangle[:, 1])], [0.0, 1.0], atol=1e-12)
    low = np.sort(triangle[:, 1])
    assert low[0] == pytest.approx(low[1]), "flat bottom"
    square = outline("square", 1.0)[:-1]
    np.testing.assert_allclose(np.abs(square), 1 / math.sqrt(2), atol=1e-12)  # axis-aligned sides
    diamond = outline("diamond", 1.0)[:-1]
    np.testing.assert_allclose(diamond, [[0, 1], [-1, 0], [0, -1], [1, 0]], atol=1e-12)
    for shape in ("pentagon", "hexagon", "star"):
        first = shape_points(shape, MIN_POINTS[shape], 1.0)[0]
        np.testing.assert_allclose(first, [0.0, 1.0], atol=1e-12)


def test_star_is_ten_vertices_alternating_outer_and_inner_radius() -> None:
    star = outline("star", 2.0)[:-1]
    radii = np.hypot(star[:, 0], star[:, 1])
    assert len(star) == 10
    np.testing.assert_allclose(radii[0::2], 2.0)
    np.testing.assert_allclose(radii[1::2], 2.0 * STAR_INNER_RATIO)
    pentagram = math.cos(math.radians(72)) / math.cos(math.radians(36))
    assert STAR_INNER_RATIO == pytest.approx(pentagram)
    # the pentagram: tip, inner vertex, inner vertex... of neighbouring edges are collinear
    a, b, c = star[0], star[1], star[3]
    assert abs((b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0]) < 1e-9
    np.testing.assert_allclose(shape_points("star", 5, 2.0), star[0::2], atol=1e-12)


@pytest.mark.parametrize(
    "shape,corners", [("triangle", 3), ("square", 4), ("pentagon", 5), ("hexagon", 6)]
)
def test_inradius_of_regular_polygons(shape: str, corners: int) -> None:
    assert unit_inradius(shape) == pytest.approx(math.cos(math.pi / corners))


def test_star_inradius_is_its_inner_radius_and_circle_perimeter_is_two_pi() -> None:
    assert unit_inradius("star") == pytest.approx(STAR_INNER_RATIO)
    assert unit_perimeter("circle") == pytest.approx(2 * math.pi)
    assert unit_perimeter("square") == pytest.approx(4 * math.sqrt(2))


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("n", [5, 12])
def test_size_for_spacing_gives_the_spacing_between_neighbours(shape: str, n: int) -> None:
    size = size_for_spacing(shape, n, 0.8)
    gaps = n if shape != "line" else n - 1
    assert unit_perimeter(shape) * size / gaps == pytest.approx(0.8)


@pytest.mark.parametrize("shape", [s for s in SHAPES if s != "line"])
def test_size_around_keeps_the_distance_and_the_spacing(shape: str) -> None:
    for n, spacing, distance in [(9, 1.0, 1.5), (30, 1.0, 1.5), (5, 0.3, 2.0)]:
        size = size_around(shape, n, spacing, distance)
        assert unit_inradius(shape) * size >= distance - 1e-12
        assert unit_perimeter(shape) * size / n >= spacing - 1e-12
    assert size_around("circle", 9, 1.0, 1.5) == pytest.approx(1.5)


def test_bad_arguments_are_refused_with_what_is_allowed() -> None:
    with pytest.raises(ValueError, match="unknown shape 'blob'; allowed: circle"):
        shape_points("blob", 3, 1.0)
    with pytest.raises(ValueError, match="a line needs at least 2 points, got 1"):
        shape_points("line", 1, 1.0)
    with pytest.raises(ValueError, match="size must be > 0 m, got -1"):
        shape_points("square", 4, -1.0)
    with pytest.raises(ValueError, match="a line has no inside"):
        size_around("line", 4, 1.0, 1.0)
