"""The simulators: the PettingZoo env over MuJoCo physics or the kinematic baseline, lidar gating,
the MJCF swarm composed from ``models/``, and the rendering helpers.

Layer rule: ``sim`` imports ``models`` and the robot specs (``nlswarm_mj.agents``), never
``control`` or ``app``.
"""
