"""Room for a formation tied to an agent: where the object agent must go for its shape to fit.

A formation centred on or beside an agent stays tied to that agent (``tasks.formation``). Where the
agent stands too close to a wall for the shape even at its smallest scale (``tasks.fitting``), the
episode first sends the agent toward the arena's centre, to the nearest point on that way where the
shape fits; the application drives it there before the other robots form.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from tasks.command import Command
from tasks.config import FormationConfig
from tasks.formation import formation_targets


def room_for(
    command: Command, positions: NDArray[np.float64], config: FormationConfig
) -> NDArray[np.float64] | None:
    """Where the object agent must go for ``command``'s formation to fit, or None if it fits.

    A formation centred on or beside an agent stays tied to it (``tasks``); where the agent is
    too close to a wall for the shape in any layout even at its minimum lengths
    (``tasks.layouts``), it is sent toward the arena's
    centre: to the nearest point on that way where the shape fits at its preferred size (or, if
    it never does, at all), found by bisection, plus half a metre so that it is well inside.

    Raises:
        ValueError: the shape does not fit even with the object agent at the centre (the task
            controller's message: the shape, its size and the room).
    """
    agent = command.agent
    if agent is None:
        formation_targets(command, positions, config)  # a place: fits, or the reason why not
        return None
    if fit_scale(command, positions, config, agent, positions[agent]) > 0:
        return None
    centre = np.zeros(2)
    at_centre = fit_scale(command, positions, config, agent, centre)
    if at_centre == 0:
        centred = positions.copy()
        centred[agent] = centre
        formation_targets(command, centred, config)  # raises the task controller's reason
    wanted = 1.0 if at_centre >= 1.0 else 1e-9
    low, high = 0.0, 1.0
    for _ in range(20):
        mid = 0.5 * (low + high)
        at = (1.0 - mid) * positions[agent]
        low, high = (low, mid) if fit_scale(command, positions, config, agent, at) >= wanted else (
            mid, high
        )
    t = min(1.0, high + 0.5 / max(float(np.linalg.norm(positions[agent])), 1e-9))
    return (1.0 - t) * positions[agent]


def fit_scale(
    command: Command,
    positions: NDArray[np.float64],
    config: FormationConfig,
    agent: int,
    at: NDArray[np.float64],
) -> float:
    """The formation's scale with the object agent at ``at`` (1 = preferred size; 0 = no fit).

    Used while the agent walks there: the walk may end early once the shape fits where it is."""
    moved = positions.copy()
    moved[agent] = at
    try:
        return formation_targets(command, moved, config).scale
    except ValueError:
        return 0.0
