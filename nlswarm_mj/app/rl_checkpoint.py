"""RL policy checkpoints: the policy's tensors and a JSON header in one safetensors file.

Nothing is pickled and nothing in the file is executed on load (SB3's own ``.zip`` save pickles
Python objects: it is not used). Layout: float32 tensors ``hidden.K.weight``, ``hidden.K.bias``,
``logits.weight``, ``logits.bias`` (``control.rl_policy.RLController``'s) and one metadata entry
``nlswarm_rl`` holding JSON: ``{"kind": "nlswarm-rl-policy", "format_version": 1, "config":
RLConfig (``sim`` = what it was trained on), "wall_time_s", "env_samples", "fine_tuned_from":
null or the warm start's record (``RLTrained.fine_tuned_from``), "curve": [...]}``; the network is rebuilt from the tensors'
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
import safetensors.numpy

from cml.checkpoint import CheckpointError
from cml.safetensors_file import read_metadata, write_atomically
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
    meta = read_metadata(path, CheckpointError)
    if METADATA_KEY not in meta:
        return None
    try:
        head = json.loads(meta[METADATA_KEY])
    except json.JSONDecodeError as err:
        raise CheckpointError(f"{path}: RL header is not JSON: {err}") from None
    return head if isinstance(head, dict) and head.get("kind") == KIND else None


def to_bytes(trained: RLTrained) -> bytes:
    """The checkpoint file's bytes (what :func:`save_rl` writes; the sweep keeps them in memory)."""
    tensors = trained.controller.weights()
    head = {"kind": KIND, "format_version": FORMAT_VERSION, "config": trained.config.to_dict(),
            "wall_time_s": trained.wall_time_s, "env_samples": trained.env_samples,
            "fine_tuned_from": trained.fine_tuned_from,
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
    return RLTrained(controller, config, curve, float(head.get("wall_time_s", 0.0)), int(head.get("env_samples", 0)),
                     head.get("fine_tuned_from"))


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


def load_warm_start(policy: str | os.PathLike[str] | None, agent_type: str,
                    tuned: dict[str, Any]) -> tuple[RLTrained, dict[str, Any]]:
    """The policy a MuJoCo fine-tune starts from (None: the shipped kinematic one of ``agent_type``)
    and the ``RLConfig`` settings of the fine-tune: ``tuned`` over the fine-tune defaults
    (``rl_training.FINE_TUNE``), the network shape of the warm start, ``warm_start`` its name.

    Raises:
        FileNotFoundError: no such file.
        CheckpointError: not an RL policy.
        ValueError: another robot type, or a network shape that ``tuned`` contradicts.
    """
    from nlswarm_mj.app.rl_training import FINE_TUNE

    path = Path(policy) if policy is not None else shipped_rl_checkpoint(agent_type, "kinematic")
    if not path.is_file():
        raise FileNotFoundError(f"--warm-start {str(path)!r}: no such policy file"
                                + ("" if policy is not None else
                                   f"; train one with nlswarm rl train --agent-type {agent_type} --sim kinematic --out {path}"))
    warm = load_rl(path)
    w = warm.config
    if w.agent_type != agent_type:
        raise ValueError(f"--warm-start {str(path)!r} is for {w.agent_type} robots, not {agent_type}")
    for key in ("width", "depth"):
        if key in tuned and tuned[key] != getattr(w, key):
            raise ValueError(f"--{key} {tuned[key]} does not fit --warm-start {str(path)!r} ({key} {getattr(w, key)})")
    name = path.name if policy is None else str(policy)
    return warm, {**FINE_TUNE, **tuned, "width": w.width, "depth": w.depth, "warm_start": name}
