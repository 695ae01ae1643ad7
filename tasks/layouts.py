"""How a shape beside an object is laid out, and the alternatives tried when it does not fit there.

"Line up left of agent 7" means a line standing beside agent 7: a line beside an object runs
across the direction of the relation (vertical left or right of it, horizontal above or below
it), as a column stands beside a person. Where even the shrunk shape (``tasks.fitting``) does not
fit at its place, the task controller tries these layouts in order before it refuses, each with
its own shrinking:

1. the natural layout: centred on the object across the relation, ``side_gap`` from it;
2. *slid* along the side: the centre moves across the relation (along the line of the side)
   just as far as the room needs, the gap kept;
3. slid, and moved toward the object along the relation's direction: the gap shrinks to
   ``min_side_gap`` (robots keep ``min_spacing`` from the object agent).

A line turned the other way (horizontal left of the object) is not tried: it needs its whole length
of room along the relation, where the standing line needs none, and the square arena offers the
same room both ways, so it never fits where the standing line, slid, does not.

The first layout in which the preferred lengths fit wins; where none does, the first in which some
shrunk scale fits (the largest there). So a shape slides along the side rather than squeeze to
robots 0.6 m apart (closer than the gate's clearance lets them come), but never leaves its natural
place while it fits there unshrunk. Shapes around an agent or at a place have one layout (their
placement rules are unchanged).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tasks.command import Command
from tasks.config import FormationConfig
from tasks.placement import SIDES, Bounds


@dataclass(frozen=True)
class Layout:
    """One way of laying a shape out at its place (see the module docstring)."""

    vertical: bool = False
    """A line that runs up (bottom to top) instead of left to right; False for closed shapes."""
    slid: bool = False
    """The centre may move across the relation, along the side, to fit the room."""
    side_gap: float | None = None
    """Gap from the object to the shape's near edge (m) for a side preposition; None otherwise."""

    def describe(self) -> str:
        """A few words for messages: "slid along the side, gap 0.60 m"."""
        words = []
        if self.slid:
            words.append("slid along the side")
        if self.side_gap is not None:
            words.append(f"gap {self.side_gap:.2f} m")
        return ", ".join(words) or "in place"


def layouts(command: Command, config: FormationConfig) -> tuple[Layout, ...]:
    """The layouts to try for ``command``, most preferred first (module docstring)."""
    if command.preposition not in SIDES:
        return (Layout(),)
    # left/right of: the side runs along y, and a line beside it stands vertical
    vertical = command.shape == "line" and SIDES[command.preposition][0] != 0
    gaps = [config.side_gap]
    if config.min_side_gap < config.side_gap:
        gaps.append(config.min_side_gap)
    return (Layout(vertical, False, config.side_gap), *(Layout(vertical, True, gap) for gap in gaps))


def oriented(points: NDArray[np.float64], layout: Layout) -> NDArray[np.float64]:
    """Points of a horizontal line (relative to its centre) stood up when ``layout.vertical``."""
    return points[:, ::-1].copy() if layout.vertical else points


def slid_centre(
    centre: NDArray[np.float64],
    preposition: str,
    bounds: Bounds,
    arena_size: float,
    margin: float,
) -> NDArray[np.float64]:
    """``centre`` moved across the relation just far enough that the outline fits that way.

    Where the outline is wider across than the room, it is centred in the room (it does not
    fit; the fit check says so)."""
    axis = 1 if SIDES[preposition][0] != 0 else 0  # left/right of: slide in y
    room = arena_size / 2.0 - margin
    lo, hi = (bounds[0], bounds[1]) if axis == 0 else (bounds[2], bounds[3])
    out = np.array(centre, dtype=float)
    low, high = -room - lo, room - hi
    out[axis] = float(np.clip(out[axis], low, high)) if low <= high else 0.5 * (low + high)
    return out
