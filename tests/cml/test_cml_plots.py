"""Training curves are drawn from the log: both panels carry the log's data."""

import numpy as np

from cml.plots import KEPT_LABEL, plot_training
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


def _legend_clear_of_axes(ax) -> bool:
    """The legend lies wholly below the axes, so it covers none of the plotted data."""
    renderer = ax.figure.canvas.get_renderer()
    return ax.get_legend().get_window_extent(renderer).y1 <= ax.get_window_extent(renderer).y0


def test_the_kept_model_is_marked_on_the_curve_where_it_is_not_at_the_lowest_point(tmp_path):
    # with a 5 % tie tolerance, minibatch 6's 0.52 ties the lowest 0.50 (minibatch 4): it is kept
    log = TrainLog(
        config={"tie_tolerance": 0.05},
        prediction_error=[1.0, 0.8, 0.6, 0.5, 0.45, 0.4],
        eval_minibatch=[2, 4, 6],
        eval_distance=[3.0, 0.50, 0.52],
        best_minibatch=6,
        best_distance=0.50,
    )
    fig = plot_training(log)
    error_ax, distance_ax = fig.axes
    (kept,) = [line for line in distance_ax.lines if line.get_label().startswith(KEPT_LABEL)]
    assert (list(kept.get_xdata()), list(kept.get_ydata())) == ([6], [0.52])
    (lowest,) = [line for line in distance_ax.lines if line.get_label().startswith("lowest")]
    assert (list(lowest.get_xdata()), list(lowest.get_ydata())) == ([4], [0.50])
    (band,) = distance_ax.patches
    corners = band.get_transform().transform(band.get_path().vertices)  # a Polygon or a Rectangle
    band_y = distance_ax.transData.inverted().transform(corners)[:, 1]
    assert np.allclose([band_y.min(), band_y.max()], [0.50, 0.525])
    (vline,) = [line for line in error_ax.lines if line.get_label().startswith(KEPT_LABEL)]
    assert list(vline.get_xdata()) == [6, 6]
    legend = [t.get_text() for t in distance_ax.get_legend().get_texts()]
    assert "kept model: minibatch 6, 0.520" in legend and any("within 5 %" in t for t in legend)
    assert _legend_clear_of_axes(distance_ax) and _legend_clear_of_axes(error_ax)


def test_a_strict_best_is_the_lowest_point_and_needs_no_second_marker():
    log = TrainLog(config={}, prediction_error=[1.0, 0.5, 0.25, 0.125], eval_minibatch=[2, 4],
                   eval_distance=[3.0, 1.0], best_minibatch=4, best_distance=1.0)  # fmt: skip
    distance_ax = plot_training(log).axes[1]
    labels = [line.get_label() for line in distance_ax.lines]
    assert labels == ["evaluation", "kept model: minibatch 4, 1.000"] and not distance_ax.patches
