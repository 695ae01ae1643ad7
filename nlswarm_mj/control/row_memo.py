"""Results of a row-by-row function kept per row, by the exact bits of the row's inputs.

Why. On an edge board (``cml.edge``: read-only numpy matrices) some figures of a tank's decision are functions of
one robot's node or cell and its goal alone, and a tank asks about the same ones again and again within an
episode: the tank detour's latent distance of a cell (the tank turns to probe its ways in one cell, asking at
every heading: 60-75 % of those rows repeat on development seeds 45, 49, 89) and the lookahead's scores of a node
(20-50 % repeat). A numpy call on one to three rows costs its call overhead, not its arithmetic, so a row found
here skips the call. Exact: a row is looked up by its integer and the bytes of its float row (equal bytes are the
same values; a NaN or a −0.0 is only ever found under its own bits), and a missing row is computed by the same
function on the missing rows, which gives each row what the whole batch gives it (the functions kept here are
elementwise per row, or a matrix product per row's own (G, dim) block; ``tests/nlswarm_mj/control/test_row_memo.py`` and
``tests/cml/edge/test_edge_planner_scores.py`` check both).
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from numpy.typing import NDArray


class RowMemo:
    """``compute``'s row for each (integer, float row) pair, kept until :meth:`clear` or ``limit`` rows.

    Raises:
        ValueError: limit < 1.
    """

    def __init__(self, limit: int = 4096) -> None:
        if limit < 1:
            raise ValueError(f"limit must be >= 1 row, got {limit!r}")
        self.limit = int(limit)
        self.clear()

    def clear(self) -> None:
        """Forget every kept row (a new episode)."""
        self._rows: dict[tuple[int, int], NDArray] = {}
        self._ids: dict[bytes, int] = {}
        """Each distinct float row's bytes, as a small integer (a goal set is 4 KiB: kept once, not per row)."""

    def rows(self, ints: list[int], floats: NDArray, compute: Callable[[list[int]], NDArray]) -> NDArray:
        """``compute(all rows)``, from the kept rows where every pair ``(ints[k], floats[k])`` was seen.

        ``compute(rows)`` gives the function's rows (len(rows), ...) for those row indices of this batch."""
        if len(self._rows) >= self.limit or len(self._ids) >= self.limit:
            self.clear()
        ids, keys, missing = self._ids, [], []
        for k, (i, row) in enumerate(zip(ints, floats)):
            key = (i, ids.setdefault(row.tobytes(), len(ids)))
            keys.append(key)
            if key not in self._rows:
                missing.append(k)
        if len(missing) == len(keys):  # nothing kept: the batch as computed
            fresh = compute(missing)
            kept = fresh.copy()
            kept.flags.writeable = False
            self._rows.update(zip(keys, kept))
            return fresh
        if missing:
            kept = compute(missing).copy()
            kept.flags.writeable = False
            self._rows.update(zip((keys[k] for k in missing), kept))
        return np.array([self._rows[key] for key in keys])  # stacked (np.stack's own steps cost 4x this)
