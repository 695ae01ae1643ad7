"""Targets that follow a moving object agent (player mode), cheaply and without reshuffling.

A :class:`FormationTracker` computes the formation once; when the object agent moves, its shape
is translated with it (the centre keeps its offset from the object) and every agent keeps its
point, so a small move never swaps agents. Only after the object has gone more than
``config.reassign_distance`` from where the current assignment was made are agents matched
afresh (by ``config.assignment``) from where they are then. A formation at a place does not move.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tasks.command import Command
from tasks.config import FormationConfig
from tasks.formation import Formation, check_inside, check_positions, formation_targets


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
        self._n_agents = len(self.formation.targets)
        agent = self.formation.object_agent
        self._assigned_at = None if agent is None else check_positions(positions)[agent].copy()
        self._offset = None if agent is None else self.formation.centre - self._assigned_at

    def update(self, positions: ArrayLike) -> Formation:
        """The formation for the agents' new positions (m), following the object agent.

        Raises:
            ValueError: positions for a different number of agents, or the moved shape would
                leave the arena (the tracker then keeps its previous formation).
        """
        positions = check_positions(positions)
        if len(positions) != self._n_agents:
            raise ValueError(
                f"the tracker was made for {self._n_agents} agents, "
                f"got positions for {len(positions)}"
            )
        agent = self.formation.object_agent
        if agent is None:
            return self.formation
        anchor: NDArray[np.float64] = positions[agent]
        moved = self.formation.translated(anchor + self._offset - self.formation.centre)
        check_inside(moved, self.config)
        if np.linalg.norm(anchor - self._assigned_at) > self.config.reassign_distance:
            moved = moved.reassigned(positions, self.config.assignment)
            self._assigned_at = anchor.copy()
        self.formation = moved
        return moved
