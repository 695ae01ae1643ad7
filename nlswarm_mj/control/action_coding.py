"""How the env's discrete actions become the CML's action codes (columns of W_v).

``plain`` is the source paper's coding: one code per env motion action. It cannot express a
heading-dependent "forward" or a turn as one fixed latent vector (docs/cml.md, pitfalls), which is why the
paper's tank agents spun and its bicycles oscillated. ``heading`` conditions the code on the
heading bin of the node the action is taken from: code = heading_bin * n_motion + action, so
"forward while facing east" and "forward while facing north" learn their own vectors. A node
permits only the codes of its own heading bin, so the CML still plans with eq. 5 on W_v alone.

The last env action of every type, ``stop``, is never a code: the CML plans motion; the controller
stops a robot that has reached its goal cell.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nlswarm_mj.agents import SPECS
from nlswarm_mj.control.discretise import Discretiser

CODINGS: tuple[str, ...] = ("plain", "heading")


_FEW = 16
"""Up to this many deciding robots :meth:`ActionCoding.code_mask_or_block` works row by row in Python."""


@dataclass(frozen=True)
class ActionCoding:
    """Maps (node, env action) to a CML action code and back, for one agent type."""

    kind: str
    """``plain`` (the paper) or ``heading`` (heading-conditioned codes)."""
    discretiser: Discretiser
    """The node layout the codes are conditioned on."""

    def __post_init__(self) -> None:
        if self.kind not in CODINGS:
            raise ValueError(f"unknown action coding {self.kind!r}; allowed: {', '.join(CODINGS)}")

    @property
    def n_motion(self) -> int:
        """Env actions the CML plans with: all but the trailing ``stop``."""
        return len(SPECS[self.discretiser.agent_type].actions) - 1

    @property
    def n_groups(self) -> int:
        """How many blocks of codes there are (heading bins for ``heading``, else 1)."""
        return self.discretiser.n_headings if self.kind == "heading" else 1

    @property
    def n_codes(self) -> int:
        """Number of CML action codes (columns of W_v)."""
        return self.n_groups * self.n_motion

    def group(self, nodes: ArrayLike) -> NDArray[np.int64]:
        """The code block of each node: its heading bin for ``heading``, else 0."""
        nodes = np.asarray(nodes, dtype=np.int64)
        if self.kind == "plain":
            return np.zeros_like(nodes)
        d = self.discretiser
        return (nodes if d.n_steer == 1 else nodes // d.n_steer) % d.n_headings  # // 1 of whole numbers: the same

    def codes(self, nodes: ArrayLike, actions: ArrayLike) -> NDArray[np.int64]:
        """Code of env motion action ``actions`` taken at ``nodes``."""
        return self.group(nodes) * self.n_motion + np.asarray(actions, dtype=np.int64)

    def actions(self, codes: ArrayLike) -> NDArray[np.int64]:
        """Env action of each code."""
        return np.asarray(codes, dtype=np.int64) % self.n_motion

    def code_mask(self, nodes: ArrayLike, action_mask: ArrayLike | None = None) -> NDArray[np.bool_]:
        """Permitted codes (B, n_codes): the node's own block, and within it the env's action mask.

        Args:
            nodes: current node per agent, shape (B,).
            action_mask: the env's ``action_mask`` per agent, (B, n_env_actions) with the trailing
                ``stop``; None permits every motion action.
        """
        nodes = np.asarray(nodes, dtype=np.int64)
        return self._in_blocks(nodes, self._motion(nodes, action_mask))

    def code_mask_or_block(self, nodes: ArrayLike,
                           action_mask: ArrayLike | None) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """:meth:`code_mask`, except that a row whose every motion is gated gets its node's whole block, and which
        rows those are (B,): the controller makes them wait, and plans the others (one block built, not two)."""
        nodes = np.asarray(nodes, dtype=np.int64)
        if action_mask is not None and self.kind == "heading" and len(nodes) <= _FEW:
            return self._few_code_mask_or_block(nodes, action_mask)
        motion = self._motion(nodes, action_mask)
        blocked = ~motion.any(axis=1)
        if np.count_nonzero(blocked):
            motion[blocked] = True
        return self._in_blocks(nodes, motion), blocked

    def _few_code_mask_or_block(self, nodes: NDArray[np.int64],
                                action_mask: ArrayLike) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """:meth:`code_mask_or_block` of a few deciding robots (a tank decision has one to three), row by row in
        Python: the same blocks and entries (``!= 0`` is ``astype(bool)``), half the array form's numpy calls."""
        n_motion, d = self.n_motion, self.discretiser
        mask = np.zeros((len(nodes), self.n_codes), dtype=bool)
        blocked = []
        for k, (node, row) in enumerate(zip(nodes.tolist(), np.asarray(action_mask)[:, :n_motion].tolist())):
            block = (node // d.n_steer) % d.n_headings  # :meth:`group`
            free = [value != 0 for value in row]
            blocked.append(not any(free))
            mask[k, block * n_motion:(block + 1) * n_motion] = True if blocked[-1] else free
        return mask, np.array(blocked, dtype=bool)

    def _motion(self, nodes: NDArray[np.int64], action_mask: ArrayLike | None) -> NDArray[np.bool_]:
        """The permitted motion actions (B, n_motion), a new array."""
        if action_mask is None:
            return np.ones((len(nodes), self.n_motion), dtype=bool)
        return np.asarray(action_mask)[:, : self.n_motion].astype(bool)

    def _in_blocks(self, nodes: NDArray[np.int64], motion: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """``motion`` (B, n_motion) placed in each node's block of codes (B, n_codes)."""
        if self.kind == "plain":  # one block: the env's mask (a new array, which the caller may write)
            return motion
        mask = np.zeros((len(nodes), self.n_groups, self.n_motion), dtype=bool)
        mask[np.arange(len(nodes)), self.group(nodes)] = motion
        return mask.reshape(len(nodes), self.n_codes)
