"""The Cognitive Map Learner (Stöckl, Yang & Maass, Nature Communications 2024), equations in order.

A CML learns two matrices from (observation, action, next observation) triples:

    s   = W_q o                       (eq. 1)  embed an observation
    ŝ'  = s + W_v a                   (eq. 2)  predict the next state: an action adds a vector
    ΔW_v = λ_v (s' − ŝ') aᵀ           (eq. 3)  move the action vector towards what happened
    ΔW_q = λ_q (ŝ' − s') o'ᵀ          (eq. 4)  move the next state's embedding towards the prediction
    u   = W_vᵀ (s* − s)               (eq. 5)  utility of each action for reaching the goal s*

and plans by gating u with the permitted actions and taking the winner (winner-take-all).

Observations here are one-hot graph nodes (the simulator's discretiser turns a pose into a node),
so ``W_q o`` is the column ``W_q[:, node]`` and eq. 4 changes only the next node's column.

The model knows nothing of robots: it has ``n_actions`` columns, and a mask restricts which columns
each agent may use. A caller may use a larger action code than its environment's, e.g.
heading-conditioned codes ``heading_bin * n_env_actions + env_action``, so that "forward" facing
north and "forward" facing east get their own vectors (docs/cml.md, pitfalls: a single fixed vector cannot
encode a heading-dependent forward or a turn).

Choices the paper leaves open, made here:

* **Aggregation per minibatch.** All triples of a minibatch use the weights from before the update.
  Their corrections to a column are *summed* (as ``index_add_`` does; never ``x[idx] += v``, which
  keeps only one of the repeated indices) and then divided by the number of times that column
  occurs in the batch. So a column seen k times moves by λ times the mean of its k corrections:
  the step size of one sequential update, whatever the batch size. Plain sums would take k·λ steps
  and overshoot (diverge) once k·λ > 2; overwriting would drop k − 1 samples. Only the columns a
  batch hits are touched (and re-normalised), so an update costs O(batch × dim).
* **Normalisation of W_v.** With ``normalise_actions=True`` every action column of W_v is scaled to
  unit Euclidean norm at initialisation and after every update (the notebook's option). Utilities
  (eq. 5) then compare actions by direction only, so frequent actions cannot win by length. Columns
  of W_q are never normalised; their scale adapts to the unit-length steps.
* **Init.** W_q ~ N(0, 0.1²) (standard deviation 0.1), W_v ~ N(0, 1), drawn from a
  ``torch.Generator`` seeded with ``seed`` on the CPU, then moved to ``device``, so the same seed
  gives the same weights on every device.
* **Ties and gating.** Forbidden actions get utility −inf (never ×0: when all utilities are negative
  a multiplied-out action would win). Ties go to the lowest action index (``argmax``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray

GoalLike = ArrayLike | torch.Tensor
"""A goal per agent: node indices, shape (B,), or goal embeddings s*, shape (B, dim)."""


class CognitiveMapLearner:
    """Learns a latent map of a graph from transitions and plans on it, for many agents at once.

    Args:
        n_states: number of graph nodes (length of the one-hot observation), >= 1.
        n_actions: number of action codes (columns of W_v), >= 1.
        dim: latent dimension d.
        lr_q: λ_q of eq. 4.
        lr_v: λ_v of eq. 3.
        seed: seed of the initial weights.
        device: torch device of the weights and of all computations ("cpu", "cuda", ...).
        normalise_actions: keep W_v's action columns at unit norm (see the module docstring).

    Raises:
        ValueError: a size is not a positive whole number or a learning rate is outside (0, 1].
    """

    def __init__(
        self,
        n_states: int,
        n_actions: int,
        dim: int = 512,
        lr_q: float = 0.1,
        lr_v: float = 0.1,
        *,
        seed: int,
        device: str | torch.device = "cpu",
        normalise_actions: bool = True,
    ) -> None:
        for name, value in (("n_states", n_states), ("n_actions", n_actions), ("dim", dim)):
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name} must be a whole number >= 1, got {value!r}")
        for name, value in (("lr_q", lr_q), ("lr_v", lr_v)):
            if not 0.0 < float(value) <= 1.0:
                raise ValueError(f"{name} must be in (0, 1], got {value!r}")
        self.n_states = int(n_states)
        self.n_actions = int(n_actions)
        self.dim = int(dim)
        self.lr_q = float(lr_q)
        self.lr_v = float(lr_v)
        self.seed = int(seed)
        self.normalise_actions = bool(normalise_actions)
        self.device = torch.device(device)

        generator = torch.Generator(device="cpu").manual_seed(self.seed)
        w_q = 0.1 * torch.randn(self.dim, self.n_states, generator=generator)
        w_v = torch.randn(self.dim, self.n_actions, generator=generator)
        self.W_q: torch.Tensor = w_q.to(self.device)
        """Embedding matrix, shape (dim, n_states): column n is the latent state of node n."""
        self.W_v: torch.Tensor = w_v.to(self.device)
        """Action matrix, shape (dim, n_actions): column a is the latent step of action a."""
        self._normalise()

    # ---- eq. 1: s = W_q o ------------------------------------------------------------------------
    def embed(self, nodes: ArrayLike | torch.Tensor) -> torch.Tensor:
        """Latent states s = W_q o of one-hot observations, shape (B, dim) for B nodes."""
        return self.W_q[:, self.node_indices(nodes)].T

    # ---- eq. 2: ŝ' = s + W_v a -------------------------------------------------------------------
    def predict(
        self, nodes: ArrayLike | torch.Tensor, actions: ArrayLike | torch.Tensor
    ) -> torch.Tensor:
        """Predicted next latent states ŝ' = s + W_v a, shape (B, dim)."""
        return self.embed(nodes) + self.W_v[:, self.action_indices(actions)].T

    # ---- eqs. 3 and 4: the two local delta rules -------------------------------------------------
    def update(
        self,
        nodes: ArrayLike | torch.Tensor,
        actions: ArrayLike | torch.Tensor,
        next_nodes: ArrayLike | torch.Tensor,
    ) -> float:
        """Learn from a minibatch of transitions node --action--> next_node.

        Both rules use the prediction error of the weights before this call; corrections to a
        repeated column are averaged (module docstring).

        Args:
            nodes, actions, next_nodes: int arrays of equal length B >= 1.

        Returns:
            The mean prediction error ‖s' − ŝ'‖ over the batch, before the update.
        """
        o, a, o_next = self.batch_indices(nodes, actions, next_nodes)
        s_next = self.W_q[:, o_next].T
        s_next_predicted = self.W_q[:, o].T + self.W_v[:, a].T
        error = s_next - s_next_predicted  # (B, dim)

        # eq. 3: ΔW_v = λ_v (s' − ŝ') aᵀ, averaged per action column
        columns, mean = _column_means(error, a)
        self.W_v[:, columns] += self.lr_v * mean
        # eq. 4: ΔW_q = λ_q (ŝ' − s') o'ᵀ, averaged per next-node column
        columns_q, mean_q = _column_means(-error, o_next)
        self.W_q[:, columns_q] += self.lr_q * mean_q
        self._normalise(columns)
        return float(error.norm(dim=1).mean())

    def batch_indices(
        self,
        nodes: ArrayLike | torch.Tensor,
        actions: ArrayLike | torch.Tensor,
        next_nodes: ArrayLike | torch.Tensor,
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """A minibatch's (nodes, actions, next_nodes) as checked index tensors of one length >= 1."""
        o, a, o_next = self.node_indices(nodes), self.action_indices(actions), self.node_indices(next_nodes)
        if not (len(o) == len(a) == len(o_next)) or len(o) == 0:
            raise ValueError(
                f"nodes, actions and next_nodes must have the same length >= 1, got {len(o)}, {len(a)}, {len(o_next)}"
            )
        return o, a, o_next

    # ---- eq. 5: u = W_vᵀ (s* − s) ----------------------------------------------------------------
    def utilities(self, nodes: ArrayLike | torch.Tensor, goals: GoalLike) -> torch.Tensor:
        """Utility of every action for every agent, u = W_vᵀ (s* − s), shape (B, n_actions).

        Args:
            nodes: current node of each agent, shape (B,).
            goals: goal node of each agent, shape (B,), or goal embeddings s*, shape (B, dim)
                (e.g. from :meth:`goal_embedding` for a set of acceptable nodes).
        """
        s = self.embed(nodes)
        return (self.goal_states(goals, len(s)) - s) @ self.W_v

    # ---- gate and winner-take-all ----------------------------------------------------------------
    def act(
        self,
        nodes: ArrayLike | torch.Tensor,
        goals: GoalLike,
        mask: ArrayLike | torch.Tensor | None = None,
    ) -> NDArray[np.int64]:
        """The paper's planner: one action per agent, all agents at once.

        Args:
            nodes: current node of each agent, shape (B,).
            goals: goal nodes (B,) or goal embeddings (B, dim).
            mask: permitted actions, shape (B, n_actions), nonzero = permitted (PettingZoo's
                ``action_mask``); None permits all.

        Returns:
            The chosen action code of each agent, shape (B,).

        Raises:
            ValueError: the mask has the wrong shape, or some agent has no permitted action.
        """
        return winner_take_all(
            self.utilities(nodes, goals), self.gate(mask, len(self.node_indices(nodes)))
        )

    # ---- goals -----------------------------------------------------------------------------------
    def goal_embedding(self, node_sets: Sequence[Sequence[int]] | ArrayLike) -> torch.Tensor:
        """Goal states s* for goals that are sets of nodes: the mean embedding of each set.

        Used when several nodes are equally good, e.g. every heading bin of the target cell.

        Args:
            node_sets: one non-empty sequence of node indices per agent; a rectangular int array
                (B, k) is embedded in one vectorised call.

        Returns:
            Shape (B, dim).
        """
        if (
            isinstance(node_sets, (np.ndarray, torch.Tensor))
            and node_sets.ndim == 2
            and node_sets.shape[1] > 0
        ):
            sets = self.node_indices(torch.as_tensor(node_sets).reshape(-1)).reshape(
                node_sets.shape
            )
            return self.W_q[:, sets].mean(dim=2).T
        rows = []
        for i, node_set in enumerate(node_sets):
            if len(node_set) == 0:
                raise ValueError(f"goal node set {i} is empty; each goal needs at least one node")
            rows.append(self.embed(node_set).mean(dim=0))
        if not rows:
            raise ValueError("node_sets is empty; give one set of goal nodes per agent")
        return torch.stack(rows)

    def goal_states(self, goals: GoalLike, batch: int) -> torch.Tensor:
        """s* for each of ``batch`` agents: embeds node goals, passes embeddings through."""
        g = torch.as_tensor(goals, device=self.device)
        if g.ndim == 2 and not g.dtype.is_floating_point:
            raise ValueError(
                "2-D integer goals look like node sets; embed them with goal_embedding first"
            )
        if g.ndim == 2:
            if g.shape != (batch, self.dim):
                raise ValueError(
                    f"goal embeddings must have shape ({batch}, {self.dim}), got {tuple(g.shape)}"
                )
            return g.to(self.W_q.dtype)
        return self.embed(self.goal_node_indices(g, batch))

    def goal_node_indices(self, goals: ArrayLike | torch.Tensor, batch: int) -> torch.Tensor:
        """Checked goal nodes of ``batch`` agents as a long tensor (ValueError if out of range or miscounted)."""
        goal_nodes = self.node_indices(goals)
        if len(goal_nodes) != batch:
            raise ValueError(f"got {len(goal_nodes)} goal nodes for {batch} agents")
        return goal_nodes

    def gate(self, mask: ArrayLike | torch.Tensor | None, batch: int) -> torch.Tensor:
        """The mask as a bool tensor (batch, n_actions), True = permitted; all True for None."""
        if mask is None:
            return torch.ones(batch, self.n_actions, dtype=torch.bool, device=self.device)
        m = torch.as_tensor(
            np.asarray(mask) if not isinstance(mask, torch.Tensor) else mask, device=self.device
        )
        if m.shape != (batch, self.n_actions):
            raise ValueError(
                f"mask must have shape ({batch}, {self.n_actions}), got {tuple(m.shape)}"
            )
        return m != 0

    # ---- weights ---------------------------------------------------------------------------------
    def state_dict(self) -> dict[str, torch.Tensor]:
        """Copies of the weights, keyed as in the paper."""
        return {"W_q": self.W_q.detach().clone(), "W_v": self.W_v.detach().clone()}

    def load_state_dict(self, weights: dict[str, torch.Tensor]) -> None:
        """Replace the weights by copies of ``weights`` (shapes must match)."""
        for name, current in (("W_q", self.W_q), ("W_v", self.W_v)):
            if name not in weights:
                raise ValueError(f"weights lack {name!r}; expected keys W_q and W_v")
            if tuple(weights[name].shape) != tuple(current.shape):
                raise ValueError(
                    f"{name} has shape {tuple(weights[name].shape)}, the model needs {tuple(current.shape)}"
                )
        self.W_q = weights["W_q"].detach().to(self.device, torch.float32).clone()
        self.W_v = weights["W_v"].detach().to(self.device, torch.float32).clone()

    def config(self) -> dict[str, int | float | bool]:
        """The constructor's arguments (without device), enough to rebuild an untrained model."""
        return {
            "n_states": self.n_states,
            "n_actions": self.n_actions,
            "dim": self.dim,
            "lr_q": self.lr_q,
            "lr_v": self.lr_v,
            "seed": self.seed,
            "normalise_actions": self.normalise_actions,
        }

    # ---- internals -------------------------------------------------------------------------------
    def _normalise(self, columns: torch.Tensor | None = None) -> None:
        """Scale the given action columns (all when None) of W_v to unit norm, if enabled."""
        if not self.normalise_actions:
            return
        if columns is None:
            self.W_v /= self.W_v.norm(dim=0, keepdim=True).clamp_min(1e-12)
        else:
            v = self.W_v[:, columns]
            self.W_v[:, columns] = v / v.norm(dim=0, keepdim=True).clamp_min(1e-12)

    def node_indices(self, nodes: ArrayLike | torch.Tensor) -> torch.Tensor:
        """Checked node indices as a long tensor on the model's device (ValueError if out of range)."""
        return _indices(nodes, self.n_states, "node", self.device)

    def action_indices(self, actions: ArrayLike | torch.Tensor) -> torch.Tensor:
        """Checked action codes as a long tensor on the model's device (ValueError if out of range)."""
        return _indices(actions, self.n_actions, "action", self.device)


def _column_means(
    corrections: torch.Tensor, columns: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """The distinct columns hit by a batch, and per column the mean of the corrections aimed at it.

    Returns:
        (distinct column indices (U,), means (dim, U)). Only these columns change, so an update
        costs O(batch × dim), not O(n_columns × dim).
    """
    distinct, which = torch.unique(columns, return_inverse=True)
    # one-hot (U, B) @ (B, dim) sums the repeated rows, like index_add_ (which is far slower on
    # CPU for small batches), never overwriting them as ``x[idx] += v`` would
    hits = (which[None, :] == torch.arange(len(distinct), device=columns.device)[:, None]).to(
        corrections.dtype
    )
    total = hits @ corrections
    return distinct, (total / hits.sum(dim=1, keepdim=True)).T


def winner_take_all(scores: torch.Tensor, permitted: torch.Tensor) -> NDArray[np.int64]:
    """Per row, the index of the best permitted score; forbidden entries count as −inf.

    Raises:
        ValueError: some row has no permitted entry (names the rows).
    """
    require_permitted(permitted)
    gated = torch.where(permitted, scores, torch.full_like(scores, -torch.inf))
    return gated.argmax(dim=1).cpu().numpy().astype(np.int64)


def require_permitted(permitted: torch.Tensor) -> None:
    """Raise ValueError naming the rows of ``permitted`` (B, n_actions) that permit nothing."""
    none_permitted = ~permitted.any(dim=1)
    if bool(none_permitted.any()):
        rows = torch.nonzero(none_permitted).flatten().tolist()
        raise ValueError(
            f"agents {rows[:10]} have no permitted action in the mask; at least one is needed"
        )


def _indices(
    values: ArrayLike | torch.Tensor, size: int, what: str, device: torch.device
) -> torch.Tensor:
    """Validate integer indices in [0, size) and return them as a 1-D long tensor on ``device``."""
    t = values if isinstance(values, torch.Tensor) else torch.as_tensor(np.asarray(values))
    t = t.reshape(-1) if t.ndim == 0 else t
    if t.ndim != 1 or (t.numel() and (t.dtype.is_floating_point or t.dtype == torch.bool)):
        raise ValueError(
            f"{what} indices must be a 1-D array of whole numbers, got shape {tuple(t.shape)} {t.dtype}"
        )
    if t.numel() and (int(t.min()) < 0 or int(t.max()) >= size):
        bad = t[(t < 0) | (t >= size)][:5].tolist()
        raise ValueError(f"{what} indices must be in [0, {size}), got {bad}")
    return t.to(device=device, dtype=torch.long)
