"""The edge controller file: one safetensors file, numpy only, no code in it is ever run.

Tensors: the learned matrices ``W_q`` (dim, n_states) and ``W_v`` (dim, n_actions) at the file's
precision (int8 with ``W_q.scale``, ``W_v.scale``; ``cml.edge.quantise``), the lookahead's
``successors`` (uint8), and a recorded episode: ``episode.states`` (T, N, k), ``episode.targets``
(T, N, 2), ``episode.masks`` (T, N, n_env_actions, int8; all ones when it ran ungated) and
``episode.actions`` (T, N), the torch controller's actions on those inputs. One metadata entry
``nlswarm_edge`` holds the JSON header:

    {"format": "nlswarm-edge", "format_version": 1, "precision": ..., "model": {dim, n_states, n_actions},
     "controller": {agent_type, arena_size, cell_size, n_headings, n_steer, coding, planner: {...}},
     "episode": {...how it was recorded}, "source": {...}}

Written atomically (temporary file, then ``os.replace``); anything malformed or inconsistent is
refused with :class:`EdgeFileError`, one line saying what.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import safetensors.numpy
from numpy.typing import NDArray

from cml.edge.quantise import PRECISIONS, SCALE_SUFFIX
from cml.safetensors_file import read_tensors, write_atomically

FORMAT, FORMAT_VERSION, METADATA_KEY = "nlswarm-edge", 1, "nlswarm_edge"
MATRICES = ("W_q", "W_v")
EPISODE = ("episode.states", "episode.targets", "episode.masks", "episode.actions")
CONTROLLER_FIELDS = ("agent_type", "arena_size", "cell_size", "n_headings", "n_steer", "coding", "planner")
_DTYPES = {"float32": np.float32, "float16": np.float16, "int8": np.int8}


class EdgeFileError(ValueError):
    """An edge controller file that cannot be used (the message says why, in one line)."""


def write_edge_file(path: str | os.PathLike[str], tensors: dict[str, NDArray], header: dict) -> Path:
    """Write ``tensors`` and the JSON ``header`` (format fields added) atomically to ``path``.

    Raises:
        ValueError: the folder does not exist, or the header is not JSON.
    """
    path = Path(path)
    if not path.parent.is_dir():
        raise ValueError(f"cannot write {str(path)!r}: folder {str(path.parent)!r} does not exist")
    text = json.dumps({"format": FORMAT, "format_version": FORMAT_VERSION, **header}, allow_nan=False)
    blob = safetensors.numpy.save({k: np.ascontiguousarray(v) for k, v in tensors.items()},
                                  metadata={METADATA_KEY: text})
    return write_atomically(path, blob)


def read_edge_file(path: str | os.PathLike[str]) -> tuple[dict[str, NDArray], dict]:
    """The tensors and the header of an edge controller file, checked against each other.

    Raises:
        FileNotFoundError: no such file.
        EdgeFileError: not a readable, consistent edge controller file.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no edge controller file at {path}")
    tensors, raw = read_tensors(path, "numpy", EdgeFileError)
    if METADATA_KEY not in raw:
        raise EdgeFileError(f"{path} is a safetensors file but not an edge controller (no {METADATA_KEY!r} metadata); "
                            f"write one with: nlswarm export --checkpoint CHECKPOINT --out {path.name}")
    try:
        header = json.loads(raw[METADATA_KEY])
    except json.JSONDecodeError as err:
        raise EdgeFileError(f"{path}: the {METADATA_KEY!r} metadata is not valid JSON: {err}") from err
    _check(path, tensors, header)
    return tensors, header


def _check(path: Path, tensors: dict[str, NDArray], header: object) -> None:
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise EdgeFileError(f"{path}: format is not {FORMAT!r}")
    if header.get("format_version") != FORMAT_VERSION:
        raise EdgeFileError(f"{path} has format version {header.get('format_version')!r}; this code reads {FORMAT_VERSION}")
    precision, model, controller = header.get("precision"), header.get("model"), header.get("controller")
    if precision not in PRECISIONS:
        raise EdgeFileError(f"{path}: precision {precision!r} is not one of {', '.join(PRECISIONS)}")
    if not isinstance(model, dict) or not all(isinstance(model.get(k), int) for k in ("dim", "n_states", "n_actions")):
        raise EdgeFileError(f"{path}: the header's model needs whole numbers dim, n_states, n_actions")
    if not isinstance(controller, dict) or any(k not in controller for k in CONTROLLER_FIELDS):
        raise EdgeFileError(f"{path}: the header's controller needs {', '.join(CONTROLLER_FIELDS)}")
    needed = MATRICES + ("successors",) + EPISODE + tuple(m + SCALE_SUFFIX for m in MATRICES if precision == "int8")
    missing = [k for k in needed if k not in tensors]
    if missing:
        raise EdgeFileError(f"{path} lacks the tensors {missing}")
    dim, n_a = model["dim"], model["n_actions"]
    shapes = {"W_q": (dim, model["n_states"]), "W_v": (dim, n_a), "successors": (n_a, n_a)}
    shapes.update({m + SCALE_SUFFIX: (dim,) for m in MATRICES if precision == "int8"})
    for key, shape in shapes.items():
        if tensors[key].shape != shape:
            raise EdgeFileError(f"{path}: {key} has shape {tensors[key].shape}, the header's model needs {shape}")
    for key in MATRICES:
        if tensors[key].dtype != _DTYPES[precision]:
            raise EdgeFileError(f"{path}: {key} is {tensors[key].dtype}, the header says {precision}")
        if not np.isfinite(tensors[key].astype(np.float32)).all():
            raise EdgeFileError(f"{path}: {key} holds NaN or inf values")
    states, targets, masks, actions = (tensors[k] for k in EPISODE)
    steps_agents = actions.shape
    if actions.ndim != 2 or states.shape[:2] != steps_agents or targets.shape != (*steps_agents, 2) \
            or masks.shape[:2] != steps_agents or states.ndim != 3 or masks.ndim != 3:
        raise EdgeFileError(f"{path}: the recorded episode's arrays disagree in shape: states {states.shape}, "
                            f"targets {targets.shape}, masks {masks.shape}, actions {actions.shape}")
    if actions.size and (actions.min() < 0 or actions.max() >= masks.shape[2]):
        raise EdgeFileError(f"{path}: recorded actions outside 0..{masks.shape[2] - 1}")
