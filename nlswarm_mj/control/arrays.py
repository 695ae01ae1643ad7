"""The few array operations the planner pieces need, for torch tensors and numpy arrays alike.

Why. The controller plans with torch matrices in the app (``cml.CognitiveMapLearner``) and with
numpy matrices on an edge board (``cml.edge``), through the same pieces. Each function keeps the
exact torch call the pieces made before (the shipped controller's actions do not change) and gives
its numpy equivalent; torch is imported only when a tensor is passed, so the numpy route never loads it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray


def as_numpy(a: Any) -> NDArray:
    """``a`` as a numpy array (a tensor is copied off its device)."""
    return a if isinstance(a, np.ndarray) else a.detach().cpu().numpy()


def like(reference: Any, values: NDArray) -> Any:
    """Numpy ``values`` as the array kind and dtype of ``reference`` (a tensor or an ndarray)."""
    if isinstance(reference, np.ndarray):
        return np.asarray(values, dtype=reference.dtype)
    import torch

    return torch.as_tensor(values, dtype=reference.dtype, device=reference.device)


def norms(a: Any, axis: int) -> Any:
    """Euclidean norms along ``axis``."""
    if isinstance(a, np.ndarray):
        return np.sqrt((a * a).sum(axis=axis))
    import torch

    return torch.linalg.vector_norm(a, dim=axis)


def amin(a: Any, axis: int | tuple[int, ...]) -> Any:
    """Minimum along ``axis`` (values only, for tensors too)."""
    return a.min(axis=axis) if isinstance(a, np.ndarray) else a.amin(dim=axis)


def nearest_distance(points: Any, others: Any) -> Any:
    """(K,): per row k, the least Euclidean distance between any of ``points[k]`` (P × d) and ``others[k]`` (Q × d)."""
    if isinstance(points, np.ndarray):
        gap = points[:, :, None, :] - others[:, None, :, :]
        return np.sqrt((gap * gap).sum(axis=3)).min(axis=(1, 2))
    import torch

    return torch.cdist(points, others).amin(dim=(1, 2))


def one_of(a: NDArray[np.integer], values: Any) -> NDArray[np.bool_]:
    """``np.isin(a, values)`` for a handful of integer values: one comparison per value, without
    ``isin``'s sorting and set-up, which took more of a 10-robot control period than the CML's arithmetic."""
    out = None
    for value in values:  # the first comparison is the result's array: no zeros to start from
        if out is None:
            out = np.asarray(a == value)
        else:
            out |= a == value
    return np.zeros(np.shape(a), dtype=bool) if out is None else out
