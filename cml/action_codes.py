"""Heading-conditioned action codes: one CML action column per (heading bin, environment action).

A CML action adds one fixed vector in latent space, so "forward" cannot mean north when facing
north and east when facing east (RESEARCH.md). Giving every heading bin its own copy of each
environment action fixes that: code = heading_bin * n_env_actions + env_action. The CML stays
agnostic (it just has more columns); the mask lets each agent use only its current heading's
codes, further restricted by the environment's own mask (lidar gating).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def encode(
    heading_bins: ArrayLike, env_actions: ArrayLike, n_env_actions: int
) -> NDArray[np.int64]:
    """CML action codes of (heading bin, env action) pairs, e.g. for the replay buffer."""
    h, a = np.asarray(heading_bins, dtype=np.int64), np.asarray(env_actions, dtype=np.int64)
    if (a < 0).any() or (a >= n_env_actions).any():
        raise ValueError(
            f"env actions must be in [0, {n_env_actions}), got {np.unique(a).tolist()}"
        )
    if (h < 0).any():
        raise ValueError(f"heading bins must be >= 0, got {np.unique(h).tolist()}")
    return h * n_env_actions + a


def decode(codes: ArrayLike, n_env_actions: int) -> NDArray[np.int64]:
    """The environment action of each CML code (what the simulator is told to do)."""
    return np.asarray(codes, dtype=np.int64) % n_env_actions


def expand_mask(
    env_mask: ArrayLike, heading_bins: ArrayLike, n_heading_bins: int
) -> NDArray[np.int8]:
    """The CML mask (B, n_heading_bins * n_env_actions): only the agent's heading's codes, env-gated.

    Args:
        env_mask: (B, n_env_actions), nonzero = permitted by the environment (lidar gating).
        heading_bins: (B,) current heading bin of each agent, in [0, n_heading_bins).
        n_heading_bins: number of heading bins.
    """
    m = np.asarray(env_mask) != 0
    h = np.asarray(heading_bins, dtype=np.int64)
    if m.ndim != 2 or h.shape != (m.shape[0],):
        raise ValueError(
            f"env_mask must be (B, n) and heading_bins (B,), got {m.shape} and {h.shape}"
        )
    if (h < 0).any() or (h >= n_heading_bins).any():
        raise ValueError(
            f"heading bins must be in [0, {n_heading_bins}), got {np.unique(h).tolist()}"
        )
    out = np.zeros((m.shape[0], n_heading_bins, m.shape[1]), dtype=np.int8)
    out[np.arange(m.shape[0]), h] = m
    return out.reshape(m.shape[0], -1)
