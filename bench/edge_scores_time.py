"""CPU time of the edge planner's lookahead alone (``EdgePlanner._scores``) on an edge file's matrices.

    PYTHONPATH=SRC python bench/edge_scores_time.py FILE.edge [REPEATS]

For 1, 2 and 10 robots (random nodes, goal sets of 4 random nodes, seed 0) prints one JSON line of
microseconds per call (process CPU time over REPEATS calls, default 2000). Old vs new: alternate it from two
source folders (``PYTHONPATH=OLD`` / ``PYTHONPATH=NEW``) pinned to one core, as ``edge_old_vs_new.py`` does
for whole steps.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np


def main() -> None:
    from cml.edge import load_edge

    planner = load_edge(sys.argv[1]).controller.planner
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 2000
    rng = np.random.default_rng(0)
    out = {}
    for batch in (1, 2, 10):
        nodes = rng.integers(0, planner.model.n_states, batch)
        goals = np.moveaxis(planner.model.W_q[:, rng.integers(0, planner.model.n_states, (batch, 4))], 0, -1).copy()
        planner._scores(nodes, goals)
        start = time.process_time()
        for _ in range(repeats):
            planner._scores(nodes, goals)
        out[f"robots_{batch}_us"] = (time.process_time() - start) / repeats * 1e6
    print(json.dumps(out))


if __name__ == "__main__":
    main()
