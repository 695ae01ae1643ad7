"""Checkpoints: everything needed to plan again, in one safetensors file that loads without running code.

Layout: the tensors ``W_q`` and ``W_v`` (float32), optional extra tensors of the caller (e.g. the
lookahead's ``successors`` matrix), and one metadata entry ``nlswarm_cml`` holding a JSON string:

    {"format": "nlswarm-cml", "format_version": 1,
     "model": {n_states, n_actions, dim, lr_q, lr_v, seed, normalise_actions},
     "versions": {nlswarm, torch, safetensors, numpy},
     "metadata": {...}}   # the caller's free-form dict: agent type, simulator, discretisation,
                          # action coding, training summary, ...

Files are written atomically (a temporary file in the same folder, then ``os.replace``), so a
crash never leaves half a checkpoint under the final name. Anything wrong with a file —
not safetensors, truncated, another format version, a missing key, a shape that disagrees with
the recorded model — raises :class:`CheckpointError` saying what was wrong.
"""

from __future__ import annotations

import importlib.metadata
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import safetensors
import safetensors.torch
import torch

from cml.model import CognitiveMapLearner
from cml.safetensors_file import read_metadata as read_string_metadata
from cml.safetensors_file import read_tensors, write_atomically

FORMAT = "nlswarm-cml"
FORMAT_VERSION = 1
"""Bump when the layout changes; files of another version are refused, not guessed at."""
METADATA_KEY = "nlswarm_cml"
MODEL_FIELDS = ("n_states", "n_actions", "dim", "lr_q", "lr_v", "seed", "normalise_actions")


class CheckpointError(ValueError):
    """A checkpoint file cannot be used: corrupt, of another format version, or inconsistent."""


@dataclass
class Checkpoint:
    """A loaded checkpoint."""

    model: CognitiveMapLearner
    """The CML with the saved weights."""
    metadata: dict
    """The caller's free-form dict, as saved."""
    versions: dict[str, str]
    """Package versions that wrote the file."""
    tensors: dict[str, torch.Tensor] = field(default_factory=dict)
    """Extra tensors saved with the model (not W_q, W_v)."""


def save_checkpoint(
    path: str | os.PathLike[str],
    model: CognitiveMapLearner,
    metadata: dict | None = None,
    tensors: dict[str, torch.Tensor] | None = None,
) -> Path:
    """Write ``model`` (and the caller's metadata and extra tensors) atomically to ``path``.

    Args:
        path: target file (conventionally ``*.safetensors``); its folder must exist.
        model: the CML to save.
        metadata: JSON-serialisable free-form dict (agent type, simulator, discretisation, ...).
        tensors: extra named tensors to keep alongside (names W_q and W_v are reserved).

    Returns:
        The path written.

    Raises:
        ValueError: metadata is not JSON-serialisable or an extra tensor uses a reserved name.
    """
    path = Path(path)
    extra = dict(tensors or {})
    reserved = {"W_q", "W_v"} & set(extra)
    if reserved:
        raise ValueError(
            f"extra tensor names {sorted(reserved)} are reserved for the model's weights"
        )
    header = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "model": model.config(),
        "versions": _versions(),
        "metadata": metadata or {},
    }
    try:
        header_json = json.dumps(header, allow_nan=False)
    except (TypeError, ValueError) as err:
        raise ValueError(
            f"checkpoint metadata must be JSON-serialisable (no NaN/inf): {err}"
        ) from err
    weights = {name: t.detach().to("cpu").contiguous() for name, t in model.state_dict().items()}
    weights.update({name: t.detach().to("cpu").contiguous() for name, t in extra.items()})
    blob = safetensors.torch.save(weights, metadata={METADATA_KEY: header_json})
    return write_atomically(path, blob)


def load_checkpoint(path: str | os.PathLike[str], device: str | torch.device = "cpu") -> Checkpoint:
    """Read a checkpoint written by :func:`save_checkpoint`; no code in the file is executed.

    Raises:
        FileNotFoundError: there is no such file.
        CheckpointError: the file is not a usable checkpoint (the message says why).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no checkpoint at {path}")
    weights, raw_metadata = read_tensors(path, "pt", CheckpointError)
    header = _header(path, raw_metadata)
    config = header["model"]
    for name, shape in (
        ("W_q", (config["dim"], config["n_states"])),
        ("W_v", (config["dim"], config["n_actions"])),
    ):
        if name not in weights:
            raise CheckpointError(f"{path} lacks the tensor {name!r}; it has {sorted(weights)}")
        if tuple(weights[name].shape) != shape:
            raise CheckpointError(
                f"{path}: {name} has shape {tuple(weights[name].shape)}, but the recorded model "
                f"(dim={config['dim']}, n_states={config['n_states']}, n_actions={config['n_actions']}) needs {shape}"
            )
        if not torch.isfinite(weights[name]).all():
            raise CheckpointError(f"{path}: {name} holds NaN or inf values")
    try:
        model = CognitiveMapLearner(**config, device=device)
    except (TypeError, ValueError) as err:
        raise CheckpointError(f"{path}: the recorded model settings are invalid: {err}") from err
    model.load_state_dict({"W_q": weights.pop("W_q"), "W_v": weights.pop("W_v")})
    return Checkpoint(
        model=model, metadata=header["metadata"], versions=header["versions"], tensors=weights
    )


def read_metadata(path: str | os.PathLike[str]) -> dict:
    """The caller's metadata of a checkpoint (``Checkpoint.metadata``) from its header alone, the
    tensors left unread: enough to tell what kind of controller a file holds, or its settings.

    Raises:
        FileNotFoundError: there is no such file.
        CheckpointError: the file is not a checkpoint's safetensors file (the message says why).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no checkpoint at {path}")
    return _header(path, read_string_metadata(path, CheckpointError))["metadata"]


def _header(path: Path, raw_metadata: dict[str, str]) -> dict:
    """The parsed and checked JSON header of a checkpoint."""
    if METADATA_KEY not in raw_metadata:
        raise CheckpointError(
            f"{path} is a safetensors file but not an nlswarm CML checkpoint (no {METADATA_KEY!r} metadata)"
        )
    try:
        header = json.loads(raw_metadata[METADATA_KEY])
    except json.JSONDecodeError as err:
        raise CheckpointError(
            f"{path}: the {METADATA_KEY!r} metadata is not valid JSON: {err}"
        ) from err
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise CheckpointError(
            f"{path}: format is {header.get('format') if isinstance(header, dict) else header!r}, expected {FORMAT!r}"
        )
    if header.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(
            f"{path} has format version {header.get('format_version')!r}; this code reads version {FORMAT_VERSION}"
        )
    missing = [k for k in ("model", "versions", "metadata") if k not in header]
    missing += [f"model.{k}" for k in MODEL_FIELDS if k not in header.get("model", {})]
    if missing:
        raise CheckpointError(f"{path}: the header lacks {missing}")
    header["model"] = {k: header["model"][k] for k in MODEL_FIELDS}
    return header


def _versions() -> dict[str, str]:
    try:
        nlswarm = importlib.metadata.version("nlswarm")
    except importlib.metadata.PackageNotFoundError:
        nlswarm = "unknown"
    return {
        "nlswarm": nlswarm,
        "torch": torch.__version__,
        "safetensors": safetensors.__version__,
        "numpy": np.__version__,
    }
