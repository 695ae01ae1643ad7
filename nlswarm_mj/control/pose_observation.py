"""A pose code of graph nodes: the centre's position and heading as a real vector, for ``cml.EncodedCML``.

Table I's robots observe their pose; this code is that observation at a node's centre, scaled so
that the latent distances the planner compares are in units of cells: (x / cell, y / cell) and,
for robots with a heading, k (cos θ, sin θ) with k chosen so that adjacent heading bins lie
``heading_weight`` cells apart (chord 2 k sin(π / n_headings)). The weight is the one free choice:
how many cells of detour one heading bin of misalignment is worth (0.5–2 worked for bicycles,
bench/results/controllers-findings.md).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.control.discretise import Discretiser


def pose_features(disc: Discretiser, heading_weight: float = 1.0) -> NDArray[np.float32]:
    """(n_features, n_nodes): x / cell, y / cell, then k cos θ, k sin θ where nodes have a heading.

    Raises:
        ValueError: heading_weight not > 0.
    """
    if not heading_weight > 0:
        raise ValueError(f"heading_weight must be > 0 cells per heading bin, got {heading_weight!r}")
    centres = disc.centres()
    rows = [centres[:, 0] / disc.cell_size, centres[:, 1] / disc.cell_size]
    if disc.agent_type != "holonomic":
        k = heading_weight / (2.0 * np.sin(np.pi / disc.n_headings))
        rows += [k * np.cos(centres[:, 2]), k * np.sin(centres[:, 2])]
    return np.stack(rows).astype(np.float32)
