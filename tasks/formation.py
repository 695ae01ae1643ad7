"""The task controller's main entry: a Command and the agents' positions become one target each.

``formation_targets(command, positions, config)`` sizes the shape (:mod:`tasks.shapes`), places it
(:mod:`tasks.placement`), and matches agents to its points (:mod:`tasks.assignment`).

The object agent: when the Command's object is ``agent K`` (DESIGN.md: ``agent_K``, row K of
``positions``), agent K is the reference the formation is laid out against, for every
preposition (``around``, ``at``, and the four sides); it gets no target (a NaN row) — it stays, or
in player mode it is moved by the person — and the other N - 1 agents are the formation. With a
place as object all N agents are the formation.

Sizes: neighbours are ``spacing`` apart along the outline. A formation centred on an agent
(``around agent K``, and ``at agent K``, read the same way because a shape centred on an agent
must leave it room) or laid ``around`` a place is made large enough that its outline comes no
closer than ``around_distance`` to the centre (for the circle: radius exactly ``around_distance``
unless the spacing needs a larger one). A line has no inside: "a line around agent K" is a
horizontal line through agent K, K in the gap in its middle, its two neighbours
``around_distance`` from it and the others ``spacing`` apart (with an odd count the extra agent
is on the right).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tasks.assignment import assign
from tasks.command import Command
from tasks.config import FormationConfig
from tasks.placement import anchored_centre, beside_place, bounds_of, check_fits, side_centre
from tasks.shapes import MIN_POINTS, is_closed, outline, shape_points, size_around, size_for_spacing


@dataclass(frozen=True, eq=False)
class Formation:
    """Targets for one Command, and what a plot or a tracker needs to know about them."""

    command: Command
    """The Command these targets realise."""
    targets: NDArray[np.float64]
    """``N × 2`` target (x, y) per agent (m); a NaN row for the object agent."""
    assignment: NDArray[np.intp]
    """``N`` indices into :attr:`points`, the point each agent goes to; -1 for the object agent."""
    points: NDArray[np.float64]
    """``M × 2`` formation points in outline order (m), arena coordinates."""
    centre: NDArray[np.float64]
    """The shape's centre (m): circumcentre, the line's midpoint, or the object agent's position."""
    outline: NDArray[np.float64]
    """The outline as a polyline for plotting (m), arena coordinates."""
    object_agent: int | None
    """Index K of the object agent, or None when the object is a place."""
    size: float
    """Circumradius of a closed shape, or the line's half-length (m)."""

    @property
    def formation_agents(self) -> NDArray[np.intp]:
        """Indices of the agents that have a target, ascending."""
        return np.flatnonzero(self.assignment >= 0)

    def translated(self, offset: ArrayLike) -> Formation:
        """The same formation, same assignment, moved by ``offset`` (m)."""
        offset = np.asarray(offset, dtype=float)
        return Formation(
            self.command, self.targets + offset, self.assignment, self.points + offset,
            self.centre + offset, self.outline + offset, self.object_agent, self.size,
        )

    def reassigned(self, positions: NDArray[np.float64], method: str) -> Formation:
        """The same points, agents matched to them afresh from ``positions`` (N × 2, m)."""
        return _matched(self, self.formation_agents, positions, method)


def _matched(
    formation: Formation, agents: NDArray[np.intp], positions: NDArray[np.float64], method: str
) -> Formation:
    """``formation`` with ``agents`` matched to its points by ``method``."""
    order = assign(positions[agents], formation.points, method)
    assignment = np.full(len(positions), -1, dtype=np.intp)
    assignment[agents] = order
    targets = np.full((len(positions), 2), np.nan)
    targets[agents] = formation.points[order]
    return Formation(
        formation.command, targets, assignment, formation.points, formation.centre,
        formation.outline, formation.object_agent, formation.size,
    )


def check_positions(positions: ArrayLike) -> NDArray[np.float64]:
    """Validate agent positions into a float ``N × 2`` array (m).

    Raises:
        ValueError: not ``N × 2`` with N >= 1, or not finite.
    """
    array = np.asarray(positions, dtype=float)
    if array.ndim != 2 or array.shape[1] != 2 or len(array) == 0:
        raise ValueError(
            "positions must be an N x 2 array of (x, y) in metres with N >= 1, "
            f"got shape {array.shape}"
        )
    if not np.isfinite(array).all():
        raise ValueError("positions must be finite; found NaN or inf")
    return array


