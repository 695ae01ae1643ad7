"""A CML whose latent space is a fixed random encoding of the observation; only W_v is learned.

With one-hot nodes the CML learns each node's embedding (eq. 4). For a robot that cannot turn in
place (the bicycle) that fails in a measurable way: a steering action held until the node changes
ends sometimes in the next heading bin and sometimes in the next cell, so eq. 4 pulls those
different successors towards one prediction and the map contracts (adjacent cells 0.1–0.3 apart
instead of ~1). Learning W_q on a pose code instead (o = x, y, cos θ, sin θ) finds a degenerate map:
the x column turns anti-parallel to the cos θ column (cosine −0.99), the latent state becomes a
point behind the robot and the heading is lost; with W_v's columns at unit norm, as the paper
keeps them, the heading part shrinks to nothing (a steer moves the robot as far as a drive, so both
can only be one unit long if turning adds no latent distance).

Here eq. 1 is kept with a fixed W_q: s = W_q o = P F[:, n], where F (n_features × n_nodes) encodes
each node's observation (``nlswarm_mj.control.pose_observation``: the centre's x, y and heading) and P is
a random projection with orthonormal columns drawn from ``seed``, i.e. a hyperdimensional encoding
of the observation. Eq. 3 then learns each action code's latent step, unnormalised, so every code
keeps its real length: W_v a converges to the mean displacement that code caused (W_v starts at
zero, not at the paper's N(0, 1), whose columns would be √dim ≈ 16 steps long). Eqs. 2 and 5 and
every planner work on it unchanged; a checkpoint holds W_q and loads as a plain CML.
"""

from __future__ import annotations

import numpy as np
import torch
from numpy.typing import ArrayLike

from cml.model import CognitiveMapLearner, _column_means


class EncodedCML(CognitiveMapLearner):
    """A CML over graph nodes with the fixed embedding W_q = P features (see the module docstring).

    Args:
        features: (n_features, n_nodes) finite real encoding of every node's observation.
        n_actions, dim, lr_v, seed, device, normalise_actions: as for :class:`CognitiveMapLearner`.
        lr_q: accepted so one training config fits every model; unused, W_q is fixed.

    Raises:
        ValueError: features not 2-D or not finite, or more features than latent dimensions.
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
        normalise_actions: bool = False,
    ) -> None:
        f = torch.as_tensor(np.asarray(features, dtype=np.float32))
        if f.ndim != 2 or not torch.isfinite(f).all():
            raise ValueError(f"features must be a finite (n_features, n_nodes) array, got shape {tuple(f.shape)}")
        if f.shape[0] > dim:
            raise ValueError(f"{f.shape[0]} features do not fit a {dim}-dimensional latent space")
        super().__init__(f.shape[1], n_actions, dim, lr_q, lr_v, seed=seed, device=device,
                         normalise_actions=normalise_actions)
        generator = torch.Generator(device="cpu").manual_seed(self.seed + 1)
        projection, _ = torch.linalg.qr(torch.randn(self.dim, f.shape[0], generator=generator))
        self.W_q = (projection @ f).to(self.device)
        if not self.normalise_actions:  # unnormalised, the paper's N(0, 1) init is a step of ~√dim
            self.W_v = torch.zeros_like(self.W_v)  # an action not yet seen is predicted to do nothing

    def update(
        self,
        nodes: ArrayLike | torch.Tensor,
        actions: ArrayLike | torch.Tensor,
        next_nodes: ArrayLike | torch.Tensor,
    ) -> float:
        """Eq. 3 on a minibatch (corrections averaged per action column); W_q stays as it is."""
        o, a, o_next = self.batch_indices(nodes, actions, next_nodes)
        error = self.W_q[:, o_next].T - (self.W_q[:, o].T + self.W_v[:, a].T)  # s' − ŝ'
        columns, mean = _column_means(error, a)
        self.W_v[:, columns] += self.lr_v * mean
        self._normalise(columns)
        return float(error.norm(dim=1).mean())
