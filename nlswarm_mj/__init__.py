"""nlswarm_mj: the swarm robots — simulators, the CML controller, and the application around them.

Three layers, each a subpackage (``docs/architecture.md`` has the rules and a test checks them):

- ``nlswarm_mj.sim``: the PettingZoo env over MuJoCo physics or the kinematic baseline;
- ``nlswarm_mj.control``: the CML as a robot controller (arrays in, actions out; no simulator);
- ``nlswarm_mj.app``: episodes, training and evaluation drivers, figures, video, the CLI.

``nlswarm_mj.agents`` holds the robot specs of the paper's Table I that ``sim`` and ``control``
share. ``nlswarm_mj.env(**kwargs)`` gives the AEC env and ``nlswarm_mj.parallel_env(**kwargs)``
the parallel one (``nlswarm_mj/sim/env.py`` documents agents, spaces and arguments; import the
classes with ``from nlswarm_mj.sim.env import SwarmEnv``). ``nlswarm_mj.batched_env(num_envs=B, ...)``
steps B swarms at once for learning (``nlswarm_mj/sim/batched_env.py`` documents it).
"""

from nlswarm_mj.sim.env import env, parallel_env



def batched_env(*args, **kwargs):
    """B kinematic swarms stepped at once (``nlswarm_mj.sim.batched_env.batched_env``; imported on first use)."""
    from nlswarm_mj.sim.batched_env import batched_env as make

    return make(*args, **kwargs)


__all__ = ["batched_env", "env", "parallel_env"]
