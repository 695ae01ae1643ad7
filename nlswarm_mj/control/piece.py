"""The interface of a planner piece: one departure from the source paper's planner, with hooks.

The paper's planner is a bare composition: discretise each robot's observation to a node, form the
goal state s* from its target, gate eq. 5's utilities with the lidar's action mask and take the
winner (``cml.Planner``). Every departure that needs per-robot memory or changes who asks the CML
is a :class:`Piece`; ``CMLController`` calls the hooks of its pieces in one fixed order
(``nlswarm_mj.control.controller.PIECE_ORDER``) each control period:

1. ``start(period)`` for every piece: the period begins (arrival, what the hold decides);
2. ``ask(period, rows)`` for every piece, only when some robot is active: of those rows, which
   ask the CML now (the others keep the action already in ``period.actions``);
3. ``restrict(period, decision, mask)`` for every piece, only when some robot asks: narrow the
   gate's mask the CML plans under;
4. ``finish(period, rows)`` for every piece: the actions of the robots that asked are chosen.

A hook that a piece does not need is the base class's no-op, so a controller with no pieces is
exactly the paper's planner.
"""

from __future__ import annotations

from dataclasses import dataclass

from typing import Any

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.located import Located, target_distances


@dataclass
class Period:
    """One control period of one controller call: what the pieces read and write (rows = robots)."""

    states: NDArray[np.float64]
    """Observations (B × k: x, y, then theta and steer where the type has them)."""
    targets: NDArray[np.float64]
    """Target (x, y) per robot (B × 2, NaN = no target)."""
    nodes: NDArray[np.int64]
    """Each robot's graph node (B,)."""
    action_mask: NDArray[np.integer] | None
    """The gate's mask (B × n_env_actions, 1 = permitted), None = everything permitted."""
    has_target: NDArray[np.bool_]
    """Robots with a target (B,)."""
    arrived: NDArray[np.bool_]
    """Robots with a target that count as there (B,): they stop."""
    actions: NDArray[np.int64]
    """The env action each robot is sent (B,), ``stop`` until something decides otherwise."""
    coasting: NDArray[np.bool_]
    """Arrived robots that keep moving this period (B,)."""
    where: Located | None = None
    """The robots' and targets' nodes and cells, discretised once for every piece (set by ``CMLController.act``)."""

    @property
    def active(self) -> NDArray[np.bool_]:
        """Robots still on their way: a target, not arrived."""
        return self.has_target & ~self.arrived

    @property
    def distances(self) -> NDArray[np.float64]:
        """Each robot's distance (m) to its target (B,; NaN without one), from ``where`` when the controller set it."""
        return self.where.distances if self.where is not None else target_distances(self.states, self.targets)


class Decision:
    """The robots that ask the CML this period, with their latent states.

    ``latent`` may be given as a function of no arguments that returns it: it is then computed when a piece
    or the planner first reads it (with the paper's one-hot read-out the planner embeds the nodes itself,
    and a tank's pieces never read it: the gather is skipped)."""

    def __init__(self, rows: NDArray[np.int64], goals: Any, latent: Any, scores: Any = None) -> None:
        self.rows = rows
        """Their rows in the period (K,)."""
        self.goals = goals
        """s* per row (K × dim), or goal sets (K × G × dim)."""
        self._latent = latent
        self.scores = scores
        """The planner's ungated scores of every code (K × n_codes), once a piece asked for them: the
        planner then gates these instead of computing them again (the lookahead is most of a tank's step)."""

    @property
    def latent(self) -> Any:
        """s = W_q o per row (K × dim)."""
        if callable(self._latent):
            self._latent = self._latent()
        return self._latent


class Piece:
    """A departure from the paper's planner; override only the hooks it needs (module docstring)."""

    def reset(self) -> None:
        """Forget every robot's memory (a new episode)."""

    def start(self, period: Period) -> None:
        """The period begins (every call)."""

    def ask(self, period: Period, rows: NDArray[np.int64]) -> NDArray[np.int64]:
        """Of the active ``rows``, those that ask the CML now."""
        return rows

    def restrict(self, period: Period, decision: Decision,
                 mask: NDArray[np.integer] | None) -> NDArray[np.integer] | None:
        """The mask (K × n_env_actions, None = all permitted) the asking robots plan under."""
        return mask

    def finish(self, period: Period, rows: NDArray[np.int64]) -> None:
        """The actions of ``rows`` (those that asked, maybe none) are in ``period.actions``."""


def grow_rows(owner: object, n: int, fills: dict[str, object]) -> None:
    """Extend each per-robot array of ``owner`` named in ``fills`` to ``n`` rows, new rows set to
    its fill value: a piece's memory grows with the highest robot index it has been asked about."""
    for name, fill in fills.items():
        rows = getattr(owner, name)
        extra = n - len(rows)
        if extra > 0:
            setattr(owner, name, np.concatenate([rows, np.full((extra, *rows.shape[1:]), fill, dtype=rows.dtype)]))
