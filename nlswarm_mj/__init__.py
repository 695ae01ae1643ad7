"""nlswarm_mj: the swarm robots — simulators, the CML controller, and the application around them.

Three layers, each a subpackage (``docs/architecture.md`` has the rules and a test checks them):

- ``nlswarm_mj.sim``: the PettingZoo env over MuJoCo physics or the kinematic baseline;
- ``nlswarm_mj.control``: the CML as a robot controller (arrays in, actions out; no simulator);
- ``nlswarm_mj.app``: episodes, training and evaluation drivers, figures, video, the CLI.

``nlswarm_mj.agents`` holds the robot specs of the paper's Table I that ``sim`` and ``control``
share. ``nlswarm_mj.env(**kwargs)`` gives the AEC env and ``nlswarm_mj.parallel_env(**kwargs)``
the parallel one (``nlswarm_mj/sim/env.py`` documents agents, spaces and arguments; import the
classes with ``from nlswarm_mj.sim.env import SwarmEnv``).
"""

from nlswarm_mj.sim.env import env, parallel_env

__all__ = ["env", "parallel_env"]
