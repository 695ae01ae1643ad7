"""Training curves: prediction error per minibatch (the paper's Fig. 3) beside the evaluation distance.

The two panels side by side show what the paper reported: the prediction error falls smoothly,
the evaluation distance does not, which is why training keeps the best model, marked here on the
evaluation curve where it really is. That is not always the curve's lowest point: with a tie
tolerance t (``TrainConfig.tie_tolerance``) a later evaluation within (1 + t) × the lowest replaces
the kept weights (more training, the same measured quality), so the band of ties is drawn too.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from cml.train import TrainLog

KEPT_LABEL = "kept model"
"""Start of the legend label of the kept model's marker (how a test finds it)."""


def plot_training(log: TrainLog, path: str | os.PathLike[str] | None = None) -> Figure:
    """Draw the two curves of ``log``; save to ``path`` (PNG, PDF, ... by suffix) when given."""
    fig, (err_ax, dist_ax) = plt.subplots(1, 2, figsize=(10, 4.6), constrained_layout=True)
    err_ax.plot(range(1, len(log.prediction_error) + 1), log.prediction_error, lw=0.8,
                label="prediction error")  # fmt: skip
    err_ax.set(
        xlabel="minibatch",
        ylabel="prediction error ‖s′ − ŝ′‖",
        yscale="log",
        title="prediction error",
    )
    dist_ax.plot(log.eval_minibatch, log.eval_distance, marker="o", ms=3, label="evaluation")
    if log.best_minibatch in log.eval_minibatch:
        _mark_kept(log, err_ax, dist_ax)
    dist_ax.set(xlabel="minibatch", ylabel="mean final distance", title="evaluation")
    if path is not None:
        fig.savefig(Path(path), dpi=120)
        plt.close(fig)
    return fig


def _mark_kept(log: TrainLog, err_ax: plt.Axes, dist_ax: plt.Axes) -> None:
    """The kept model on the evaluation curve, the lowest evaluation if that is another one, and
    the band of evaluations that tie the lowest; the kept minibatch on the error curve."""
    kept = log.eval_distance[log.eval_minibatch.index(log.best_minibatch)]
    lowest = min(log.eval_distance)
    tolerance = float(log.config.get("tie_tolerance", 0.0) or 0.0)
    if tolerance > 0:
        dist_ax.axhspan(lowest, lowest * (1.0 + tolerance), color="tab:green", alpha=0.12, lw=0,
                        label=f"ties: within {100 * tolerance:g} % of the lowest (a later tie is kept)")  # fmt: skip
    if kept != lowest:
        at = log.eval_minibatch[log.eval_distance.index(lowest)]
        dist_ax.plot([at], [lowest], ls="none", marker="o", ms=9, mfc="none", mec="tab:red",
                     label=f"lowest evaluation: minibatch {at}, {lowest:.3f}")  # fmt: skip
    dist_ax.plot([log.best_minibatch], [kept], ls="none", marker="*", ms=13, color="tab:green",
                 mec="k", mew=0.5, zorder=5, label=f"{KEPT_LABEL}: minibatch {log.best_minibatch}, {kept:.3f}")  # fmt: skip
    err_ax.axvline(log.best_minibatch, color="tab:green", ls="--", lw=1,
                   label=f"{KEPT_LABEL} (minibatch {log.best_minibatch})")  # fmt: skip
    for ax in (err_ax, dist_ax):  # below the axes, where no curve or band can be covered
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=8, frameon=False)
