"""Where a shape goes: prepositions and objects of the command schema (docs/architecture.md) in arena coordinates.

The arena is a square of side ``arena_size`` centred on the origin, +x right, +y up. A shape is
described here by its outline relative to its centre; placing it means choosing that centre.

- ``at`` / ``around`` a place: the shape's centre goes to the place, inset from the walls so the
  whole outline keeps the margin: ``center`` is the origin, ``top_left`` puts the outline's
  top-left extremes ``margin`` from the top and left walls, ``top`` centres it in x against the
  top wall, and so on.
- ``around agent K`` (and ``at agent K``): the centre is agent K's position.
- ``left_of`` / ``right_of`` / ``above`` / ``below`` an object: the shape's near edge is
  ``side_gap`` from the object, so the centre lies ``side_gap`` + the shape's extent on that side
  away from it. For agent K the object is its position, and the other axis is K's (where that does
  not fit, ``tasks.layouts`` slides the shape along the side or narrows the gap). For a place the
  object is the place's raw point along the side's axis (the origin for ``center``, the arena's
  wall for a corner or a side) and across it the shape sits as ``at`` that place would: "below
  the top_left" hangs under the top wall against the left wall, "left of the center" sits left
  of the origin, "left of the left" is outside the arena and refused.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from tasks.command import PLACES

SIDES: dict[str, tuple[float, float]] = {
    "left_of": (-1.0, 0.0),
    "right_of": (1.0, 0.0),
    "above": (0.0, 1.0),
    "below": (0.0, -1.0),
}
"""Direction (unit vector) of each side preposition."""

_PLACE_DIRECTIONS: dict[str, tuple[float, float]] = {
    "center": (0.0, 0.0),
    "top_left": (-1.0, 1.0),
    "top_right": (1.0, 1.0),
    "bottom_left": (-1.0, -1.0),
    "bottom_right": (1.0, -1.0),
    "top": (0.0, 1.0),
    "bottom": (0.0, -1.0),
    "left": (-1.0, 0.0),
    "right": (1.0, 0.0),
}
assert set(_PLACE_DIRECTIONS) == set(PLACES), "every place of the vocabulary needs a direction"

Bounds = tuple[float, float, float, float]
"""(x_min, x_max, y_min, y_max) of an outline relative to its centre (m)."""


def bounds_of(points: NDArray[np.float64]) -> Bounds:
    """The axis-aligned extent of ``points`` (m)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    return float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1])


def place_point(place: str, arena_size: float) -> NDArray[np.float64]:
    """The raw point of a place: origin, arena corner or wall midpoint (m)."""
    if place not in _PLACE_DIRECTIONS:
        raise ValueError(f"unknown place {place!r}; allowed: {', '.join(PLACES)}")
    return np.array(_PLACE_DIRECTIONS[place]) * arena_size / 2.0


def anchored_centre(
    place: str, bounds: Bounds, arena_size: float, margin: float
) -> NDArray[np.float64]:
    """The centre that puts a shape at ``place``, its outline ``margin`` from the walls it faces."""
    dx, dy = place_point(place, 1.0)
    x_min, x_max, y_min, y_max = bounds
    room = arena_size / 2.0 - margin
    x = 0.0 if dx == 0 else (room - x_max if dx > 0 else -room - x_min)
    y = 0.0 if dy == 0 else (room - y_max if dy > 0 else -room - y_min)
    return np.array([x, y])


def side_centre(
    preposition: str, object_xy: NDArray[np.float64], bounds: Bounds, side_gap: float
) -> NDArray[np.float64]:
    """The centre that puts a shape ``side_gap`` beyond ``object_xy`` on the preposition's side."""
    if preposition not in SIDES:
        raise ValueError(f"unknown side {preposition!r}; allowed: {', '.join(SIDES)}")
    x_min, x_max, y_min, y_max = bounds
    extent = {"left_of": x_max, "right_of": -x_min, "above": -y_min, "below": y_max}[preposition]
    return np.asarray(object_xy, dtype=float) + np.array(SIDES[preposition]) * (side_gap + extent)


def beside_place(
    preposition: str, place: str, bounds: Bounds, arena_size: float, margin: float, side_gap: float
) -> NDArray[np.float64]:
    """The centre for a side preposition whose object is a place (see the module docstring)."""
    centre = anchored_centre(place, bounds, arena_size, margin)
    beside = side_centre(preposition, place_point(place, arena_size), bounds, side_gap)
    axis = 0 if SIDES[preposition][0] != 0 else 1
    centre[axis] = beside[axis]
    return centre


FIT_TOLERANCE: float = 1e-9
"""How far an outline may poke past the arena less its margin and still fit (m): rounding only."""


def outline_fits(outline: NDArray[np.float64], arena_size: float, margin: float) -> bool:
    """Whether a placed outline (arena coordinates, m) stays ``margin`` inside the walls."""
    room = arena_size / 2.0 - margin + FIT_TOLERANCE
    x_min, x_max, y_min, y_max = bounds_of(outline)
    return min(x_min, y_min) >= -room and max(x_max, y_max) <= room


def check_fits(
    outline: NDArray[np.float64], arena_size: float, margin: float, description: str
) -> None:
    """Refuse an outline (arena coordinates, m) that leaves the arena less its margin.

    Args:
        outline: the placed outline, ``K × 2`` (m).
        arena_size: side of the arena (m).
        margin: clearance from the walls (m).
        description: what was placed, for the message, e.g. "a square at top_left at the
            smallest spacing 0.60 m".

    Raises:
        ValueError: saying how big the shape is, where it would reach and how much room there is.
    """
    if outline_fits(outline, arena_size, margin):
        return
    room = arena_size / 2.0 - margin
    x_min, x_max, y_min, y_max = bounds_of(outline)
    width, height = x_max - x_min, y_max - y_min
    raise ValueError(
        f"{description} does not fit in the arena: the shape is {width:.2f} m wide and "
        f"{height:.2f} m tall and would span x {x_min:.2f}..{x_max:.2f} m, "
        f"y {y_min:.2f}..{y_max:.2f} m, but the {arena_size:g} m arena less its "
        f"{margin:g} m margin leaves {-room:.2f}..{room:.2f} m ({2 * room:.2f} m) on each axis; "
        "use fewer agents, smaller minimum lengths or another place"
    )
