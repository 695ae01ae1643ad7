"""The task controller's main entry: a Command and the agents' positions become one target each.

``formation_targets(command, positions, config)`` sizes the shape (:mod:`tasks.shapes`), places it
(:mod:`tasks.placement`), and matches agents to its points (:mod:`tasks.assignment`).

The object agent: when the Command's object is ``agent K`` (docs/architecture.md: ``agent_K``, row K of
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

Fitting: ``spacing`` and ``around_distance`` are preferred lengths. Where the shape at them
does not fit at its place, both are shrunk by one scale (:mod:`tasks.fitting`) to the largest
formation that fits, never below ``min_spacing`` and ``min_around_distance``; only if that does
not fit either is the command refused. The placement rules stay as they are while shrinking: a
formation around agent K stays centred on K (near a wall it shrinks, and is refused rather than
moved off K), one at a place stays inset against that place's walls, one beside an object keeps
its gap from it, or, where it does not fit so, slides along the side or comes closer
(:mod:`tasks.layouts`; there, too, a line beside an object to its left or right stands vertical).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tasks.assignment import assign
from tasks.command import Command
from tasks.config import FormationConfig
from tasks.fitting import largest_fitting_scale, shrunk_lengths, smallest_scale
from tasks.layouts import Layout, layouts, oriented, slid_centre
from tasks.placement import (
    anchored_centre,
    beside_place,
    bounds_of,
    check_fits,
    outline_fits,
    side_centre,
)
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
    spacing: float
    """The spacing it was laid out with (m): neighbours are at least this far apart along the
    outline (exactly, unless the around distance needs a larger shape)."""
    around_distance: float
    """The around distance it was laid out with (m); unused unless it is laid around its centre."""
    scale: float
    """How far it was shrunk to fit (:mod:`tasks.fitting`): 1 at the preferred lengths."""
    layout: Layout
    """How it was laid out at its place (:mod:`tasks.layouts`): a line's orientation, whether it
    slid along the side of its object, the gap it keeps from it."""

    @property
    def formation_agents(self) -> NDArray[np.intp]:
        """Indices of the agents that have a target, ascending."""
        return np.flatnonzero(self.assignment >= 0)

    def translated(self, offset: ArrayLike) -> Formation:
        """The same formation, same assignment, moved by ``offset`` (m)."""
        offset = np.asarray(offset, dtype=float)
        return replace(
            self, targets=self.targets + offset, points=self.points + offset,
            centre=self.centre + offset, outline=self.outline + offset,
        )

    def reassigned(self, positions: NDArray[np.float64], method: str) -> Formation:
        """The same points, agents matched to them afresh from ``positions`` (N × 2, m)."""
        return _matched(self, self.formation_agents, positions, method)


def _matched(
    formation: Formation, agents: NDArray[np.intp], positions: NDArray[np.float64], method: str
) -> Formation:
    """``formation`` with ``agents`` matched to its points by ``method``."""
    assignment = np.full(len(positions), -1, dtype=np.intp)
    assignment[agents] = assign(positions[agents], formation.points, method)
    return with_assignment(formation, assignment)


def with_assignment(formation: Formation, assignment: NDArray[np.intp]) -> Formation:
    """``formation`` with agent i sent to point ``assignment[i]`` (-1: no target, a NaN row)."""
    targets = np.full((len(assignment), 2), np.nan)
    agents = assignment >= 0
    targets[agents] = formation.points[assignment[agents]]
    return replace(formation, targets=targets, assignment=assignment.copy())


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


def _description(formation: Formation) -> str:
    """How a refusal names the formation: shape, count, preposition, object, centre."""
    command, (x, y) = formation.command, formation.centre
    where = command.preposition.replace("_", " ")
    return (
        f"a {command.shape} of {len(formation.points)} agents {where} {command.object} "
        f"(centre {x:.2f}, {y:.2f} m)"
    )


def _line_around_x(n_points: int, spacing: float, around_distance: float) -> NDArray[np.float64]:
    """x of a line's points relative to the agent in its gap, left to right (m)."""
    n_left = n_points // 2
    left = -(around_distance + spacing * np.arange(n_left))[::-1]
    right = around_distance + spacing * np.arange(n_points - n_left)
    return np.concatenate([left, right])


