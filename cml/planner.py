"""Planning options on top of the CML that keep it a CML: k-step latent lookahead, revisit suppression.

The paper's planner is greedy: the action with the largest utility u = W_vᵀ (s* − s) wins. It loops
where the learned map is locally wrong, and it cannot plan "turn, then drive" for robots whose
forward depends on the heading (docs/cml.md, pitfalls). Two options, both off by default so that
``Planner(model)`` is exactly :meth:`CognitiveMapLearner.act`:

* **Lookahead** (``lookahead=k > 1``): imagine every action sequence of length k in latent space,
  ŝ_j = s + Σ_{i≤j} W_v a_i (eq. 2 chained), score it by the closest it comes to the goal,
  max_j −‖s* − ŝ_j‖², and take the first action of the best one. The first action must be
  permitted by the mask; later ones only need to be able to follow it (``successors``, which
  :func:`action_successors` learns from the same transitions, e.g. after "turn left from heading 2"
  only heading-3 codes follow). Scores need no d-dimensional rollout per agent: with r = s* − s,
  ‖r − Σv‖² = ‖r‖² − 2 Σ u_{a_i} + ‖Σv‖², i.e. the utilities of eq. 5 plus a per-sequence constant
  from the Gram matrix W_vᵀ W_v.
* **Revisit suppression** (``revisit_memory=M > 0``): each agent remembers its last M
  (node, action) decisions. Back at a node it occupied within them, it rules out the actions it
  already took there, unless nothing else is permitted (then the least repeated one). This breaks
  greedy loops and blocked-move repetitions without any map beyond the CML. The memory of an agent
  is cleared when its goal changes, or by :meth:`Planner.reset`.

Speed at swarm scale. For node goals and one-hot states (the common case: no ``states``, goals as
node indices) on the CPU, utilities and lookahead scores are gathers from the cached table
W_qᵀ W_v (``cml.utility_table``); an agent whose winner that float64 computation cannot certify
against the float32 reference's rounding is decided by the reference itself, so the actions are
those of the reference computation (``utility_table=False``), ties included.
"""

from __future__ import annotations

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray

from cml.model import CognitiveMapLearner, GoalLike, require_permitted, winner_take_all
from cml.utility_table import UtilityTable, certain_winners


def action_successors(
    nodes: ArrayLike, actions: ArrayLike, next_nodes: ArrayLike, n_actions: int, min_fraction: float = 0.0
) -> NDArray[np.bool_]:
    """Which action codes were seen to be usable right after which, learned from transitions.

    ``follows[a, b]`` is True when at least ``min_fraction`` of the transitions with action a
    (and at least one) ended at a node from which action b was taken in the data. For
    heading-conditioned codes this recovers "after a turn, the next heading's codes", so lookahead
    does not imagine impossible sequences. Physics makes rare outcomes (a drive that slips into the
    next heading bin); with ``min_fraction`` = 0 each of them lets lookahead imagine a free turn,
    so noisy data needs a threshold (e.g. 0.05).

    Returns:
        bool array (n_actions, n_actions).

    Raises:
        ValueError: min_fraction outside [0, 1).
    """
    if not 0.0 <= min_fraction < 1.0:
        raise ValueError(f"min_fraction must be in [0, 1), got {min_fraction!r}")
    n, a, m = (np.asarray(v, dtype=np.int64).ravel() for v in (nodes, actions, next_nodes))
    n_nodes = int(max(n.max(initial=0), m.max(initial=0))) + 1
    used_at = np.zeros((n_nodes, n_actions), dtype=bool)
    used_at[n, a] = True
    counts = np.zeros((n_actions, n_actions), dtype=np.int64)
    np.add.at(counts, a, used_at[m].astype(np.int64))
    taken = np.bincount(a, minlength=n_actions)[:, None]
    return (counts > 0) & (counts >= min_fraction * taken)


