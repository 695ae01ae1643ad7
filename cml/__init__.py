"""The Cognitive Map Learner: model, replay buffer, training, planning, reference planners, checkpoints.

numpy/torch only: the simulator side (discretising poses into nodes, collecting transitions,
running episodes) lives in the bridge that calls this API.
"""

from cml.model import CognitiveMapLearner
from cml.planner import Planner, action_successors
from cml.replay import ReplayBuffer

__all__ = ["CognitiveMapLearner", "Planner", "ReplayBuffer", "action_successors"]