def _local_outline(
    shape: str, n_points: int, around: bool, spacing: float, around_distance: float,
    layout: Layout,
) -> tuple[NDArray[np.float64], float]:
    """Outline and size of the shape relative to its centre (all a fit check needs)."""
    if not is_closed(shape) and around:
        x = _line_around_x(n_points, spacing, around_distance)[[0, -1]]
        return np.stack([x, np.zeros(2)], axis=1), float(x[1] - x[0]) / 2.0
    if around:
        size = size_around(shape, n_points, spacing, around_distance)
    else:
        size = size_for_spacing(shape, n_points, spacing)
    return oriented(outline(shape, size), layout), size


def _local_points(
    shape: str, n_points: int, around: bool, spacing: float, around_distance: float, size: float,
    layout: Layout,
) -> NDArray[np.float64]:
    """The shape's points relative to its centre, for the size :func:`_local_outline` gave."""
    if not is_closed(shape) and around:
        x = _line_around_x(n_points, spacing, around_distance)
        return np.stack([x, np.zeros_like(x)], axis=1)
    return oriented(shape_points(shape, n_points, size), layout)


def _centre(
    command: Command,
    object_xy: NDArray[np.float64] | None,
    local_outline: NDArray[np.float64],
    config: FormationConfig,
    layout: Layout,
) -> NDArray[np.float64]:
    """Where the preposition (and, beside an object, the layout) puts the centre of a shape
    with this outline (m)."""
    bounds = bounds_of(local_outline)
    if object_xy is not None and command.preposition in ("around", "at"):
        return np.array(object_xy, dtype=float)
    if command.preposition in ("around", "at"):
        return anchored_centre(command.object, bounds, config.arena_size, config.margin)
    gap = config.side_gap if layout.side_gap is None else layout.side_gap
    if object_xy is not None:
        centre = side_centre(command.preposition, object_xy, bounds, gap)
    else:
        centre = beside_place(
            command.preposition, command.object, bounds, config.arena_size, config.margin, gap
        )
    if layout.slid:
        centre = slid_centre(centre, command.preposition, bounds, config.arena_size, config.margin)
    return centre


def _placed_outline(
    command: Command,
    n_points: int,
    object_xy: NDArray[np.float64] | None,
    config: FormationConfig,
    scale: float,
    layout: Layout,
) -> NDArray[np.float64]:
    """The placed outline at ``scale`` (m, arena coordinates): the cheap half of :func:`_placed`."""
    spacing, around_distance = shrunk_lengths(config, scale)
    local_outline, _ = _local_outline(
        command.shape, n_points, _is_around(command), spacing, around_distance, layout
    )
    return local_outline + _centre(command, object_xy, local_outline, config, layout)


def _placed(
    command: Command,
    n_agents: int,
    agents: NDArray[np.intp],
    object_xy: NDArray[np.float64] | None,
    config: FormationConfig,
    scale: float,
    layout: Layout,
) -> Formation:
    """The formation for ``agents`` at ``scale`` in ``layout``, placed by the preposition, not
    yet assigned."""
    around = _is_around(command)
    spacing, around_distance = shrunk_lengths(config, scale)
    local_outline, size = _local_outline(
        command.shape, len(agents), around, spacing, around_distance, layout
    )
    local_points = _local_points(
        command.shape, len(agents), around, spacing, around_distance, size, layout
    )
    centre = _centre(command, object_xy, local_outline, config, layout)
    return Formation(
        command=command,
        targets=np.full((n_agents, 2), np.nan),
        assignment=np.full(n_agents, -1, dtype=np.intp),
        points=local_points + centre,
        centre=centre,
        outline=local_outline + centre,
        object_agent=command.agent,
        size=float(size),
        spacing=spacing,
        around_distance=around_distance,
        scale=scale,
        layout=layout,
    )