def check_object_agent(command: Command, n_agents: int) -> int | None:
    """The object agent's index, refusing one that the swarm does not have.

    Raises:
        ValueError: "agent K does not exist: agents are numbered 0..N-1".
    """
    agent = command.agent
    if agent is not None and agent >= n_agents:
        raise ValueError(f"agent {agent} does not exist: agents are numbered 0..{n_agents - 1}")
    return agent


def check_inside(formation: Formation, config: FormationConfig) -> None:
    """Refuse a placed formation whose outline leaves the arena less its margin.

    Raises:
        ValueError: naming the formation, its size, where it would reach and the room there is.
    """
    command, (x, y) = formation.command, formation.centre
    where = command.preposition.replace("_", " ")
    description = (
        f"a {command.shape} of {len(formation.points)} agents {where} {command.object} "
        f"(centre {x:.2f}, {y:.2f} m)"
    )
    check_fits(formation.outline, config.arena_size, config.margin, description)


def _local_layout(
    shape: str, n_points: int, around: bool, config: FormationConfig
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """Points, outline and size of the shape relative to its centre."""
    if not is_closed(shape) and around:
        n_left = n_points // 2
        left = -(config.around_distance + config.spacing * np.arange(n_left))[::-1]
        right = config.around_distance + config.spacing * np.arange(n_points - n_left)
        x = np.concatenate([left, right])
        points = np.stack([x, np.zeros_like(x)], axis=1)
        return points, points[[0, -1]].copy(), float(x[-1] - x[0]) / 2.0
    if around:
        size = size_around(shape, n_points, config.spacing, config.around_distance)
    else:
        size = size_for_spacing(shape, n_points, config.spacing)
    return shape_points(shape, n_points, size), outline(shape, size), size


def formation_targets(
    command: Command, positions: ArrayLike, config: FormationConfig = FormationConfig()
) -> Formation:
    """One target (x, y) per agent for ``command``.

    Args:
        command: what to form (DESIGN.md's schema).
        positions: ``N × 2`` current (x, y) of agents 0..N-1 (m), arena coordinates.
        config: spacing, distances, arena and assignment method.

    Returns:
        The :class:`Formation`, targets NaN for the object agent.

    Raises:
        ValueError: bad positions, an object agent the swarm lacks, fewer formation agents than
            the shape needs (the message gives the minimum), or a shape that does not fit in the
            arena at that place (the message gives its size and the room).
    """
    positions = check_positions(positions)
    n_agents = len(positions)
    object_agent = check_object_agent(command, n_agents)
    agents = np.array([i for i in range(n_agents) if i != object_agent], dtype=np.intp)
    needed = MIN_POINTS[command.shape]
    if len(agents) < needed:
        excluded = ""
        if object_agent is not None:
            excluded = f" (agent {object_agent} is the object and has no target)"
        raise ValueError(
            f"a {command.shape} needs at least {needed} formation agents, "
            f"got {len(agents)}{excluded}; "
            f"use a swarm of at least {needed + (object_agent is not None)} agents"
        )

    centred_on_agent = object_agent is not None and command.preposition in ("around", "at")
    around = centred_on_agent or command.preposition == "around"
    local_points, local_outline, size = _local_layout(command.shape, len(agents), around, config)
    bounds = bounds_of(local_outline)
    if centred_on_agent:
        centre = positions[object_agent].copy()
    elif command.preposition in ("around", "at"):
        centre = anchored_centre(command.object, bounds, config.arena_size, config.margin)
    elif object_agent is not None:
        centre = side_centre(command.preposition, positions[object_agent], bounds, config.side_gap)
    else:
        centre = beside_place(
            command.preposition, command.object, bounds, config.arena_size, config.margin,
            config.side_gap,
        )

    unmatched = Formation(
        command=command,
        targets=np.full((n_agents, 2), np.nan),
        assignment=np.full(n_agents, -1, dtype=np.intp),
        points=local_points + centre,
        centre=centre,
        outline=local_outline + centre,
        object_agent=object_agent,
        size=float(size),
    )
    check_inside(unmatched, config)
    return _matched(unmatched, agents, positions, config.assignment)