class Planner:
    """Chooses one action per agent for a whole swarm, with optional lookahead and revisit memory.

    Args:
        model: the trained CML.
        lookahead: sequence length k >= 1 imagined in latent space (1 = the paper's greedy eq. 5).
        revisit_memory: decisions each agent remembers, M >= 0 (0 = off).
        successors: bool (n_actions, n_actions), which action may follow which in a lookahead
            sequence (e.g. from :func:`action_successors`); None = any.
        utility_table: plan node goals from the cached utility table (same actions, faster; the
            module docstring); False = always the float32 reference computation.

    Raises:
        ValueError: lookahead < 1, revisit_memory < 0, or successors of the wrong shape.
    """

    def __init__(
        self,
        model: CognitiveMapLearner,
        *,
        lookahead: int = 1,
        revisit_memory: int = 0,
        successors: ArrayLike | None = None,
        utility_table: bool = True,
    ) -> None:
        if lookahead < 1:
            raise ValueError(f"lookahead must be >= 1, got {lookahead}")
        if revisit_memory < 0:
            raise ValueError(f"revisit_memory must be >= 0, got {revisit_memory}")
        self.model = model
        self.lookahead = int(lookahead)
        self.revisit_memory = int(revisit_memory)
        n_a = model.n_actions
        follows = np.ones((n_a, n_a), bool) if successors is None else np.asarray(successors, bool)
        if follows.shape != (n_a, n_a):
            raise ValueError(f"successors must have shape ({n_a}, {n_a}), got {follows.shape}")
        self._sequences = _sequences(follows, self.lookahead).to(model.device)  # (n_seq, k)
        self.utility_table = bool(utility_table)
        self._table = UtilityTable(model)
        # per-agent memory, rows indexed by agent id; grown on demand
        self._memory_nodes = torch.empty(0, self.revisit_memory, dtype=torch.long)  # −1 = empty
        self._memory_actions = torch.empty(0, self.revisit_memory, dtype=torch.long)
        self._steps = torch.empty(0, dtype=torch.long)  # decisions since the agent's last reset
        self._goals: torch.Tensor | None = None  # (agents, key) the goals, as given, of the memory

    def reset(self, agents: ArrayLike | None = None) -> None:
        """Forget the visit memory of the given agent ids (all when None), e.g. at a new episode."""
        if agents is None:
            self._memory_nodes = self._memory_nodes[:0]
            self._memory_actions = self._memory_actions[:0]
            self._steps, self._goals = self._steps[:0], None
            return
        idx = torch.as_tensor(np.asarray(agents, dtype=np.int64)).to(self._steps.device)
        idx = idx[idx < len(self._steps)]
        self._memory_nodes[idx] = -1
        self._steps[idx] = 0

    def act(
        self,
        nodes: ArrayLike | torch.Tensor,
        goals: GoalLike,
        mask: ArrayLike | torch.Tensor | None = None,
        agents: ArrayLike | None = None,
        states: torch.Tensor | None = None,
        scores: torch.Tensor | None = None,
    ) -> NDArray[np.int64]:
        """One action per agent, like :meth:`CognitiveMapLearner.act`, with this planner's options.

        Args:
            nodes, goals, mask: as for :meth:`CognitiveMapLearner.act`; ``goals`` may also be a
                float tensor of goal sets (B, G, dim), any member of which is the goal (scored by
                the nearest, see :meth:`_set_scores`).
            agents: distinct agent ids of the rows (B,), so the revisit memory follows each agent
                when only some agents are asked (e.g. those not yet arrived); None = 0 … B − 1.
            states: latent states s (B, dim) to plan from instead of the nodes' embeddings, e.g.
                s = W_q o for a population-coded o spread over neighbouring nodes (eq. 1 with a
                soft observation); the nodes still key the revisit memory.
            scores: this call's ungated scores (B, n_actions), already computed by :meth:`_scores` on
                the same nodes, goals and states (a controller piece asked for them first); None = compute.

        Raises:
            ValueError: as for :meth:`CognitiveMapLearner.act`, or repeated/negative agent ids.
        """
        model = self.model
        node_t = model.node_indices(nodes)
        goal_set = isinstance(goals, torch.Tensor) and goals.ndim == 3
        if goal_set and goals.shape[::2] != (len(node_t), model.dim):
            raise ValueError(f"goal sets must have shape ({len(node_t)}, k, {model.dim}), got {tuple(goals.shape)}")
        from_table = self._table_applies(goals, states)
        if from_table:
            goal_nodes = model.goal_node_indices(goals, len(node_t))
        else:
            goal_states = goals.to(model.W_q.dtype) if goal_set else model.goal_states(goals, len(node_t))
        permitted = model.gate(mask, len(node_t))
        if self.revisit_memory:
            ids = self._agent_ids(agents, len(node_t))
            goal_key = torch.as_tensor(goals, device=model.device).reshape(len(node_t), -1).float()
            self._start_memory(ids, goal_key)
            permitted = self._least_repeated(ids, node_t, permitted)
        if from_table:
            actions = self._table_winners(node_t, goal_nodes, permitted)
        else:
            actions = winner_take_all(self._scores(node_t, goal_states, states) if scores is None else scores, permitted)
        if self.revisit_memory:
            self._remember(ids, node_t, torch.as_tensor(actions, device=model.device))
        return actions

    def _table_applies(self, goals: GoalLike, states: torch.Tensor | None) -> bool:
        """Node goals, one-hot states, CPU weights: the utility table holds every score."""
        if not self.utility_table or states is not None or self.model.device.type != "cpu":
            return False
        return np.ndim(goals) < 2

    def _table_winners(self, nodes: torch.Tensor, goals: torch.Tensor, permitted: torch.Tensor) -> NDArray[np.int64]:
        """The reference's winners: from the table where its margin is certain, else recomputed."""
        allowed = permitted.numpy()
        if not allowed.any(axis=1).all():
            require_permitted(permitted)  # raises, naming the agents
        sequences = None if self.lookahead == 1 else self._sequences.numpy()
        scores, bound = self._table.scores(nodes.numpy(), goals.numpy(), sequences)
        actions, certain = certain_winners(scores, bound, allowed)
        unsure = np.flatnonzero(~certain)
        if len(unsure):
            # a float32 matmul of one row takes another kernel than one of two or more (whose rows
            # agree with any larger batch): keep the batch size class of this call
            rows = np.repeat(unsure, 2) if len(unsure) == 1 and len(nodes) > 1 else unsure
            idx = torch.as_tensor(rows)
            w_q = self.model.W_q  # index_select: the tensor embed gives (same values, same strides), faster
            s, goal_states = (w_q.index_select(1, n[idx]).T for n in (nodes, goals))
            reference = winner_take_all(self._scores(nodes[idx], goal_states, s), permitted[idx])
            actions[unsure] = reference[:: len(rows) // len(unsure)]
        return actions

    def _scores(
        self, nodes: torch.Tensor, goal_states: torch.Tensor, states: torch.Tensor | None = None
    ) -> torch.Tensor:
        """(B, n_actions): eq. 5 for k = 1; the best imagined closeness to the goal for k > 1."""
        model = self.model
        s = model.embed(nodes) if states is None else states
        if goal_states.ndim == 3:
            return self._set_scores(s, goal_states)
        u = (goal_states - s) @ model.W_v  # eq. 5
        if self.lookahead == 1:
            return u
        seq = self._sequences
        gram = model.W_v.T @ model.W_v
        # ‖Σ_{i≤j} v_{a_i}‖² for every prefix j of every sequence
        pair = gram[seq[:, :, None], seq[:, None, :]]  # (n_seq, k, k)
        prefix_norm2 = pair.cumsum(1).cumsum(2).diagonal(dim1=1, dim2=2)  # (n_seq, k)
        prefix_utility = u[:, seq].cumsum(dim=2)  # (B, n_seq, k)
        closeness = (2 * prefix_utility - prefix_norm2).amax(dim=2)  # −‖r − Σv‖² + ‖r‖²
        best = torch.full_like(u, -torch.inf)
        first = seq[:, 0].expand(len(u), -1)
        return best.scatter_reduce(1, first, closeness, reduce="amax")

    def _set_scores(self, s: torch.Tensor, goal_sets: torch.Tensor) -> torch.Tensor:
        """(B, n_actions) for goal sets (B, G, dim): the best imagined closeness to the *nearest* member.

        A goal that is a set of nodes (every heading of the target cell) is reached at any of
        them, so a sequence is scored by max_j max_g −‖s*_g − ŝ_j‖², not by its distance to their
        mean: near the target a turn then no longer looks like progress (the mean of a ring of
        headings lies off every heading), which is what made greedy tanks spin. The same Gram
        trick as for one goal, with ‖r_g‖² kept since it differs between members; k = 1 scores
        single actions the same way.
        """
        model = self.model
        r = goal_sets - s[:, None, :]  # (B, G, dim)
        u = r @ model.W_v  # eq. 5 per member, (B, G, n_actions)
        r2 = (r * r).sum(dim=2)  # (B, G)
        seq = self._sequences
        gram = model.W_v.T @ model.W_v
        pair = gram[seq[:, :, None], seq[:, None, :]]
        prefix_norm2 = pair.cumsum(1).cumsum(2).diagonal(dim1=1, dim2=2)  # (n_seq, k)
        prefix_utility = u[:, :, seq].cumsum(dim=3)  # (B, G, n_seq, k)
        closeness = (2 * prefix_utility - prefix_norm2 - r2[:, :, None, None]).amax(dim=3).amax(dim=1)
        best = torch.full((len(s), model.n_actions), -torch.inf, device=s.device, dtype=s.dtype)
        first = seq[:, 0].expand(len(s), -1)
        return best.scatter_reduce(1, first, closeness, reduce="amax")

    def _agent_ids(self, agents: ArrayLike | None, batch: int) -> torch.Tensor:
        device = self.model.device
        if agents is None:
            return torch.arange(batch, device=device)
        ids = torch.as_tensor(np.asarray(agents, dtype=np.int64), device=device).reshape(-1)
        if len(ids) != batch or (ids < 0).any() or len(torch.unique(ids)) != batch:
            raise ValueError(
                f"agents must be {batch} distinct ids >= 0, got {np.asarray(agents).tolist()}"
            )
        return ids

    def _start_memory(self, ids: torch.Tensor, goal_key: torch.Tensor) -> None:
        """Grow the memory to hold ``ids``; clear agents whose goal (as given: nodes or s*) changed."""
        device = self.model.device
        if self._goals is not None and self._goals.shape[1] != goal_key.shape[1]:
            self.reset()  # goals switched between nodes and embeddings: a new task for everyone
        known = len(self._steps)
        grow = max(int(ids.max()) + 1 - known, 0)
        if grow or self._goals is None:
            fill = torch.full((grow, self.revisit_memory), -1, dtype=torch.long, device=device)
            self._memory_nodes = torch.cat([self._memory_nodes.to(device), fill])
            self._memory_actions = torch.cat(
                [self._memory_actions.to(device), torch.zeros_like(fill)]
            )
            self._steps = torch.cat(
                [self._steps.to(device), torch.zeros(grow, dtype=torch.long, device=device)]
            )
            old = torch.full((known, goal_key.shape[1]), torch.nan, device=device)
            if self._goals is not None:
                old = self._goals
            self._goals = torch.cat(
                [old, torch.full((grow, goal_key.shape[1]), torch.nan, device=device)]
            )
        changed = ids[
            (self._goals[ids] != goal_key).any(dim=1)
        ]  # NaN: never seen, counts as changed
        self._memory_nodes[changed] = -1
        self._steps[changed] = 0
        self._goals[ids] = goal_key

    def _least_repeated(
        self, ids: torch.Tensor, nodes: torch.Tensor, permitted: torch.Tensor
    ) -> torch.Tensor:
        """Restrict ``permitted`` to the actions each agent repeated least at its current node."""
        here = self._memory_nodes[ids] == nodes[:, None]  # (B, M)
        repeats = torch.zeros(permitted.shape, device=permitted.device)
        repeats.scatter_add_(1, self._memory_actions[ids], here.float())
        repeats = torch.where(permitted, repeats, torch.full_like(repeats, torch.inf))
        fewest = repeats.amin(dim=1, keepdim=True)
        return permitted & (repeats == fewest)

    def _remember(self, ids: torch.Tensor, nodes: torch.Tensor, actions: torch.Tensor) -> None:
        slot = self._steps[ids] % self.revisit_memory
        self._memory_nodes[ids, slot] = nodes
        self._memory_actions[ids, slot] = actions
        self._steps[ids] += 1


def _sequences(follows: NDArray[np.bool_], length: int) -> torch.Tensor:
    """All action sequences of ``length`` whose consecutive actions are allowed by ``follows``."""
    seqs = np.arange(follows.shape[0])[:, None]
    for _ in range(length - 1):
        prefix, nxt = np.nonzero(follows[seqs[:, -1]])
        seqs = np.concatenate([seqs[prefix], nxt[:, None]], axis=1)
    if len(seqs) == 0:
        raise ValueError(f"successors allow no action sequence of length {length}")
    return torch.as_tensor(seqs, dtype=torch.long)