def _is_around(command: Command) -> bool:
    """Whether the shape is laid around its centre, so the around distance sizes it."""
    return command.preposition == "around" or (
        command.agent is not None and command.preposition == "at"
    )


def fitted_formation(
    command: Command,
    n_agents: int,
    agents: NDArray[np.intp],
    object_xy: NDArray[np.float64] | None,
    config: FormationConfig,
) -> Formation:
    """The largest formation for ``agents`` that fits at its place, not yet assigned.

    Beside an object, the layouts of :func:`tasks.layouts.layouts` are tried in order: the
    first in which the preferred lengths fit, else the first in which some shrunk scale fits
    (the largest there). Robots 1 m apart beside a shifted object are easier to reach than a
    squeezed shape where the gate's clearance closes the gaps between them.

    Args:
        command: what to form; its object agent, if any, is at ``object_xy``.
        n_agents: size of the swarm (rows of the targets).
        agents: indices of the formation agents, one point each.
        object_xy: the object agent's position (m), or None when the object is a place.
        config: preferred and minimum lengths, arena and margin.

    Raises:
        ValueError: in no layout does the shape fit, even at the minimum lengths; the message
            gives those lengths, the natural layout's size and span there, the room the arena
            leaves, and the other layouts tried.
    """
    smallest = smallest_scale(config)
    tried = layouts(command, config)

    def fits(scale: float, layout: Layout) -> bool:
        placed = _placed_outline(command, len(agents), object_xy, config, scale, layout)
        return outline_fits(placed, config.arena_size, config.margin)

    for layout in tried:  # the preferred lengths in any layout before shrinking in one
        if fits(1.0, layout):
            return _placed(command, n_agents, agents, object_xy, config, 1.0, layout)
    for layout in tried:
        scale = largest_fitting_scale(lambda f, layout=layout: fits(f, layout), smallest)
        if scale is not None:
            return _placed(command, n_agents, agents, object_xy, config, scale, layout)
    tightest = _placed(command, n_agents, agents, object_xy, config, smallest, tried[0])
    lengths = f"at the smallest spacing {tightest.spacing:.2f} m"
    if _is_around(command):
        lengths += f" and around distance {tightest.around_distance:.2f} m"
    if len(tried) > 1:
        others = "; ".join(layout.describe() for layout in tried[1:])
        lengths += f" (nor {others})"
    check_fits(
        tightest.outline, config.arena_size, config.margin, f"{_description(tightest)} {lengths}"
    )
    raise AssertionError("check_fits passed a formation that outline_fits refused")


def formation_targets(
    command: Command, positions: ArrayLike, config: FormationConfig = FormationConfig()
) -> Formation:
    """One target (x, y) per agent for ``command``.

    Args:
        command: what to form (the schema of docs/architecture.md).
        positions: ``N × 2`` current (x, y) of agents 0..N-1 (m), arena coordinates.
        config: preferred and minimum lengths, arena and assignment method.

    Returns:
        The :class:`Formation`, targets NaN for the object agent; shrunk (``scale`` < 1) where
        the preferred lengths do not fit.

    Raises:
        ValueError: bad positions, an object agent the swarm lacks, fewer formation agents than
            the shape needs (the message gives the minimum), or a shape that does not fit in the
            arena at that place even shrunk to the minimum lengths (the message gives those
            lengths, its size there and the room).
    """
    positions = check_positions(positions)
    n_agents = len(positions)
    object_agent = check_object_agent(command, n_agents)
    agents = formation_agents(command, n_agents)
    object_xy = None if object_agent is None else positions[object_agent]
    unmatched = fitted_formation(command, n_agents, agents, object_xy, config)
    return _matched(unmatched, agents, positions, config.assignment)


def formation_agents(command: Command, n_agents: int) -> NDArray[np.intp]:
    """The agents that form the shape: all but the object agent, ascending.

    Raises:
        ValueError: fewer than the shape needs; the message gives the minimum.
    """
    object_agent = command.agent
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
    return agents
