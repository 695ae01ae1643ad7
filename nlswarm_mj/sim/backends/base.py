"""The contract between the PettingZoo shim and a simulator backend (MuJoCo or kinematic).

A backend simulates all agents at once, vectorised; it knows nothing of PettingZoo,
language, targets' meaning or the CML. The shim in ``nlswarm_mj/sim/env.py`` wraps any backend,
so both simulators offer the same API and can be compared.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.sim.world import WorldConfig


CAMERAS = ("top", "perspective")
"""The views a render may ask for: straight down (every backend), or from the side at an angle
(the MuJoCo backend, whose robots have bodies, wheels and shadows to see)."""


@dataclass
class StepReport:
    """Diagnostics of one control period."""

    collisions: NDArray[np.int32]
    """Per agent: 1 if it touched a wall, obstacle or another agent during this period."""
    warnings: list[str] = field(default_factory=list)
    """Simulator warnings raised during this period (MuJoCo's mjWARN_*, NaN states)."""
    diverged: bool = False
    """True when the state became non-finite or the physics reported instability."""


class Backend(Protocol):
    """What a simulator offers the shim. Arrays are indexed by agent 0..N-1."""

    config: WorldConfig

    def reset(self, rng: np.random.Generator, poses: NDArray[np.float64] | None = None) -> None:
        """Place the robots: at ``poses`` (N×3: x, y, theta) or, if None, at random free poses from ``rng``."""

    def step(self, actions: NDArray[np.int64]) -> StepReport:
        """Apply one discrete action per agent for one control period (config.control_dt)."""

    def observations(self) -> list[NDArray[np.float32]]:
        """One observation per agent, components as ``agents.SPECS[type].observation``."""

    def poses(self) -> NDArray[np.float64]:
        """N×3 array of x, y (m) and heading theta (rad, in [-pi, pi))."""

    def lidar(self) -> NDArray[np.float64]:
        """N×R ranges (m) of the rangefinder rays, ray r at body angle 2*pi*r/R; no hit reads lidar_range."""

    def render(
        self,
        width: int,
        height: int,
        targets: NDArray[np.float64] | None = None,
        trails: list[NDArray[np.float64]] | None = None,
        camera: str = "top",
    ) -> NDArray[np.uint8]:
        """A frame (H×W×3 uint8) seen from ``camera`` (one of :data:`CAMERAS`; a backend that
        cannot draw a view refuses it with a ValueError): agents coloured by type and labelled
        with their index, optional target markers (N×2, NaN rows skipped) and trails (one K×2
        array per agent)."""

    def close(self) -> None:
        """Free renderer and simulator resources."""
