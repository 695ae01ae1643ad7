"""The CML's equations, gating and determinism, checked against hand-computed numbers."""

import numpy as np
import pytest
import torch

from cml.model import CognitiveMapLearner


def small_model(**kwargs) -> CognitiveMapLearner:
    return CognitiveMapLearner(6, 3, dim=16, seed=kwargs.pop("seed", 0), **kwargs)


def test_init_statistics_and_unit_action_columns():
    m = CognitiveMapLearner(400, 50, dim=256, seed=1)
    assert m.W_q.shape == (256, 400) and m.W_v.shape == (256, 50)
    assert m.W_q.std().item() == pytest.approx(0.1, rel=0.05)
    assert torch.allclose(m.W_v.norm(dim=0), torch.ones(50), atol=1e-5)
    raw = CognitiveMapLearner(400, 50, dim=256, seed=1, normalise_actions=False)
    assert raw.W_v.std().item() == pytest.approx(1.0, rel=0.05)


def test_embed_and_predict_are_eqs_1_and_2():
    m = small_model()
    assert torch.equal(m.embed([2, 4]), m.W_q[:, [2, 4]].T)
    assert torch.allclose(m.predict([2, 4], [1, 0]), m.W_q[:, [2, 4]].T + m.W_v[:, [1, 0]].T)


def test_single_update_follows_eqs_3_and_4():
    m = small_model(normalise_actions=False)
    w_q, w_v = m.W_q.clone(), m.W_v.clone()
    error = w_q[:, 5] - (w_q[:, 1] + w_v[:, 2])
    reported = m.update([1], [2], [5])
    assert reported == pytest.approx(error.norm().item(), rel=1e-6)
    expected_v, expected_q = w_v.clone(), w_q.clone()
    expected_v[:, 2] += 0.1 * error
    expected_q[:, 5] -= 0.1 * error
    assert torch.allclose(m.W_v, expected_v, atol=1e-6)
    assert torch.allclose(m.W_q, expected_q, atol=1e-6)


def test_repeated_indices_in_a_batch_are_averaged_not_summed_or_overwritten():
    once, twice = small_model(), small_model()
    once.update([1], [2], [5])
    twice.update([1, 1], [2, 2], [5, 5])
    assert torch.allclose(once.W_q, twice.W_q, atol=1e-6)
    assert torch.allclose(once.W_v, twice.W_v, atol=1e-6)
    # two different transitions on one action column: the mean of both corrections
    m = small_model(normalise_actions=False)
    w_q, w_v = m.W_q.clone(), m.W_v.clone()
    e1 = w_q[:, 3] - w_q[:, 0] - w_v[:, 1]
    e2 = w_q[:, 4] - w_q[:, 2] - w_v[:, 1]
    m.update([0, 2], [1, 1], [3, 4])
    assert torch.allclose(m.W_v[:, 1], w_v[:, 1] + 0.1 * (e1 + e2) / 2, atol=1e-6)


def test_utilities_are_eq_5_for_node_and_embedding_goals():
    m = small_model()
    u = m.utilities([0, 1], [3, 4])
    assert torch.allclose(u, (m.W_q[:, [3, 4]].T - m.W_q[:, [0, 1]].T) @ m.W_v)
    goal = m.goal_embedding([[3, 5], [4]])
    assert torch.allclose(goal[0], (m.W_q[:, 3] + m.W_q[:, 5]) / 2)
    assert torch.allclose(m.utilities([0, 1], goal)[1], u[1])


def test_masked_action_is_never_chosen_even_when_all_permitted_utilities_are_negative():
    m = CognitiveMapLearner(50, 8, dim=32, seed=3)
    rng = np.random.default_rng(0)
    nodes, goals = rng.integers(50, size=(2, 2000))
    u = m.utilities(nodes, goals).numpy()
    mask = (u < 0).astype(np.int8)  # only actions that make things worse are permitted
    rows = mask.any(axis=1)
    chosen = m.act(nodes[rows], goals[rows], mask[rows])
    assert mask[rows][np.arange(rows.sum()), chosen].all()
    assert (u[rows][np.arange(rows.sum()), chosen] < 0).all()
    best_permitted = np.where(mask[rows] != 0, u[rows], -np.inf).argmax(axis=1)
    assert np.array_equal(chosen, best_permitted)


def test_no_permitted_action_and_bad_input_give_clear_errors():
    m = small_model()
    with pytest.raises(ValueError, match="no permitted action"):
        m.act([0, 1], [2, 3], np.array([[1, 0, 0], [0, 0, 0]]))
    with pytest.raises(ValueError, match=r"node indices must be in \[0, 6\)"):
        m.embed([6])
    with pytest.raises(ValueError, match="mask must have shape"):
        m.act([0], [1], np.ones((1, 4)))
    with pytest.raises(ValueError, match="whole numbers"):
        m.embed([0.5])
    with pytest.raises(ValueError, match="lr_q"):
        CognitiveMapLearner(3, 2, lr_q=0.0, seed=0)
    with pytest.raises(ValueError, match="goal node set 0 is empty"):
        m.goal_embedding([[]])
    with pytest.raises(ValueError, match="node sets"):
        m.utilities([0], np.array([[1, 2]]))


def test_same_seed_same_weights_different_seed_different():
    a, b, c = small_model(seed=7), small_model(seed=7), small_model(seed=8)
    batch = ([0, 1, 2, 2], [0, 1, 2, 2], [1, 2, 3, 4])
    for m in (a, b, c):
        for _ in range(5):
            m.update(*batch)
    assert torch.equal(a.W_q, b.W_q) and torch.equal(a.W_v, b.W_v)
    assert not torch.equal(a.W_q, c.W_q)
