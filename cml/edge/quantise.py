"""Storing the CML's matrices at float32, float16 or int8 (one float32 scale per row).

A microcontroller keeps W_q and W_v in flash; at int8 each row r (one latent dimension) is stored as
round(W[r] / scale_r) with scale_r = max|W[r]| / 127, a quarter of float32's bytes plus one scale per
row. The runtime dequantises once at load, so planning arithmetic stays float32 and only the stored
values differ; ``bench/bench_edge.py`` measures what each precision costs in agreement and success.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

PRECISIONS: tuple[str, ...] = ("float32", "float16", "int8")
SCALE_SUFFIX = ".scale"
"""The int8 scales of matrix ``W`` are stored as tensor ``W.scale`` (rows,)."""


def quantise(name: str, matrix: NDArray, precision: str) -> dict[str, NDArray]:
    """The stored tensors of one matrix at ``precision`` (int8: the values and their per-row scales).

    Raises:
        ValueError: unknown precision.
    """
    m = np.asarray(matrix, dtype=np.float32)
    if precision == "float32":
        return {name: m}
    if precision == "float16":
        return {name: m.astype(np.float16)}
    if precision == "int8":
        peak = np.abs(m).max(axis=1)
        scale = np.where(peak > 0, peak / 127.0, 1.0).astype(np.float32)
        return {name: np.clip(np.rint(m / scale[:, None]), -127, 127).astype(np.int8), name + SCALE_SUFFIX: scale}
    raise ValueError(f"unknown precision {precision!r}; allowed: {', '.join(PRECISIONS)}")


def dequantise(name: str, tensors: dict[str, NDArray], precision: str) -> NDArray[np.float32]:
    """Matrix ``name`` back as float32 from the stored tensors (``tensors`` as :func:`quantise` made them)."""
    stored = tensors[name]
    if precision == "int8":
        return stored.astype(np.float32) * tensors[name + SCALE_SUFFIX][:, None]
    return stored.astype(np.float32)


def stored_bytes(tensors: dict[str, NDArray], names: tuple[str, ...]) -> int:
    """Bytes the matrices ``names`` (with their scales) take as stored."""
    return sum(t.nbytes for key, t in tensors.items() if key in names or key.removesuffix(SCALE_SUFFIX) in names)
