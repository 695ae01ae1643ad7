"""The edge planner's own calls, old vs new source, on the calls a recorded tank episode makes, alternating.

    PYTHONPATH=. OMP_NUM_THREADS=1 taskset -c 0 python bench/edge_planner_calls_old_vs_new.py OLD_SRC FILE.edge [ALTERNATIONS]

Replays the file through this checkout's controller, records every ``EdgePlanner.act`` call (nodes, goal sets, code
mask, agent ids, the scores the detour computed) and every ``_scores`` call, then replays those calls through a
planner of OLD_SRC's ``cml/edge/planner.py`` and one of this checkout's, on the same matrices, alternating
(default 6 times), checking that every action and every score is equal. Prints one JSON line: µs of CPU
(``time.thread_time``) per call, old and new, and their ratio, for ``act`` (with the revisit memory) and ``_scores``.
"""

from __future__ import annotations

import importlib.util
import json
import sys
import time
from pathlib import Path

import numpy as np


def main() -> None:
    from cml.edge import load_edge

    old_src, path = Path(sys.argv[1]), sys.argv[2]
    alternations = int(sys.argv[3]) if len(sys.argv) > 3 else 6
    spec = importlib.util.spec_from_file_location("old_edge_planner", old_src / "cml/edge/planner.py")
    old_module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(old_module)
    runtime = load_edge(path)
    c, e = runtime.controller, runtime.episode
    new = c.planner
    old = old_module.EdgePlanner(new.model, lookahead=new.lookahead, revisit_memory=new.revisit_memory,
                                 successors=c.planner_successors)
    acts, scores = [], []
    act, score = new.act, new._scores
    new.act = lambda *a, **k: acts.append((a, k)) or act(*a, **k)
    new._scores = lambda *a, **k: scores.append((a, k)) or score(*a, **k)
    c.reset()
    for s, t, m in zip(e["states"], e["targets"], e["masks"]):
        c.act(s, t, m)
    del new.act, new._scores

    def replay_acts(planner):
        planner.reset()
        return [planner.act(*a, **k) for a, k in acts]

    def replay_scores(planner):
        return [planner._scores(*a, **k) for a, k in scores]

    assert all(np.array_equal(x, y) for x, y in zip(replay_acts(old), replay_acts(new))), "actions differ"
    assert all(np.array_equal(x, y) for x, y in zip(replay_scores(old), replay_scores(new))), "scores differ"
    spent = {(kind, v): 0.0 for kind in ("act", "scores") for v in ("old", "new")}
    for r in range(alternations):
        for v, planner in (("old", old), ("new", new)) if r % 2 == 0 else (("new", new), ("old", old)):
            for kind, replay in (("act", replay_acts), ("scores", replay_scores)):
                start = time.thread_time()
                replay(planner)
                spent[kind, v] += time.thread_time() - start
    out = {"file": path, "act_calls": len(acts), "scores_calls": len(scores)}
    for kind, n in (("act", len(acts)), ("scores", len(scores))):
        old_us, new_us = (spent[kind, v] / (alternations * n) * 1e6 for v in ("old", "new"))
        out.update({f"{kind}_us_old": round(old_us, 1), f"{kind}_us_new": round(new_us, 1),
                    f"{kind}_ratio": round(old_us / new_us, 2)})
    print(json.dumps(out))


if __name__ == "__main__":
    main()
