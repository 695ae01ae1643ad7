"""Eq. 5 for one-hot nodes as table gathers, with a rounding bound that says when to trust them.

Why. With one-hot observations s = W_q[:, node] and s* = W_q[:, goal], so eq. 5 is
u = W_vᵀ (s* − s) = T[goal] − T[node] with the table T = W_qᵀ W_v (n_states × n_actions). A
1000-agent greedy call then gathers 2 × 1000 rows of n_actions numbers instead of gathering
2 × 1000 columns of W_q (d numbers each, strided: most of the old call's time) and multiplying.
The k-step lookahead scores (``cml.planner``) are the same utilities plus a per-sequence constant
from the Gram matrix W_vᵀ W_v, so they come from the table too.

Same decisions, not merely close ones. The reference (``CognitiveMapLearner.act``, float32)
rounds; the table is float64, so its scores differ from the reference's by at most the
reference's rounding error plus its own (~1e-16, negligible). Per agent that error is bounded by
standard floating-point analysis (a d-term float32 dot product errs by at most γ_d Σ|r_k||v_k| ≤
γ_d ‖r‖ ‖v‖, γ_n = n u / (1 − n u), u = 2⁻²⁴, with ‖r‖ = ‖s* − s‖ ≤ ‖s*‖ + ‖s‖), plus the same
bound for float64's unit roundoff (the table's own error). Where the winner's margin over the runner-up exceeds twice that bound, the reference
picks the same action; every other agent (near-ties, exact ties such as goal = node, rows with
no finite score) is decided by the reference computation itself (``certain`` is False there), so
ties keep the reference's rule (lowest index). Only ``cml.planner.Planner`` uses this.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from numpy.typing import NDArray

from cml.weight_cache import WeightCache

UNIT_ROUNDOFF = 2.0**-24
"""u of float32 (round to nearest)."""
OWN_ERROR = 1.0 + 2.0 * 2.0**-53 / UNIT_ROUNDOFF
"""Widens every float32 bound to cover the float64 table's own rounding (far below 1 % of it)."""


def gamma(n: int) -> float:
    """γ_n = n u / (1 − n u): the relative error bound of n float32 roundings in sequence."""
    return n * UNIT_ROUNDOFF / (1.0 - n * UNIT_ROUNDOFF)


@dataclass(frozen=True)
class Tables:
    """What one set of weights gives the fast path (all float64, on the CPU)."""

    utility: NDArray[np.float64]
    """Tᵀ = W_vᵀ W_q, (n_actions, n_states): u(node → goal) = Tᵀ[:, goal] − Tᵀ[:, node]. Agents run
    along the last axis throughout: numpy reduces over a short first axis far faster than over a
    short last one."""
    node_norm: NDArray[np.float64]
    """‖W_q[:, n]‖ per node (n_states,)."""
    action_norm: float
    """max_a ‖W_v[:, a]‖."""
    gram: NDArray[np.float64]
    """W_vᵀ W_v, (n_actions, n_actions)."""


def build_tables(w_q: torch.Tensor, w_v: torch.Tensor) -> Tables:
    q = w_q.detach().cpu().double()
    v = w_v.detach().cpu().double()
    return Tables(
        utility=(v.T @ q).numpy(),
        node_norm=torch.linalg.vector_norm(q, dim=0).numpy(),
        action_norm=float(torch.linalg.vector_norm(v, dim=0).max()),
        gram=(v.T @ v).numpy(),
    )


class UtilityTable:
    """Eq. 5 and the lookahead scores of a model for node goals, from cached tables (module docstring).

    Args:
        model: the CML (its weights may change: the tables follow them, see ``cml.weight_cache``).
    """

    def __init__(self, model: object) -> None:
        self.model = model
        self.cache: WeightCache[Tables] = WeightCache(model, build_tables)

    def scores(
        self, nodes: NDArray[np.int64], goals: NDArray[np.int64], sequences: NDArray[np.int64] | None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Scores (n_actions, B) of every first action and each agent's error bound (B,) vs float32.

        Args:
            nodes, goals: checked node indices (B,).
            sequences: (n_seq, k) action sequences for the lookahead, None = greedy (eq. 5).

        Returns:
            (scores, bound): the reference's score of each action lies within ``bound`` of
            ``scores`` (−inf where no sequence starts with the action, as in the reference).
        """
        t = self.cache.get()
        u = t.utility[:, goals] - t.utility[:, nodes]  # eq. 5, (n_actions, B)
        reach = (t.node_norm[goals] + t.node_norm[nodes]) * t.action_norm  # ≥ ‖s* − s‖ max‖v‖ ≥ |u|
        d = int(self.model.W_q.shape[0])  # type: ignore[attr-defined]
        u_error = gamma(d + 2) * reach
        if sequences is None:
            return u, OWN_ERROR * u_error
        k = sequences.shape[1]
        pair = t.gram[sequences[:, :, None], sequences[:, None, :]]  # (n_seq, k, k)
        prefix_norm2 = pair.cumsum(1).cumsum(2).diagonal(axis1=1, axis2=2)  # ‖Σ_{i≤j} v‖², (n_seq, k)
        closeness = (2.0 * u[sequences].cumsum(axis=1) - prefix_norm2[:, :, None]).max(axis=1)  # (n_seq, B)
        first = sequences[:, 0]
        order = np.argsort(first, kind="stable")
        starts = np.flatnonzero(np.r_[True, np.diff(first[order]) != 0])
        best = np.full(u.shape, -np.inf)
        best[first[order][starts]] = np.maximum.reduceat(closeness[order], starts, axis=0)
        v2 = t.action_norm**2
        bound = (
            2 * k * u_error  # each of up to k utilities, doubled
            + 2 * gamma(k) * k * reach  # the prefix sums
            + k * k * v2 * (gamma(d) + gamma(2 * k))  # the Gram entries and their sums
            + UNIT_ROUNDOFF * (2 * k * reach + k * k * v2)  # 2 P − N
        )
        return best, OWN_ERROR * bound


def certain_winners(
    scores: NDArray[np.float64], bound: NDArray[np.float64], permitted: NDArray[np.bool_]
) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """Per agent the best permitted action, and whether its margin rules out any other winner.

    Args:
        scores: (n_actions, B), as :meth:`UtilityTable.scores` gives them.
        bound: (B,) the error bound of each agent's scores.
        permitted: (B, n_actions) the gate.

    The reference's winner differs only if some other permitted score is within the two scores'
    errors (2 × ``bound``) of the best one; agents with no finite permitted score are never certain.
    """
    gated = np.where(permitted.T, scores, -np.inf)
    best = gated.argmax(axis=0)  # ties: the lowest index, as torch's argmax (never certain anyway)
    agents = np.arange(gated.shape[1])
    top = gated[best, agents]
    gated[best, agents] = -np.inf
    with np.errstate(invalid="ignore"):  # −inf − (−inf): no finite score, not certain
        margin = top - gated.max(axis=0, initial=-np.inf)
    return best.astype(np.int64), margin > 2.0 * bound
