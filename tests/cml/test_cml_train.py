"""The training loop: early stopping keeps the best model; the log is complete and round-trips as JSON."""

import pytest

from cml.graphs import grid_world
from cml.replay import ReplayBuffer
from cml.train import TrainConfig, TrainLog, graph_evaluator, random_walks, train


def test_early_stopping_keeps_the_best_weights_and_logs_every_minibatch(tmp_path):
    world = grid_world(6, 6)
    buffer = ReplayBuffer(10_000, seed=0)
    buffer.add(*random_walks(world, 200, 31, seed=0))
    config = TrainConfig(
        batch_size=32, n_minibatches=4000, eval_every=100, patience=3, dim=128, seed=0
    )
    model = config.new_model(world.n_states, world.n_actions)
    evaluate = graph_evaluator(world, 200, 30, seed=1)
    log = train(model, buffer, evaluate, config, progress=False)
    assert log.stopped_early
    best = log.eval_distance.index(log.best_distance)
    assert (
        len(log.eval_distance) == best + 1 + config.patience
    )  # stopped after patience evaluations
    assert log.eval_minibatch[best] == log.best_minibatch
    assert len(log.prediction_error) == log.eval_minibatch[-1]
    assert log.prediction_error[-1] < 0.5 * log.prediction_error[0]  # the map was learned
    assert (
        evaluate(model)["mean_final_distance"] == log.best_distance
    )  # the kept weights are the best
    assert log.eval_metrics[best]["success_rate"] == 1.0
    log.save(tmp_path / "log.json")
    assert TrainLog.load(tmp_path / "log.json") == log


def test_model_and_config_must_agree():
    world = grid_world(3, 3)
    buffer = ReplayBuffer(100, seed=0)
    buffer.add(*random_walks(world, 5, 5, seed=0))
    config = TrainConfig(dim=64)
    with pytest.raises(ValueError, match="disagree"):
        train(
            TrainConfig(dim=32).new_model(9, 4),
            buffer,
            lambda m: {"mean_final_distance": 0},
            config,
            False,
        )
    with pytest.raises(ValueError, match="mean_final_distance"):
        train(
            config.new_model(9, 4), buffer, lambda m: {}, TrainConfig(dim=64, eval_every=1), False
        )
    with pytest.raises(ValueError, match="batch_size"):
        TrainConfig(batch_size=0)


def test_kept_distance_is_the_kept_evaluation_not_the_lowest() -> None:
    """With a tie tolerance a later, slightly worse evaluation is kept: ``kept_distance`` reports
    its figure while ``best_distance`` stays the lowest seen."""
    from cml.train import TrainLog

    log = TrainLog(config={"tie_tolerance": 0.05}, eval_minibatch=[100, 200, 300], eval_distance=[0.30, 0.208, 0.215],
                   best_minibatch=300, best_distance=0.208)
    assert log.kept_distance == 0.215
    assert log.best_distance == 0.208
