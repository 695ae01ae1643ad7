"""A factored population code of graph nodes: one active unit per position column, row and heading bin.

The CML's observation of a node (eq. 1, s = W_q o) is one-hot in the source paper, so each of the
20 × 20 × 8 = 3200 tank nodes learns its embedding alone, and the map converges like diffusion
(slowly: tens of thousands of minibatches). Here o has one unit for the node's x column, one for
its y row, one for its heading bin (and one for its steering bin where the node has one), so
s = W_f o is a sum of learned per-factor vectors and every transition teaches all the nodes that
share its column, row or heading. This is the right inductive bias for a floor that looks the same
everywhere: "one cell east" is one vector wherever the robot is. ``cml.PopulationCML`` learns W_f
with the paper's eqs. 3 and 4 applied to this o.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.discretise import Discretiser

OBSERVATIONS: tuple[str, ...] = ("onehot", "factored", "pose")
"""How nodes are observed by the CML during training: one-hot (the paper), this factored code, or
the pose code of ``nlswarm_mj.control.pose_observation`` under a fixed encoding (``cml.EncodedCML``)."""


def factored_features(disc: Discretiser) -> NDArray[np.float32]:
    """(n_features, n_nodes) 0/1 code: x column, y row, then heading and steering bins where present."""
    nodes = np.arange(disc.n_nodes)
    steer = nodes % disc.n_steer
    rest = nodes // disc.n_steer
    heading = rest % disc.n_headings
    cell = rest // disc.n_headings
    factors = [(cell % disc.n_side, disc.n_side), (cell // disc.n_side, disc.n_side),
               (heading, disc.n_headings), (steer, disc.n_steer)]
    blocks = [np.arange(size)[:, None] == index[None, :] for index, size in factors if size > 1]
    return np.concatenate(blocks).astype(np.float32)
