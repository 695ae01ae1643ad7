"""Simulator backends behind the PettingZoo shim, chosen by name."""

from __future__ import annotations

from nlswarm_mj.sim.backends.base import Backend, StepReport
from nlswarm_mj.sim.world import WorldConfig

BACKENDS: tuple[str, ...] = ("mujoco", "kinematic")
"""Backend names ``make_backend`` accepts: MuJoCo physics (default of the env) and the kinematic baseline."""


def make_backend(config: WorldConfig, backend: str) -> Backend:
    """Build the simulator named ``backend`` for ``config``.

    The MuJoCo backend is imported only when asked for, so the kinematic baseline works (and
    imports fast) without compiling any model.

    Raises:
        ValueError: an unknown backend name.
    """
    if backend == "mujoco":
        from nlswarm_mj.sim.backends.mujoco_backend import MujocoBackend

        return MujocoBackend(config)
    if backend == "kinematic":
        from nlswarm_mj.sim.backends.kinematic import KinematicBackend

        return KinematicBackend(config)
    raise ValueError(
        f"unknown backend {backend!r}; allowed: {', '.join(repr(b) for b in BACKENDS)}"
    )


__all__ = ["BACKENDS", "Backend", "StepReport", "make_backend"]
