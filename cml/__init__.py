"""The Cognitive Map Learner: model, replay buffer, training, planning, reference planners, checkpoints.

numpy/torch only: the simulator side (discretising poses into nodes, collecting transitions,
running episodes) lives in the bridge that calls this API.

The names below load on first use (PEP 562), so ``import cml.edge`` — the numpy-only controller
for an edge board — does not pull torch in through this package's init.
"""

from importlib import import_module

_HOMES = {
    "CognitiveMapLearner": "cml.model",
    "Planner": "cml.planner",
    "action_successors": "cml.planner",
    "ReplayBuffer": "cml.replay",
}

__all__ = ["CognitiveMapLearner", "Planner", "ReplayBuffer", "action_successors"]


def __getattr__(name: str):
    if name not in _HOMES:
        raise AttributeError(f"module 'cml' has no attribute {name!r}")
    return getattr(import_module(_HOMES[name]), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
