"""A CML whose observations are population codes of the node, not one-hot vectors.

The source paper's CML takes observation vectors o (eq. 1, s = W_q o). With one-hot nodes every
node's embedding is learned on its own, so a 20×20×8 lattice (3200 nodes) converges like a slow
diffusion: tens of thousands of minibatches. A population code shares columns between nodes:
node n's observation is a fixed feature vector F[:, n] (e.g. one active unit per position row,
per position column and per heading bin), so s = W_f F[:, n] and every transition teaches the
columns of all nodes that share its features. The rules are the paper's, applied to o:

    s = W_f o                 (eq. 1)     ΔW_f = λ_q (ŝ' − s') o'ᵀ    (eq. 4)

W_v and eqs. 2, 3, 5 are unchanged. ``W_q = W_f F`` (dim × n_nodes) is kept up to date lazily, so
everything written for the one-hot CML (planner, controller, checkpoints) works on this model as
it is: a saved checkpoint holds that W_q and loads as a plain :class:`CognitiveMapLearner` that
plans identically.

Choices: feature columns are scaled to unit Euclidean norm, so one transition moves s' by exactly
λ_q (ŝ' − s') as the one-hot rule does (normalised LMS); corrections to a feature column are
summed over the minibatch and divided by how many of the batch's o' use that feature (the
one-hot model's per-column mean).
"""

from __future__ import annotations

import numpy as np
import torch
from numpy.typing import ArrayLike

from cml.model import CognitiveMapLearner, _column_means


class PopulationCML(CognitiveMapLearner):
    """A CML over graph nodes whose observation of node n is the feature vector ``features[:, n]``.

    Args:
        features: (n_features, n_nodes) non-negative feature code of every node; each node needs
            at least one non-zero feature. Columns are scaled to unit norm.
        n_actions, dim, lr_q, lr_v, seed, device, normalise_actions: as for
            :class:`CognitiveMapLearner`.

    Raises:
        ValueError: features not 2-D, negative or non-finite, or a node with no feature.
    """

    def __init__(
        self,
        features: ArrayLike,
        n_actions: int,
        dim: int = 512,
        lr_q: float = 0.1,
        lr_v: float = 0.1,
        *,
        seed: int,
        device: str | torch.device = "cpu",
        normalise_actions: bool = True,
    ) -> None:
        f = torch.as_tensor(np.asarray(features, dtype=np.float32))
        if f.ndim != 2 or not torch.isfinite(f).all() or (f < 0).any():
            raise ValueError(f"features must be a finite non-negative (n_features, n_nodes) array, got shape {tuple(f.shape)}")
        norms = f.norm(dim=0)
        if (norms == 0).any():
            empty = torch.nonzero(norms == 0).flatten()[:5].tolist()
            raise ValueError(f"nodes {empty} have no active feature; every node needs one")
        self._W_q_cache: torch.Tensor | None = None
        super().__init__(
            f.shape[1], n_actions, dim, lr_q, lr_v, seed=seed, device=device, normalise_actions=normalise_actions
        )
        self.features = (f / norms).to(self.device)
        """(n_features, n_nodes) unit-norm observation of every node."""
        generator = torch.Generator(device="cpu").manual_seed(self.seed + 1)
        self.W_f = (0.1 * torch.randn(self.dim, f.shape[0], generator=generator)).to(self.device)
        """(dim, n_features) the learned embedding of the features: s = W_f o."""
        self._W_q_cache = None

    @property
    def W_q(self) -> torch.Tensor:  # noqa: N802 (the paper's name)
        """(dim, n_nodes) embedding of every node, W_f F (recomputed after an update)."""
        if self._W_q_cache is None:
            self._W_q_cache = self.W_f @ self.features
        return self._W_q_cache

    @W_q.setter
    def W_q(self, value: torch.Tensor) -> None:  # noqa: N802
        # the base constructor assigns a random W_q before W_f exists; W_f defines it afterwards
        if hasattr(self, "W_f"):
            raise AttributeError("PopulationCML.W_q is W_f @ features; set W_f (load_state_dict) instead")
        self._W_q_cache = None

    def update(
        self,
        nodes: ArrayLike | torch.Tensor,
        actions: ArrayLike | torch.Tensor,
        next_nodes: ArrayLike | torch.Tensor,
    ) -> float:
        """Eqs. 3 and 4 on population-coded observations (see the module docstring)."""
        o, a, o_next = self.batch_indices(nodes, actions, next_nodes)
        f_now, f_next = self.features[:, o], self.features[:, o_next]  # (n_features, B)
        s_next = (self.W_f @ f_next).T
        error = s_next - ((self.W_f @ f_now).T + self.W_v[:, a].T)  # s' − ŝ', (B, dim)
        columns, mean = _column_means(error, a)
        self.W_v[:, columns] += self.lr_v * mean  # eq. 3
        used = (f_next > 0).float().sum(dim=1).clamp_min(1.0)  # samples per feature column
        self.W_f += self.lr_q * ((-error).T @ f_next.T) / used  # eq. 4 with o' a population code
        self._normalise(columns)
        self._W_q_cache = None
        return float(error.norm(dim=1).mean())

    def state_dict(self) -> dict[str, torch.Tensor]:
        """W_q (= W_f F), W_v and W_f; a plain CML loads the first two and plans the same."""
        return {**super().state_dict(), "W_f": self.W_f.detach().clone()}

    def load_state_dict(self, weights: dict[str, torch.Tensor]) -> None:
        """Restore W_f and W_v (W_q follows from W_f)."""
        if "W_f" not in weights or tuple(weights["W_f"].shape) != tuple(self.W_f.shape):
            raise ValueError(f"a PopulationCML needs W_f of shape {tuple(self.W_f.shape)}")
        if tuple(weights.get("W_v", torch.empty(0)).shape) != tuple(self.W_v.shape):
            raise ValueError(f"a PopulationCML needs W_v of shape {tuple(self.W_v.shape)}")
        self.W_f = weights["W_f"].detach().to(self.device, torch.float32).clone()
        self.W_v = weights["W_v"].detach().to(self.device, torch.float32).clone()
        self._W_q_cache = None
