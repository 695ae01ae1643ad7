"""The CML controller on an edge board: numpy only, never torch.

``nlswarm export`` writes an edge file (``cml.edge.file``): the learned matrices at float32, float16
or int8 (``cml.edge.quantise``), the planner's settings and a recorded episode with the torch
controller's actions. :func:`load_edge` builds the same controller the app runs from it, over a numpy
CML (:class:`EdgeCML`) and planner (:class:`EdgePlanner`); :func:`replay` checks its actions
against the recorded ones. ``python -m cml.edge FILE --bench`` does both and reports speed and memory.
"""

from cml.edge.file import EdgeFileError, read_edge_file, write_edge_file
from cml.edge.model import EdgeCML
from cml.edge.planner import EdgePlanner
from cml.edge.quantise import PRECISIONS, dequantise, quantise
from cml.edge.runtime import EdgeRuntime, Replay, load_edge, replay

__all__ = ["PRECISIONS", "EdgeCML", "EdgeFileError", "EdgePlanner", "EdgeRuntime", "Replay", "dequantise",
           "load_edge", "quantise", "read_edge_file", "replay", "write_edge_file"]
