"""The shapes of the command schema (docs/architecture.md) as outlines, and N points evenly spaced by arc length along them.

Every shape is centred on the origin and has one size parameter, ``size`` (m): the
circumradius (centre to the farthest point) of the closed shapes, the half-length of the line.
Orientation, so a formation looks the way a reader expects:

- circle: points start at the top (+y) and go counter-clockwise.
- triangle, pentagon, hexagon: regular, one vertex straight up (so triangle and pentagon
  stand on a flat bottom); points start at that top vertex and go counter-clockwise.
- square: sides parallel to the axes (flat bottom); points start at the top-right corner.
- diamond: the square turned by 45°, one vertex up; points start at the top vertex.
- star: the five-pointed star as a 10-vertex outline, one tip up, inner/outer radius ratio
  :data:`STAR_INNER_RATIO` (the pentagram's, so each pair of edges is collinear); points start at
  the top tip. With 5 points they sit on the five tips, with 10 on every vertex.
- line: an open horizontal segment; points go left to right, both endpoints included.

A closed outline with N points has its points ``perimeter / N`` apart along the outline and its
first point on a vertex, so the corners are occupied exactly when N is a multiple of the corner
count.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from numpy.typing import NDArray

from tasks.command import SHAPES

STAR_INNER_RATIO: float = (3.0 - math.sqrt(5.0)) / 2.0
"""Inner over outer radius of the star, cos 72° / cos 36° ≈ 0.382 (the regular pentagram)."""

MIN_POINTS: dict[str, int] = {
    "circle": 3,
    "square": 4,
    "triangle": 3,
    "line": 2,
    "pentagon": 5,
    "hexagon": 6,
    "diamond": 4,
    "star": 5,
}
"""Fewest formation points that still show each shape: one per corner for the polygons, the
five tips for the star, two ends for the line, and three for the circle (the fewest that
surround an object)."""

CIRCLE_OUTLINE_POINTS = 128
"""Vertices of the polyline that draws a circle (a multiple of 4, so its extremes are exact)."""


def _check_shape(shape: str) -> None:
    if shape not in SHAPES:
        raise ValueError(f"unknown shape {shape!r}; allowed: {', '.join(SHAPES)}")


def _regular_polygon(corners: int, first_angle: float) -> NDArray[np.float64]:
    angles = first_angle + 2.0 * np.pi * np.arange(corners) / corners
    return np.stack([np.cos(angles), np.sin(angles)], axis=1)


def unit_vertices(shape: str) -> NDArray[np.float64]:
    """Vertices of ``shape`` at size 1, counter-clockwise from its first point.

    The circle is given as its drawing polyline (:data:`CIRCLE_OUTLINE_POINTS` vertices); the
    line as its two endpoints.

    Raises:
        ValueError: an unknown shape.
    """
    _check_shape(shape)
    up = np.pi / 2.0
    if shape == "circle":
        return _regular_polygon(CIRCLE_OUTLINE_POINTS, up)
    if shape == "line":
        return np.array([[-1.0, 0.0], [1.0, 0.0]])
    if shape == "star":
        radii = np.where(np.arange(10) % 2 == 0, 1.0, STAR_INNER_RATIO)
        return _regular_polygon(10, up) * radii[:, None]
    corners = {"triangle": 3, "square": 4, "diamond": 4, "pentagon": 5, "hexagon": 6}[shape]
    first = np.pi / 4.0 if shape == "square" else up
    return _regular_polygon(corners, first)


def is_closed(shape: str) -> bool:
    """Whether the outline is a closed loop (every shape but the line)."""
    _check_shape(shape)
    return shape != "line"


def outline(shape: str, size: float) -> NDArray[np.float64]:
    """The outline as a polyline for plotting (m), closed shapes ending on their first vertex."""
    vertices = unit_vertices(shape) * size
    return np.vstack([vertices, vertices[:1]]) if is_closed(shape) else vertices


@cache
def unit_perimeter(shape: str) -> float:
    """Length of the outline at size 1 (2π for the circle, 2 for the line)."""
    if shape == "circle":
        return 2.0 * np.pi
    segments = np.diff(outline(shape, 1.0), axis=0)
    return float(np.linalg.norm(segments, axis=1).sum())


def _distance_to_segments(
    point: NDArray[np.float64], polyline: NDArray[np.float64]
) -> NDArray[np.float64]:
    start, end = polyline[:-1], polyline[1:]
    direction = end - start
    along = np.einsum("ij,ij->i", point - start, direction)
    t = np.clip(along / np.einsum("ij,ij->i", direction, direction), 0.0, 1.0)
    return np.linalg.norm(start + t[:, None] * direction - point, axis=1)


@cache
def unit_inradius(shape: str) -> float:
    """Closest approach of the outline to the centre at size 1 (0 for the line).

    It is what keeps an object at the centre at its distance: the star's is its inner radius,
    a regular polygon's is cos(π / corners).
    """
    if shape == "circle":
        return 1.0
    return float(_distance_to_segments(np.zeros(2), outline(shape, 1.0)).min())


def shape_points(shape: str, n: int, size: float) -> NDArray[np.float64]:
    """``n`` points on the outline of ``shape`` of the given size, evenly spaced by arc length.

    Args:
        shape: one of :data:`tasks.command.SHAPES`.
        n: number of points (>= 1; >= 2 for the line).
        size: circumradius, or the line's half-length (m, > 0).

    Returns:
        ``n × 2`` points (m), centred on the origin, in the order of the module docstring.

    Raises:
        ValueError: an unknown shape, too few points, or a size that is not positive.
    """
    _check_shape(shape)
    if not isinstance(n, (int, np.integer)) or n < (2 if shape == "line" else 1):
        least = 2 if shape == "line" else 1
        raise ValueError(f"a {shape} needs at least {least} points, got {n!r}")
    if not size > 0:
        raise ValueError(f"size must be > 0 m, got {size!r}")
    if shape == "circle":
        angles = np.pi / 2.0 + 2.0 * np.pi * np.arange(n) / n
        return size * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    if shape == "line":
        return np.stack([np.linspace(-size, size, n), np.zeros(n)], axis=1)
    polyline = outline(shape, size)
    lengths = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    cumulative = np.concatenate([[0.0], np.cumsum(lengths)])
    arc = cumulative[-1] * np.arange(n) / n
    edge = np.clip(np.searchsorted(cumulative, arc, side="right") - 1, 0, len(lengths) - 1)
    t = (arc - cumulative[edge]) / lengths[edge]
    return polyline[edge] + t[:, None] * (polyline[edge + 1] - polyline[edge])


def size_for_spacing(shape: str, n: int, spacing: float) -> float:
    """The size at which ``n`` points of ``shape`` are ``spacing`` apart along the outline (m).

    A closed outline of N points has N gaps, the line N - 1.
    """
    gaps = n if is_closed(shape) else n - 1
    return gaps * spacing / unit_perimeter(shape)


def size_around(shape: str, n: int, spacing: float, around_distance: float) -> float:
    """The size of a closed ``shape`` laid around an object at its centre (m).

    The larger of the spacing's size and the size whose outline comes no closer than
    ``around_distance`` to the centre: the object keeps its distance, neighbours at least their
    spacing.

    Raises:
        ValueError: the line, which has no inside (the task controller puts the object in the line).
    """
    if not is_closed(shape):
        raise ValueError("a line has no inside to lay around an object")
    return max(size_for_spacing(shape, n, spacing), around_distance / unit_inradius(shape))
