"""nlswarm_mj: the swarm robots — simulators, the CML controller, and the application around them.

Three layers, each a subpackage (``docs/architecture.md`` has the rules and a test checks them):

- ``nlswarm_mj.sim``: the PettingZoo env over MuJoCo physics or the kinematic baseline;
- ``nlswarm_mj.control``: the CML as a robot controller (arrays in, actions out; no simulator);
- ``nlswarm_mj.app``: episodes, training and evaluation drivers, figures, video, the CLI.

``nlswarm_mj.agents`` holds the robot specs of the paper's Table I that ``sim`` and ``control``
share. ``nlswarm_mj.env(**kwargs)`` gives the AEC env and ``nlswarm_mj.parallel_env(**kwargs)``
the parallel one (``nlswarm_mj/sim/env.py`` documents agents, spaces and arguments; import the
classes with ``from nlswarm_mj.sim.env import SwarmEnv``); ``nlswarm_mj.batched_env(num_envs=B, ...)``
steps B swarms at once for learning (``nlswarm_mj/sim/batched_env.py`` documents it). Each loads
the simulator on first use, so ``nlswarm_mj.control`` imports without MuJoCo or PettingZoo (a
controller on an edge board).
"""

__all__ = ["batched_env", "env", "parallel_env"]

_HOMES = {"env": "nlswarm_mj.sim.env", "parallel_env": "nlswarm_mj.sim.env", "batched_env": "nlswarm_mj.sim.batched_env"}


def __getattr__(name: str):
    if name not in _HOMES:
        raise AttributeError(f"module 'nlswarm_mj' has no attribute {name!r}")
    from importlib import import_module

    return getattr(import_module(_HOMES[name]), name)
