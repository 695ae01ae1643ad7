"""An edge controller file loaded as a working controller, and the replay that checks it.

The controller is the app's own ``CMLController`` (discretiser, action coding, every planner piece
and the shipped ``PlannerOptions``) over :class:`~cml.edge.model.EdgeCML` and
:class:`~cml.edge.planner.EdgePlanner`: the same code as ``nlswarm run``/``evaluate`` with numpy
matrices, so nothing here imports torch, the simulator or the app (the one exception to the rule
that ``cml`` never imports ``nlswarm_mj``: ``cml.edge`` imports ``nlswarm_mj.control``,
docs/architecture.md).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from cml.edge.file import EPISODE, MATRICES, EdgeFileError, read_edge_file
from cml.edge.model import EdgeCML
from cml.edge.planner import EdgePlanner
from cml.edge.quantise import dequantise, stored_bytes
from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.control.controller import CMLController, PlannerOptions
from nlswarm_mj.control.discretise import Discretiser


@dataclass
class EdgeRuntime:
    """A loaded edge controller file."""

    controller: CMLController
    header: dict
    episode: dict[str, NDArray]
    """The recorded episode, keyed ``states``, ``targets``, ``masks``, ``actions``."""
    matrix_bytes: int
    """Bytes W_q and W_v (with int8 scales) take as stored."""


@dataclass
class Replay:
    """How the edge controller did on the recorded episode."""

    agreement: float
    """Share of (step, robot) actions equal to the recorded torch controller's."""
    step_ms: list[float] = field(repr=False)
    """Wall time of each control step (all robots), ms."""

    def summary(self) -> dict[str, float]:
        return {"agreement": self.agreement, "median_ms_per_step": float(np.median(self.step_ms)),
                "p99_ms_per_step": float(np.percentile(self.step_ms, 99))}


def load_edge(path: str | os.PathLike[str], matrices: dict[str, NDArray] | None = None) -> EdgeRuntime:
    """Build the controller of an edge file (``matrices`` replaces the stored W_q/W_v, e.g. to test the check).

    Raises:
        FileNotFoundError: no such file.
        EdgeFileError: a malformed file, or one whose settings do not fit its matrices.
    """
    tensors, header = read_edge_file(path)
    c = header["controller"]
    weights = matrices or {m: dequantise(m, tensors, header["precision"]) for m in MATRICES}
    try:
        coding = ActionCoding(c["coding"], Discretiser(c["agent_type"], c["arena_size"], c["cell_size"],
                                                       c["n_headings"], c["n_steer"]))
        controller = CMLController(EdgeCML(weights["W_q"], weights["W_v"]), coding, PlannerOptions(**c["planner"]),
                                   tensors["successors"].astype(bool), planner=EdgePlanner)
    except (TypeError, ValueError, KeyError) as err:
        raise EdgeFileError(f"{path}: the controller settings do not fit its matrices: {err}") from err
    episode = {k.removeprefix("episode."): tensors[k] for k in EPISODE}
    return EdgeRuntime(controller, header, episode, stored_bytes(tensors, MATRICES))


def replay(runtime: EdgeRuntime) -> Replay:
    """Feed the recorded inputs step by step (memory cleared first) and compare the actions."""
    c, e = runtime.controller, runtime.episode
    c.reset()
    same, times = 0, []
    for states, targets, masks, recorded in zip(e["states"], e["targets"], e["masks"], e["actions"]):
        start = time.perf_counter()
        actions = c.act(states, targets, masks)
        times.append((time.perf_counter() - start) * 1e3)
        same += int((actions == recorded).sum())
    return Replay(same / max(e["actions"].size, 1), times)
