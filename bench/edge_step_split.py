"""Where a tank's edge step goes: decision steps vs holding steps, and the edge planner's part of a decision step.

    PYTHONPATH=. OMP_NUM_THREADS=1 taskset -c 0 python bench/edge_step_split.py FILE.edge [ROUNDS]

Replays the file's recorded inputs ROUNDS times (default 3) through its edge controller and times each step
(wall ms, and CPU ms of this thread: ``time.thread_time``, which a loaded machine's pre-emptions do not inflate) and, inside it, the edge planner's own calls (``EdgePlanner._scores`` and ``act``). A step in which
the planner ran is a decision step (some robot asked the CML); the rest (arrival, hold, commit, detour
bookkeeping, …) is the planner pieces of ``nlswarm_mj/control/``. Prints one JSON line: ``median_ms``,
``decision_share``, ``decision_median_ms``, ``holding_median_ms``, ``planner_ms_in_decision_median``, and the CPU
figures ``cpu_median_ms``, ``cpu_mean_ms``, ``cpu_decision_median_ms``, ``cpu_holding_median_ms``.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np


def main() -> None:
    from cml.edge import load_edge

    runtime = load_edge(sys.argv[1])
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    controller, planner = runtime.controller, runtime.controller.planner
    inside, depth = [0.0], [0]

    def timed(call):
        def wrapper(*args, **kwargs):  # only the outermost call counts (act may call _scores)
            depth[0] += 1
            start = time.perf_counter()
            try:
                return call(*args, **kwargs)
            finally:
                depth[0] -= 1
                if not depth[0]:
                    inside[0] += time.perf_counter() - start
        return wrapper

    planner._scores, planner.act = timed(planner._scores), timed(planner.act)
    e, steps = runtime.episode, []
    for _ in range(rounds):
        controller.reset()
        for s, t, m in zip(e["states"], e["targets"], e["masks"]):
            inside[0] = 0.0
            cpu, start = time.thread_time(), time.perf_counter()
            controller.act(s, t, m)
            wall, cpu = time.perf_counter() - start, time.thread_time() - cpu
            steps.append((wall * 1e3, inside[0] * 1e3, cpu * 1e3))
    ms = np.array(steps)
    decided = ms[:, 1] > 0
    print(json.dumps({"file": sys.argv[1], "median_ms": float(np.median(ms[:, 0])),
                      "decision_share": float(decided.mean()),
                      "decision_median_ms": float(np.median(ms[decided, 0])),
                      "holding_median_ms": float(np.median(ms[~decided, 0])),
                      "planner_ms_in_decision_median": float(np.median(ms[decided, 1])),
                      "cpu_median_ms": float(np.median(ms[:, 2])), "cpu_mean_ms": float(ms[:, 2].mean()),
                      "cpu_decision_median_ms": float(np.median(ms[decided, 2])),
                      "cpu_holding_median_ms": float(np.median(ms[~decided, 2]))}))


if __name__ == "__main__":
    main()
