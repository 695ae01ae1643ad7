"""The CML as a robot controller: arrays in (states, targets, action masks), actions out.

Discretisation to graph nodes, action codes, observation codes and the planner pieces (hold,
commit, detour, unstick, ...). Layer rule: ``control`` imports ``cml`` and the robot specs
(``nlswarm_mj.agents``), never ``sim`` or ``app``, so it runs on a robot without a simulator.
"""
