"""The target observation of an agent, as the source paper builds it.

The CML plans from the current observation towards a target observation. Only (x, y) are
targets; every other component (heading, velocities, steering) is masked to the agent's current
value, so the planner is asked to change position and nothing else.

The observation layout is passed in as component names (e.g. ``("x", "y", "theta", "v",
"omega")``, the ``observation`` of an agent type in ``nlswarm_mj.agents.SPECS``), because the
task controller does not import the simulator; x and y are found by name.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray


def target_observation(
    current_obs: ArrayLike, target_xy: ArrayLike, components: Sequence[str]
) -> NDArray[np.float64]:
    """The observation an agent should reach: its current one with (x, y) set to the target.

    Args:
        current_obs: the agent's observation, shape ``(..., D)`` with D = len(components);
            a batch of agents works alike.
        target_xy: the target (x, y) (m), shape ``(..., 2)``. A NaN target (the object agent,
            which has none) leaves the current observation as it is: its goal is to stay.
        components: names of the D observation components, in order; must include "x" and "y".

    Returns:
        A new float array, the shape of ``current_obs``.

    Raises:
        ValueError: the layout lacks "x" or "y", or the shapes do not match it.
    """
    components = tuple(components)
    missing = [name for name in ("x", "y") if name not in components]
    if missing:
        raise ValueError(
            f"the observation layout {components} has no {' or '.join(missing)} component"
        )
    obs = np.array(current_obs, dtype=float)
    target = np.asarray(target_xy, dtype=float)
    if obs.shape[-1:] != (len(components),):
        raise ValueError(
            f"current_obs has shape {obs.shape}; its last axis must have the "
            f"{len(components)} components {components}"
        )
    if target.shape != obs.shape[:-1] + (2,):
        raise ValueError(
            f"target_xy has shape {target.shape}; expected {obs.shape[:-1] + (2,)} "
            "to match current_obs"
        )
    has_target = ~np.isnan(target).any(axis=-1)
    xy = [components.index("x"), components.index("y")]
    obs[..., xy] = np.where(has_target[..., None], target, obs[..., xy])
    return obs
