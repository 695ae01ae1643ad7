"""ActionCoding.code_mask_or_block on a few rows (row by row in Python) equals its array form."""

import numpy as np
import pytest

from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.control.discretise import Discretiser


@pytest.mark.parametrize("agent_type, n_steer", [("tank", 1), ("bicycle", 3)])
def test_few_rows_equal_the_array_form(agent_type: str, n_steer: int) -> None:
    coding = ActionCoding("heading", Discretiser(agent_type, 10.0, 0.5, n_headings=4, n_steer=n_steer))
    rng = np.random.default_rng(4)
    n_env = coding.n_motion + 1
    blocked_rows = 0
    for _ in range(300):
        k = int(rng.integers(1, 6))
        nodes = rng.integers(0, coding.discretiser.n_nodes, k)
        mask = (rng.random((k, n_env)) < 0.5).astype(np.int8) * rng.choice([1, 2], (k, n_env)).astype(np.int8)
        mask[rng.random(k) < 0.3, : coding.n_motion] = 0  # every motion gated
        got, blocked = coding.code_mask_or_block(nodes, mask)
        many_nodes, many_mask = np.concatenate([nodes] * 20), np.concatenate([mask] * 20)  # > 16 rows: the array form
        want, want_blocked = coding.code_mask_or_block(many_nodes, many_mask)
        np.testing.assert_array_equal(got, want[:k])
        np.testing.assert_array_equal(blocked, want_blocked[:k])
        assert got.dtype == want.dtype and blocked.dtype == want_blocked.dtype
        blocked_rows += int(blocked.sum())
    assert blocked_rows > 0
