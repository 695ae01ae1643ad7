"""Reading and atomically writing safetensors files, for torch checkpoints and numpy edge files alike.

A crash never leaves half a file under the final name (temporary file in the same folder, fsync,
``os.replace``); a corrupt or truncated file is one error of the caller's class, never a traceback
from safetensors. torch is imported only to read a file as torch tensors.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import safetensors


def write_atomically(path: Path, blob: bytes) -> Path:
    """Write ``blob`` to ``path`` atomically, readable by everyone (the files are meant to be shared)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(blob)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)  # mkstemp makes it private
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_metadata(path: Path, error: type[Exception]) -> dict[str, str]:
    """The string metadata of a safetensors file, its tensors left unread.

    Raises:
        error: the file is not readable safetensors (truncated or corrupt).
    """
    try:
        with safetensors.safe_open(str(path), framework="numpy") as f:
            return f.metadata() or {}
    except Exception as err:  # safetensors raises its own error types for every kind of corruption
        raise error(f"{path} is not a readable safetensors file (truncated or corrupt?): {err}") from err


def read_tensors(path: Path, framework: str, error: type[Exception]) -> tuple[dict, dict[str, str]]:
    """The tensors (``framework`` "pt" or "numpy") and the string metadata of a safetensors file.

    Raises:
        error: the file is not readable safetensors (truncated or corrupt).
    """
    try:
        if framework == "pt":
            import safetensors.torch as loader
        else:
            import safetensors.numpy as loader
        tensors = loader.load(path.read_bytes())
        with safetensors.safe_open(str(path), framework=framework) as f:
            metadata = f.metadata() or {}
    except Exception as err:  # safetensors raises its own error types for every kind of corruption
        raise error(f"{path} is not a readable safetensors file (truncated or corrupt?): {err}") from err
    return tensors, metadata
