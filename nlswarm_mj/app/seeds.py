"""Figures over several seeds: per seed, pooled, the worst seed and a 95 % confidence interval.

One seed is one draw of start poses and targets; a figure measured on one seed says how the
controller did on those draws, not how it does. ``nlswarm evaluate`` and ``nlswarm compare`` take
several (``--seeds 100 101 102`` or ``--seeds 100-104``) and report each seed's figures beside
the pooled ones, so a bad seed is seen rather than averaged away.

The intervals (:data:`RATE_CI`, :data:`MEAN_CI` name the methods in the JSON):

- a **rate** (success, stuck, formations reached) is k of n pooled trials: the Wilson score
  interval of k/n, which stays inside [0, 1] and is not degenerate at 0 % or 100 % as the normal
  approximation is;
- a **mean** (path-length ratio, final distance, time) varies more between seeds than between
  the robots of one seed, whose start poses share one arena: with two seeds or more, a Student t
  interval over the per-seed means (df = seeds − 1), so the interval is as wide as the seeds
  disagree; with one seed, a percentile bootstrap over its episodes (:data:`BOOTSTRAP_RESAMPLES`
  resamples drawn with the fixed :data:`BOOTSTRAP_SEED`, so the interval is reproducible).

Which seeds are spent: ``docs/seeds.md`` (every seed below :data:`FIRST_UNSEEN_SEED` was seen
while developing; reported figures use seeds from it on).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

import numpy as np

FIRST_UNSEEN_SEED = 100
"""Seeds below this were used while developing and tuning (docs/seeds.md); figures in
BENCHMARKS.md are reported on seeds from here on."""

REPORT_SEEDS: tuple[int, ...] = tuple(range(100, 105))
"""The seeds BENCHMARKS.md's figures are reported on (never used while developing)."""

CONFIDENCE = 0.95
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0
RATE_CI = "wilson score interval over the pooled trials"
MEAN_CI = "student t interval over the per-seed means"
MEAN_CI_ONE_SEED = f"percentile bootstrap over the episodes ({BOOTSTRAP_RESAMPLES} resamples, rng seed {BOOTSTRAP_SEED})"

_RANGE = re.compile(r"^(\d+)-(\d+)$")


def parse_seeds(values: Sequence[str | int]) -> tuple[int, ...]:
    """Seeds from the command line: whole numbers and ranges ``A-B`` (both ends included),
    separated by spaces or commas, e.g. ``["0", "1", "2"]``, ``["100-104"]``, ``["0,5-7"]``.

    Raises:
        ValueError: an empty list, a word that is neither, a range that runs backwards, or a seed
            given twice (it would count its episodes twice in the pooled figures).
    """
    seeds: list[int] = []
    for value in values:
        for word in str(value).replace(",", " ").split():
            span = _RANGE.match(word)
            if span:
                lo, hi = int(span[1]), int(span[2])
                if hi < lo:
                    raise ValueError(f"seed range {word!r} runs backwards; write {hi}-{lo}")
                seeds.extend(range(lo, hi + 1))
            elif word.isdigit():
                seeds.append(int(word))
            else:
                raise ValueError(f"seed {word!r} is not a whole number >= 0 or a range like 100-104")
    if not seeds:
        raise ValueError("no seeds given; e.g. --seeds 100-104")
    twice = sorted({s for s in seeds if seeds.count(s) > 1})
    if twice:
        raise ValueError(f"seed {twice[0]} given twice; each seed counts once")
    return tuple(seeds)


def wilson(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float] | None:
    """Wilson score interval of the rate k/n (None when n is 0)."""
    if n <= 0:
        return None
    from scipy import stats  # here: scipy.stats takes ~1 s to import, and every CLI command loads this module

    z = float(stats.norm.ppf(0.5 + confidence / 2.0))
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (0.0 if k == 0 else max(0.0, centre - half)), (1.0 if k == n else min(1.0, centre + half))


def t_interval(means: Sequence[float], confidence: float = CONFIDENCE) -> tuple[float, float] | None:
    """Student t interval of the mean of ``means`` (one per seed); None with fewer than two."""
    values = np.asarray([m for m in means if m is not None and math.isfinite(m)], dtype=np.float64)
    if len(values) < 2:
        return None
    centre = float(values.mean())
    from scipy import stats

    half = float(stats.t.ppf(0.5 + confidence / 2.0, len(values) - 1) * values.std(ddof=1) / math.sqrt(len(values)))
    return centre - half, centre + half


def bootstrap_mean(groups: Sequence[Sequence[float]], confidence: float = CONFIDENCE) -> tuple[float, float] | None:
    """Percentile bootstrap interval of the pooled mean, resampling whole groups (episodes) with
    replacement, as robots of one episode are not independent; None without values."""
    groups = [np.asarray(g, dtype=np.float64) for g in groups]
    groups = [g[np.isfinite(g)] for g in groups]
    groups = [g for g in groups if len(g)]
    if not groups:
        return None
    sums = np.array([g.sum() for g in groups])
    counts = np.array([len(g) for g in groups], dtype=np.float64)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    picks = rng.integers(len(groups), size=(BOOTSTRAP_RESAMPLES, len(groups)))
    means = sums[picks].sum(axis=1) / counts[picks].sum(axis=1)
    tail = (1.0 - confidence) / 2.0
    return float(np.quantile(means, tail)), float(np.quantile(means, 1.0 - tail))


def mean_interval(per_seed_means: Sequence[float | None], one_seed_groups: Sequence[Sequence[float]] | None = None
                  ) -> tuple[tuple[float, float] | None, str]:
    """The interval of a mean and the method's name: t over the seeds' means with two or more
    seeds (None if fewer than two measured it), else the bootstrap over ``one_seed_groups`` (the
    single seed's episodes)."""
    if len(per_seed_means) >= 2:
        return t_interval([m for m in per_seed_means if m is not None]), MEAN_CI
    if one_seed_groups is None:
        return None, MEAN_CI_ONE_SEED
    return bootstrap_mean(one_seed_groups), MEAN_CI_ONE_SEED


def worst(per_seed: Sequence[dict], key: str, higher_is_better: bool) -> dict | None:
    """The seed whose ``key`` is worst (lowest if ``higher_is_better``), as ``{seed, value}``;
    None where no seed measured it. Ties go to the first seed."""
    measured = [(row[key], row["seed"]) for row in per_seed if row.get(key) is not None]
    if not measured:
        return None
    pick = min if higher_is_better else max
    value, seed = pick(measured, key=lambda pair: pair[0])
    return {"seed": seed, "value": value}


def interval_json(interval: tuple[float, float] | None) -> list[float] | None:
    """[low, high] for the JSON."""
    return None if interval is None else [float(interval[0]), float(interval[1])]


def seen_seeds(seeds: Sequence[int]) -> list[int]:
    """Those of ``seeds`` that were used while developing (below :data:`FIRST_UNSEEN_SEED`)."""
    return [s for s in seeds if s < FIRST_UNSEEN_SEED]
