"""Targets that follow a moving object agent (player mode), cheaply and without reshuffling.

A :class:`FormationTracker` computes the formation once; when the object agent moves, the shape
is laid out again where the object now is, by the same rules as
:func:`tasks.formation.formation_targets` (so a small move translates it), and every agent keeps
its point: point i of the new layout is point i of the old, so a small move never swaps agents.
Near a wall the shape shrinks to the largest that fits (:mod:`tasks.fitting`), and grows back to
its preferred size away from it, the assignment still kept. Where it does not fit even at the
minimum lengths, :meth:`FormationTracker.update` keeps the previous formation and says why in
:attr:`FormationTracker.refusal` instead of raising: the caller is the player mode, whose person
may walk the object anywhere. Only after the object has gone more than
``config.reassign_distance`` from where the current assignment was made are agents matched
afresh (by ``config.assignment``) from where they are then. A formation at a place does not move.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tasks.command import Command
from tasks.config import FormationConfig
from tasks.formation import (
    Formation,
    check_positions,
    fitted_formation,
    formation_targets,
    with_assignment,
)


class FormationTracker:
    """Keeps one Command's targets current as its object agent moves.

    Args:
        command: what to form.
        positions: ``N × 2`` current agent positions (m).
        config: as for :func:`tasks.formation.formation_targets`.

    Raises:
        ValueError: as :func:`tasks.formation.formation_targets`.
    """

    def __init__(
        self, command: Command, positions: ArrayLike, config: FormationConfig = FormationConfig()
    ) -> None:
        self.config = config
        self.formation: Formation = formation_targets(command, positions, config)
        """The current formation."""
        self.refusal: str | None = None
        """Why the last :meth:`update` kept the previous formation, or None if it did not."""
        self._n_agents = len(self.formation.targets)
        agent = self.formation.object_agent
        self._assigned_at = None if agent is None else check_positions(positions)[agent].copy()

    def update(self, positions: ArrayLike) -> Formation:
        """The formation for the agents' new positions (m), following the object agent.

        Where the shape does not fit around the object's new position even at the minimum
        lengths, the previous formation is returned and :attr:`refusal` holds the reason.

        Raises:
            ValueError: positions that are not ``N × 2`` finite, for the tracker's N agents.
        """
        positions = check_positions(positions)
        if len(positions) != self._n_agents:
            raise ValueError(
                f"the tracker was made for {self._n_agents} agents, "
                f"got positions for {len(positions)}"
            )
        previous = self.formation
        agent = previous.object_agent
        if agent is None:
            return previous
        anchor: NDArray[np.float64] = positions[agent]
        try:
            laid_out = fitted_formation(
                previous.command, self._n_agents, previous.formation_agents, anchor, self.config
            )
        except ValueError as error:
            self.refusal = str(error)
            return previous
        self.refusal = None
        moved = with_assignment(laid_out, previous.assignment)
        if np.linalg.norm(anchor - self._assigned_at) > self.config.reassign_distance:
            moved = moved.reassigned(positions, self.config.assignment)
            self._assigned_at = anchor.copy()
        self.formation = moved
        return moved

    def reassign(self, assignment: NDArray[np.intp]) -> Formation:
        """The same formation with agent i sent to point ``assignment[i]`` from now on (a goal
        swap, :mod:`tasks.goal_swap`); later updates keep it."""
        self.formation = with_assignment(self.formation, np.asarray(assignment, dtype=np.intp))
        return self.formation
