"""The shared replay buffer: ring storage, reproducible sampling, pickle-free save/load."""

import numpy as np
import pytest

from cml.replay import ReplayBuffer


def test_add_sample_and_ring_overwrite():
    buffer = ReplayBuffer(5, seed=0)
    buffer.add([0, 1, 2], [0, 0, 1], [1, 2, 3])
    assert len(buffer) == 3
    buffer.add([3, 4, 5, 6], [1, 1, 0, 0], [4, 5, 6, 7])
    assert len(buffer) == 5
    nodes, _, next_nodes = buffer.transitions()
    assert nodes.tolist() == [2, 3, 4, 5, 6]  # the two oldest were overwritten, order kept
    assert next_nodes.tolist() == [3, 4, 5, 6, 7]
    n, _, m = buffer.sample(100)
    assert set(n.tolist()) <= {2, 3, 4, 5, 6} and np.array_equal(m, n + 1)


def test_same_seed_same_samples():
    a, b = ReplayBuffer(100, seed=3), ReplayBuffer(100, seed=3)
    for buf in (a, b):
        buf.add(np.arange(50), np.arange(50) % 4, np.arange(50) + 1)
    assert all(np.array_equal(x, y) for x, y in zip(a.sample(32), b.sample(32)))


def test_save_load_round_trip_continues_the_same_samples(tmp_path):
    buffer = ReplayBuffer(40, seed=1)
    buffer.add(np.arange(60) % 30, np.arange(60) % 3, (np.arange(60) + 1) % 30)
    buffer.sample(7)
    buffer.save(tmp_path / "replay.npz")
    loaded = ReplayBuffer.load(tmp_path / "replay.npz")
    assert len(loaded) == len(buffer) and loaded.capacity == 40
    assert all(np.array_equal(x, y) for x, y in zip(loaded.transitions(), buffer.transitions()))
    assert all(np.array_equal(x, y) for x, y in zip(loaded.sample(16), buffer.sample(16)))


def test_bad_input_is_refused(tmp_path):
    buffer = ReplayBuffer(10, seed=0)
    with pytest.raises(ValueError, match="empty replay buffer"):
        buffer.sample(4)
    with pytest.raises(ValueError, match="differ in length"):
        buffer.add([0, 1], [0], [1, 2])
    with pytest.raises(ValueError, match="non-negative whole numbers"):
        buffer.add([0.5], [0], [1])
    with pytest.raises(ValueError, match="capacity"):
        ReplayBuffer(0, seed=0)
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(ValueError, match="not a saved ReplayBuffer"):
        ReplayBuffer.load(tmp_path / "other.npz")
