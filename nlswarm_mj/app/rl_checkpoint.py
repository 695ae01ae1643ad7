"""RL policy checkpoints: the policy's tensors and a JSON header in one safetensors file.

Nothing is pickled and nothing in the file is executed on load (SB3's own ``.zip`` save pickles
Python objects: it is not used). Layout: float32 tensors ``hidden.K.weight``, ``hidden.K.bias``,
``logits.weight``, ``logits.bias`` (``control.rl_policy.RLController``'s) and one metadata entry
``nlswarm_rl`` holding JSON: ``{"kind": "nlswarm-rl-policy", "format_version": 1, "config":
RLConfig, "wall_time_s", "env_samples", "curve": [...]}``; the network is rebuilt from the tensors'
shapes and the config. Written atomically (temporary file, then ``os.replace``).

:func:`load_any` is how ``nlswarm evaluate`` and ``nlswarm run`` read a ``--checkpoint``: an RL
policy by this metadata, a CML controller otherwise.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import safetensors
import safetensors.numpy

from cml.checkpoint import CheckpointError
from cml.safetensors_file import write_atomically
from nlswarm_mj.app.rl_training import RLConfig, RLTrained
from nlswarm_mj.control.rl_policy import RLController

KIND = "nlswarm-rl-policy"
FORMAT_VERSION = 1
METADATA_KEY = "nlswarm_rl"


def header(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The RL header of a safetensors file, or None when it is not an RL policy.

    Raises:
        FileNotFoundError: no such file.
        CheckpointError: not a safetensors file, or an RL header that is not JSON.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no checkpoint file {str(path)!r}")
    try:
        with safetensors.safe_open(str(path), framework="numpy") as f:
            meta = f.metadata() or {}
    except Exception as err:  # safetensors raises its own error types for a corrupt header
        raise CheckpointError(f"{path} is not a safetensors checkpoint: {err}") from None
    if METADATA_KEY not in meta:
        return None
    try:
        head = json.loads(meta[METADATA_KEY])
    except json.JSONDecodeError as err:
        raise CheckpointError(f"{path}: RL header is not JSON: {err}") from None
    return head if isinstance(head, dict) and head.get("kind") == KIND else None


def to_bytes(trained: RLTrained) -> bytes:
    """The checkpoint file's bytes (what :func:`save_rl` writes; the sweep keeps them in memory)."""
    c = trained.controller
    names = [f"hidden.{k}" for k in range(len(c.layers) - 1)] + ["logits"]
    tensors = {}
    for name, (w, b) in zip(names, c.layers):
        tensors[f"{name}.weight"] = np.ascontiguousarray(w, dtype=np.float32)
        tensors[f"{name}.bias"] = np.ascontiguousarray(b, dtype=np.float32)
    head = {"kind": KIND, "format_version": FORMAT_VERSION, "config": trained.config.to_dict(),
            "wall_time_s": trained.wall_time_s, "env_samples": trained.env_samples,
            "curve": [{k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in p.items()}
                      for p in trained.curve]}
    return safetensors.numpy.save(tensors, metadata={METADATA_KEY: json.dumps(head, allow_nan=False)})


def save_rl(trained: RLTrained, path: str | os.PathLike[str]) -> Path:
    """Write the policy atomically to ``path`` (its folder must exist)."""
    path = Path(path)
    if not path.parent.is_dir():
        raise ValueError(f"cannot write checkpoint {str(path)!r}: folder {str(path.parent)!r} does not exist")
    write_atomically(path, to_bytes(trained))
    return path


def from_bytes(blob: bytes, name: str = "checkpoint") -> RLTrained:
    """An RL policy from a checkpoint's bytes (``name`` says which in errors).

    Raises:
        CheckpointError: not an RL policy checkpoint, another format version, or inconsistent.
    """
    try:
        length = int.from_bytes(blob[:8], "little")
        meta = json.loads(blob[8 : 8 + length]).get("__metadata__") or {}
        head = json.loads(meta[METADATA_KEY])
    except (ValueError, KeyError, AttributeError, TypeError):
        raise CheckpointError(f"{name} is not an nlswarm RL policy checkpoint") from None
    if not isinstance(head, dict) or head.get("kind") != KIND:
        raise CheckpointError(f"{name} is not an nlswarm RL policy checkpoint")
    if head.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(f"{name}: RL checkpoint format {head.get('format_version')!r}, this version reads {FORMAT_VERSION}")
    try:
        config = RLConfig.from_dict(head["config"])
        weights = safetensors.numpy.load(blob)
        controller = RLController(config.agent_type, weights, config.arena_size)
        curve = [{k: (float("nan") if v is None else v) for k, v in p.items()} for p in head.get("curve", [])]
    except (KeyError, ValueError, TypeError) as err:
        raise CheckpointError(f"{name}: inconsistent RL checkpoint: {err}") from None
    return RLTrained(controller, config, curve, float(head.get("wall_time_s", 0.0)), int(head.get("env_samples", 0)))


def load_rl(path: str | os.PathLike[str]) -> RLTrained:
    """Read an RL policy checkpoint back into a controller (no code in the file is executed).

    Raises:
        FileNotFoundError: no such file.
        CheckpointError: as :func:`from_bytes`.
    """
    if header(path) is None:
        raise CheckpointError(f"{path} is not an nlswarm RL policy checkpoint")
    return from_bytes(Path(path).read_bytes(), str(path))


def load_any(path: str | os.PathLike[str]):
    """An RL policy (``RLTrained``) or a CML controller (flat or hierarchical, a ``training.Trained``), by the file's metadata."""
    if header(path) is not None:
        return load_rl(path)
    from nlswarm_mj.app.hierarchical_training import load_controller

    return load_controller(path)


def shipped_rl_checkpoint(agent_type: str, sim: str = "kinematic") -> Path:
    """Where the shipped RL policy of a type lives (``<type>-<sim>-rl.safetensors``; it may not exist)."""
    from nlswarm_mj.app.training import CHECKPOINT_DIR

    return CHECKPOINT_DIR / f"{agent_type}-{sim}-rl.safetensors"
