"""``cml.Planner`` in numpy: eq. 5 gated, winner-take-all, with k-step lookahead and revisit memory.

Same interface and arithmetic as the torch planner (``cml/planner.py`` explains both options), so a
``CMLController`` built with it takes the same actions; the edge replay checks that on a recorded
episode. What depends only on the matrices is computed once here: the prefix norms ‖Σ_{i≤j} v_{a_i}‖²
of every imagined sequence, and the sequences' prefix tree: the sequences are generated in order
of their prefixes, so the k-step sequences share their (k−1)-step prefixes (a tank's 576 sequences of
3 codes have 96 distinct 2-code prefixes and 16 first codes). Scoring walks that tree: each prefix's
utility sum is one float32 addition to its parent's (the additions ``cumsum`` makes, in its order),
and each prefix is scored once, not once per sequence (a third of the old elementwise work for the tank).
The closeness 2 Σu − ‖Σv‖² − ‖s* − s‖² is maximised over each first code's prefixes, level by level, as
Σu − ‖Σv‖²/2 (one subtraction per prefix; the prefixes of one first code are one contiguous run at every
level, so one ``maximum.reduceat`` per level), and doubled and offset once per first code at the end.
That is the same float32 number: doubling and halving are exact, and subtracting one offset from every
prefix of a column keeps their order (rounding is monotonic), so the max commutes with both.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cml.edge.model import EdgeCML
from cml.edge.revisit_memory import RevisitMemory
from nlswarm_mj.control.row_memo import RowMemo


class EdgePlanner:
    """One action per agent for a whole swarm (``cml.Planner``'s options and methods, numpy).

    Raises:
        ValueError: lookahead < 1, revisit_memory < 0, successors of the wrong shape or none allowed.
    """

    def __init__(self, model: EdgeCML, *, lookahead: int = 1, revisit_memory: int = 0,
                 successors: ArrayLike | None = None) -> None:
        if lookahead < 1 or revisit_memory < 0:
            raise ValueError(f"need lookahead >= 1 and revisit_memory >= 0, got {lookahead}, {revisit_memory}")
        n_a = model.n_actions
        follows = np.ones((n_a, n_a), bool) if successors is None else np.asarray(successors, bool)
        if follows.shape != (n_a, n_a):
            raise ValueError(f"successors must have shape ({n_a}, {n_a}), got {follows.shape}")
        self.model, self.lookahead, self.revisit_memory = model, int(lookahead), int(revisit_memory)
        seq = np.arange(n_a)[:, None]
        for _ in range(self.lookahead - 1):  # extend every sequence by each code that may follow its last
            last, nxt = np.nonzero(follows[seq[:, -1]])
            seq = np.concatenate([seq[last], nxt[:, None]], axis=1)
        if len(seq) == 0:
            raise ValueError(f"successors allow no action sequence of length {lookahead}")
        self._seq = seq
        gram = model.W_v.T @ model.W_v
        pair = gram[seq[:, :, None], seq[:, None, :]]
        self._prefix_norm2 = pair.cumsum(1).cumsum(2).diagonal(axis1=1, axis2=2)  # (n_seq, k)
        self._levels = _prefix_tree(seq, self._prefix_norm2)
        """Per prefix length j + 1: the prefixes' last codes, half their prefix norms (a column), the index of each
        one's parent prefix (None at the first level) and where each first code's run of prefixes starts."""
        self._firsts = self._levels[0][0]
        self._every_first = np.array_equal(self._firsts, np.arange(n_a))
        self._walk = _flat_walk(self._levels)
        """The tree as one array of prefixes, level after level: (every prefix's last code, half its norm (a column),
        per level after the first its rows and its parents' rows, where each level's run of each first code starts)."""
        self.reset()

    def reset(self, agents: ArrayLike | None = None) -> None:
        """Forget the visit memory of the given agent ids (all when None)."""
        if agents is None:
            self._memory = RevisitMemory(self.revisit_memory)
            self._kept_scores = RowMemo()
            """Each (node, goal set)'s scores this episode (``nlswarm_mj.control.row_memo``: a tank asks again at
            nodes it has asked at; the scores depend on the node and the goal set alone)."""
            return
        self._memory.reset(np.asarray(agents, dtype=np.int64).reshape(-1).tolist())

    def act(self, nodes: ArrayLike, goals: ArrayLike, mask: ArrayLike | None = None,
            agents: ArrayLike | None = None, states: ArrayLike | None = None,
            scores: NDArray[np.float32] | None = None) -> NDArray[np.int64]:
        """As ``cml.Planner.act``: goals are nodes (B,), s* (B, dim) or goal sets (B, G, dim); ``scores`` as there."""
        model = self.model
        node = model.node_indices(nodes)
        goals = np.asarray(goals)
        goal_set = goals.ndim == 3
        if goal_set and (goals.shape[0], goals.shape[2]) != (len(node), model.dim):
            raise ValueError(f"goal sets must have shape ({len(node)}, k, {model.dim}), got {goals.shape}")
        goal_states = goals.astype(np.float32, copy=False) if goal_set else model.goal_states(goals, len(node))
        permitted = model.gate(mask, len(node))
        scores = self._scores(node, goal_states, states) if scores is None else scores
        if self.revisit_memory:
            ids, listed = self._agent_ids(agents, len(node)), node.tolist()
            self._memory.start(ids, goals.reshape(len(node), -1).astype(np.float32, copy=False))
            permitted = self._memory.least_repeated(ids, listed, permitted)
        rows = [k for k, row in enumerate(permitted.tolist()) if not any(row)]  # a few rows: no numpy reduction
        if rows:
            raise ValueError(f"agents {rows[:10]} have no permitted action in the mask; at least one is needed")
        actions = np.where(permitted, scores, -np.inf).argmax(axis=1).astype(np.int64)
        if self.revisit_memory:
            self._memory.record(ids, listed, actions.tolist())
        return actions

    def _scores(self, nodes: NDArray[np.int64], goal_states: NDArray[np.float32],
                states: NDArray[np.float32] | None = None) -> NDArray[np.float32]:
        """(B, n_actions): eq. 5 for k = 1; the best imagined closeness (to the nearest member of a goal set).

        Goal sets with the one-hot read-out: a (node, goal set) scored before in this episode is not imagined
        again (its row of the batch is each row's own: the product is one (G, dim) block per row)."""
        if goal_states.ndim == 3 and states is None:
            return self._kept_scores.rows(nodes.tolist(), goal_states,
                                          lambda rows: self._imagine(nodes[rows], goal_states[rows]))
        return self._imagine(nodes, goal_states, states)

    def _imagine(self, nodes: NDArray[np.int64], goal_states: NDArray[np.float32],
                 states: NDArray[np.float32] | None = None) -> NDArray[np.float32]:
        """:meth:`_scores`, every row imagined."""
        s = self.model.embed(nodes) if states is None else states
        if goal_states.ndim == 3:
            r = goal_states - s[:, None, :]  # (B, G, dim)
            u = r @ self.model.W_v  # (B, G, n_actions)
            offset = (r * r).sum(axis=2).reshape(-1)  # (B·G,)
        else:
            u = ((goal_states - s) @ self.model.W_v)[:, None, :]  # eq. 5, one member
            if self.lookahead == 1:
                return u[:, 0]
            offset = 0.0
        # the prefixes as rows, the (agent, member) pairs as columns: gathers of whole rows (``take`` along axis 0
        # was 4x faster than indexing the last axis of a (B, G, n) array). Σ_{i≤j} u_{a_i} per distinct prefix:
        # the same float32 additions as cumsum along the sequence, in its order (each level's prefix is its
        # parent's sum plus its last code's u, written in place over that u); the max over the prefixes,
        # sequences and members is exact in any order. Every level in one array: one gather of the codes' u, one
        # subtraction of the half norms and one reduction to the levels' first-code runs for all levels at once
        batch, members = u.shape[:2]
        lasts, half_norm2, links, runs = self._walk
        prefix = np.take(u.reshape(batch * members, -1).T, lasts, axis=0)  # (n_prefixes, B·G): each prefix's step
        for rows, parents in links:
            here = prefix[rows]  # a view: the level's steps, then its sums
            np.add(np.take(prefix, parents, axis=0), here, out=here)
        prefix -= half_norm2  # (2 Σu − ‖Σv‖²) / 2, exactly
        half_best = np.maximum.reduceat(prefix, runs, axis=0).reshape(self.lookahead, len(self._firsts), -1).max(axis=0)
        closeness = 2 * half_best
        closeness -= offset
        nearest = closeness.reshape(-1, batch, members).max(axis=2).T  # the nearest member
        if self._every_first:  # every code starts a sequence (the tank's): the scores are the nearest members'
            return nearest
        best = np.full((batch, self.model.n_actions), -np.inf, dtype=closeness.dtype)
        best[:, self._firsts] = nearest
        return best

    def _agent_ids(self, agents: ArrayLike | None, batch: int) -> list[int]:
        if agents is None:
            return list(range(batch))
        ids = np.asarray(agents, dtype=np.int64).reshape(-1)
        listed = ids.tolist()  # a handful of ids: a set checks them in less time than bincount or unique
        if len(ids) != batch or (batch and (min(listed) < 0 or len(set(listed)) < batch)):
            raise ValueError(f"agents must be {batch} distinct ids >= 0, got {np.asarray(agents).tolist()}")
        return listed


def _prefix_tree(seq: NDArray[np.int64], prefix_norm2: NDArray[np.float32]) -> list[tuple]:
    """Per prefix length j + 1 of the sequences ``seq`` (n_seq, k), sorted by prefix: (last code, half the prefix
    norm, parent index into level j − 1, where each first code's run of prefixes starts), the last two None at
    j = 0; the norms as a column (n_prefixes, 1), for the prefixes-as-rows layout of ``EdgePlanner._scores``."""
    levels, parents = [], None
    for j in range(seq.shape[1]):
        keep = np.ones(len(seq), bool)
        keep[1:] = (seq[1:, : j + 1] != seq[:-1, : j + 1]).any(axis=1)  # first sequence of each distinct prefix
        first = np.flatnonzero(keep)
        parent = None if parents is None else np.searchsorted(parents, first, side="right") - 1
        root = seq[first, 0]
        runs = None if j == 0 else np.flatnonzero(np.r_[True, root[1:] != root[:-1]])
        half = np.ascontiguousarray(prefix_norm2[first, j, None]) * np.float32(0.5)  # exact: a power of two
        levels.append((np.ascontiguousarray(seq[first, j]), half, parent, runs))
        parents = first
    return levels


def _flat_walk(levels: list[tuple]) -> tuple:
    """The prefix tree of ``_prefix_tree`` as one array of prefixes, level after level: every prefix's last code
    and half norm (a column), per level after the first (its rows as a slice, its parents' rows in the array), and
    where each first code's run starts at every level (a first-level prefix is its own run), for one
    ``maximum.reduceat`` to (levels × first codes) rows."""
    starts = np.cumsum([0] + [len(last) for last, *_ in levels])
    links = [(slice(starts[j], starts[j + 1]), starts[j - 1] + parent)
             for j, (_, _, parent, _) in enumerate(levels) if parent is not None]
    runs = np.concatenate([starts[j] + (np.arange(len(last)) if r is None else r)
                           for j, (last, _, _, r) in enumerate(levels)])
    return (np.concatenate([last for last, *_ in levels]), np.concatenate([half for _, half, *_ in levels]),
            links, runs)
