"""Training curves are drawn from the log: both panels carry the log's data."""

import numpy as np

from cml.plots import plot_training
from cml.train import TrainLog


def test_plot_training_draws_both_curves_and_saves(tmp_path):
    log = TrainLog(
        config={},
        prediction_error=[1.0, 0.5, 0.25, 0.125],
        eval_minibatch=[2, 4],
        eval_distance=[3.0, 1.0],
        best_minibatch=4,
        best_distance=1.0,
    )
    fig = plot_training(log, tmp_path / "curves.png")
    error_line, distance_line = fig.axes[0].lines[0], fig.axes[1].lines[0]
    assert np.array_equal(error_line.get_ydata(), log.prediction_error)
    assert np.array_equal(distance_line.get_xdata(), log.eval_minibatch)
    assert (tmp_path / "curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
