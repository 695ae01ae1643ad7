"""FormationConfig: the few numbers that turn a Command into targets. Units: metres."""

from __future__ import annotations

import math
from dataclasses import dataclass

ASSIGNMENTS: tuple[str, ...] = ("optimal", "bottleneck", "fixed")
"""How agents are matched to targets: least total travel, least largest travel (ties broken by
total), or the paper's fixed order (agent i to point i)."""


@dataclass(frozen=True)
class FormationConfig:
    """Geometry of formations and how agents are assigned to them.

    A minimum above its preferred value is read as the preferred one: that length is never
    shrunk (``spacing=0.5`` stays 0.5 m).

    Raises:
        ValueError: a length that is not positive (margin: negative), or an unknown assignment.
    """

    spacing: float = 1.0
    """Preferred distance between neighbouring targets along the outline (m); at least this for
    ``around``; shrunk towards ``min_spacing`` only where the shape would not fit."""
    min_spacing: float = 0.6
    """Smallest spacing a formation is shrunk to (m): two robot radii (0.2 m) plus a 0.2 m gap."""
    around_distance: float = 1.5
    """Preferred closest approach of an ``around`` formation to its object (m), the outline's
    inradius; shrunk towards ``min_around_distance`` only where the shape would not fit."""
    min_around_distance: float = 0.6
    """Smallest around distance (m): the object agent keeps the neighbours' ``min_spacing``."""
    side_gap: float = 1.0
    """Gap from the object to the near edge of a shape beside it (``left_of`` ... ``below``, m)."""
    min_side_gap: float = 0.6
    """Smallest such gap (m), tried only where the shape fits nowhere at ``side_gap``
    (``tasks.layouts``): the object agent keeps the neighbours' ``min_spacing``."""
    arena_size: float = 10.0
    """Side of the square arena centred on the origin (m)."""
    margin: float = 0.5
    """Clearance every target and outline keeps from the arena's walls (m)."""
    assignment: str = "optimal"
    """One of :data:`ASSIGNMENTS`."""
    reassign_distance: float = 2.0
    """How far a moving object may go before a tracker assigns agents afresh (m); inf: never."""

    def __post_init__(self) -> None:
        lengths = (
            "spacing", "min_spacing", "around_distance", "min_around_distance", "side_gap",
            "min_side_gap", "arena_size", "reassign_distance",
        )
        for name in lengths:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value > 0 and not math.isnan(value)):
                raise ValueError(f"{name} must be a number > 0 (m), got {value!r}")
        if not (isinstance(self.margin, (int, float)) and 0 <= self.margin < self.arena_size / 2):
            raise ValueError(
                f"margin must be >= 0 m and below half the arena ({self.arena_size / 2} m), "
                f"got {self.margin!r}"
            )
        if self.assignment not in ASSIGNMENTS:
            raise ValueError(
                f"unknown assignment {self.assignment!r}; allowed: {', '.join(ASSIGNMENTS)}"
            )
