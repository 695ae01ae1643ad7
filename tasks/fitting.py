"""Shrinking a formation until it fits: one scale from the preferred lengths down to the minimum.

A shape at its preferred ``spacing`` and ``around_distance`` may not fit where it is asked for
(ten agents in a line 1 m apart are 9 m long; a star around an agent near a wall). Rather than
refuse, the task controller shrinks both lengths together by one factor, the *scale* ``f``:

    spacing(f) = max(f * spacing, min_spacing)
    around_distance(f) = max(f * around_distance, min_around_distance)

so ``f = 1`` is the preferred formation, the shape stays similar to itself while both lengths are
above their minimums, and at the smallest scale (:func:`smallest_scale`) both are at their
minimums. Every size the task controller derives grows with both lengths, and a bigger shape
never fits where a smaller one does not, so the largest scale that fits is found by bisection;
only when the smallest scale does not fit either is the command refused.
"""

from __future__ import annotations

from collections.abc import Callable

from tasks.config import FormationConfig

SCALE_TOLERANCE: float = 1e-9
"""Bisection stops when the scale is known to this (dimensionless): sizes to about 1 nm."""


def _minimum(preferred: float, minimum: float) -> float:
    return min(preferred, minimum)


def shrunk_lengths(config: FormationConfig, scale: float) -> tuple[float, float]:
    """``(spacing, around_distance)`` (m) at ``scale`` (1: preferred), each clamped at its
    minimum."""
    spacing = max(scale * config.spacing, _minimum(config.spacing, config.min_spacing))
    around = max(
        scale * config.around_distance,
        _minimum(config.around_distance, config.min_around_distance),
    )
    return spacing, around


def smallest_scale(config: FormationConfig) -> float:
    """The scale at which both lengths have reached their minimums (1 when neither may shrink)."""
    spacing = _minimum(config.spacing, config.min_spacing) / config.spacing
    around = _minimum(config.around_distance, config.min_around_distance) / config.around_distance
    return min(spacing, around)


def largest_fitting_scale(fits: Callable[[float], bool], smallest: float) -> float | None:
    """The largest scale in ``[smallest, 1]`` at which ``fits`` holds, or None if none does.

    Args:
        fits: whether the formation at a scale fits; it must hold below any scale it holds at.
        smallest: the lowest scale allowed (from :func:`smallest_scale`).

    Returns:
        1.0 when the preferred formation fits, else the bisected largest scale (it fits; a scale
        :data:`SCALE_TOLERANCE` larger does not), or None when even ``smallest`` does not fit.
    """
    if fits(1.0):
        return 1.0
    if smallest >= 1.0 or not fits(smallest):
        return None
    low, high = smallest, 1.0
    while high - low > SCALE_TOLERANCE:
        middle = 0.5 * (low + high)
        if fits(middle):
            low = middle
        else:
            high = middle
    return low
