"""nlswarm_mj: the swarm simulators (MuJoCo physics, kinematic baseline) behind a PettingZoo API.

``nlswarm_mj.env(**kwargs)`` gives the AEC env, ``nlswarm_mj.parallel_env(**kwargs)`` the
parallel one; the module ``nlswarm_mj/env.py`` documents agents, spaces and arguments (as in
PettingZoo's own packages, the name ``nlswarm_mj.env`` is the function; import classes with
``from nlswarm_mj.env import SwarmEnv``).
"""

from nlswarm_mj.env import env, parallel_env

__all__ = ["env", "parallel_env"]
