"""RowMemo hands back, row by row, what the function gives the whole batch; a row is found only under its own bits."""

from __future__ import annotations

import numpy as np
import pytest

from nlswarm_mj.control.row_memo import RowMemo


def _function(ints: np.ndarray, floats: np.ndarray) -> np.ndarray:
    """A row-by-row function of an integer and a float row (what the memo's users are)."""
    return floats.sum(axis=1) * (ints + 1) - np.sqrt(np.abs(floats)).max(axis=1)


def test_rows_equal_the_whole_batch_computed_on_random_batches_with_repeats() -> None:
    rng = np.random.default_rng(3)
    memo, calls = RowMemo(), []
    pool_ints, pool_floats = rng.integers(0, 5, 12), rng.normal(size=(12, 6)).astype(np.float32)
    for _ in range(200):
        pick = rng.integers(0, 12, rng.integers(1, 5))
        ints, floats = pool_ints[pick], pool_floats[pick]

        def compute(rows, ints=ints, floats=floats):
            calls.append(len(rows))
            return _function(ints[rows], floats[rows])

        got = memo.rows(ints.tolist(), floats, compute)
        np.testing.assert_array_equal(got, _function(ints, floats))
        assert got.dtype == _function(ints, floats).dtype
    assert sum(calls) <= 12 + 200  # each distinct pair computed about once: the memo was used
    assert min(calls) >= 1 and len(calls) < 200


def test_a_changed_bit_is_a_new_row() -> None:
    memo = RowMemo()
    floats = np.array([[0.0, 1.0]], dtype=np.float32)
    first = memo.rows([2], floats, lambda rows: _function(np.array([2])[rows], floats[rows]))
    negative_zero = np.array([[-0.0, 1.0]], dtype=np.float32)
    seen = []
    memo.rows([2], negative_zero, lambda rows: seen.append(rows) or _function(np.array([2])[rows], negative_zero[rows]))
    assert seen == [[0]]  # −0.0 has other bits: computed, not found
    other_int = memo.rows([3], floats, lambda rows: _function(np.array([3])[rows], floats[rows]))
    assert other_int[0] != first[0]


def test_kept_rows_cannot_be_changed_by_a_caller() -> None:
    memo = RowMemo()
    floats = np.ones((2, 3), dtype=np.float32)
    out = memo.rows([0, 1], floats, lambda rows: _function(np.array([0, 1])[rows], floats[rows]))
    out[:] = 99.0  # the caller's array; the memo kept its own copy
    again = memo.rows([0, 1], floats, lambda rows: pytest.fail("every row is kept"))
    np.testing.assert_array_equal(again, _function(np.array([0, 1]), floats))


def test_clear_and_limit_forget() -> None:
    memo = RowMemo(limit=2)
    floats = np.arange(6, dtype=np.float32).reshape(3, 2)
    ints = np.array([0, 1, 2])
    memo.rows([0, 1], floats[:2], lambda rows: _function(ints[:2][rows], floats[:2][rows]))
    computed = []
    memo.rows([2], floats[2:], lambda rows: computed.append(rows) or _function(ints[2:][rows], floats[2:][rows]))
    memo.rows([0], floats[:1], lambda rows: computed.append(rows) or _function(ints[:1][rows], floats[:1][rows]))
    assert computed == [[0], [0]]  # the limit cleared the first two rows
    memo.clear()
    memo.rows([2], floats[2:], lambda rows: computed.append(rows) or _function(ints[2:][rows], floats[2:][rows]))
    assert len(computed) == 3
    with pytest.raises(ValueError, match="limit"):
        RowMemo(limit=0)
