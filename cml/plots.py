"""Training curves: prediction error per minibatch (the paper's Fig. 3) beside the evaluation distance.

The two panels side by side show what the paper reported: the prediction error falls smoothly,
the evaluation distance does not, which is why training keeps the best model, marked here.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from cml.train import TrainLog


def plot_training(log: TrainLog, path: str | os.PathLike[str] | None = None) -> Figure:
    """Draw the two curves of ``log``; save to ``path`` (PNG, PDF, ... by suffix) when given."""
    fig, (err_ax, dist_ax) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    err_ax.plot(range(1, len(log.prediction_error) + 1), log.prediction_error, lw=0.8)
    err_ax.set(
        xlabel="minibatch",
        ylabel="prediction error ‖s′ − ŝ′‖",
        yscale="log",
        title="prediction error",
    )
    dist_ax.plot(log.eval_minibatch, log.eval_distance, marker="o", ms=3)
    if log.eval_distance:
        dist_ax.axvline(log.best_minibatch, color="tab:green", ls="--", label="kept (best) model")
        dist_ax.legend()
    dist_ax.set(xlabel="minibatch", ylabel="mean final distance", title="evaluation")
    if path is not None:
        fig.savefig(Path(path), dpi=120)
        plt.close(fig)
    return fig
