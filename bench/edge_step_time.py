"""Time one controller's control steps on an edge file's recorded inputs: wall ms per step (median, p99) and CPU ms.

    PYTHONPATH=. python bench/edge_step_time.py FILE.edge edge|torch ROUNDS

``edge``: the file's numpy controller (``cml.edge``); ``torch``: the type's shipped kinematic checkpoint
(one thread). Prints one JSON line: ``median_ms``, ``p99_ms`` (wall, per step), ``cpu_ms`` (process CPU time
per step, all steps: what one quiet core would take), ``same`` (every action equals the recorded one).
Old vs new: run it alternately from two source folders (``PYTHONPATH=OLD`` / ``PYTHONPATH=NEW``), pinned to
one core (``taskset -c 0``), as BENCHMARKS.md's edge section says.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np


def main() -> None:
    path, kind, rounds = sys.argv[1], sys.argv[2], int(sys.argv[3])
    from cml.edge import load_edge

    runtime = load_edge(path)
    episode = runtime.episode
    if kind == "torch":
        import torch

        from nlswarm_mj.app.training import default_checkpoint, load

        torch.set_num_threads(1)
        controller = load(default_checkpoint(runtime.header["controller"]["agent_type"], "kinematic")).controller
    else:
        controller = runtime.controller
    walls, same, steps = [], True, 0
    cpu = time.process_time()
    for _ in range(rounds):
        controller.reset()
        for s, t, m, recorded in zip(episode["states"], episode["targets"], episode["masks"], episode["actions"]):
            start = time.perf_counter()
            actions = controller.act(s, t, m)
            walls.append((time.perf_counter() - start) * 1e3)
            steps += 1
            same &= bool((actions == recorded).all())
    cpu_ms = (time.process_time() - cpu) * 1e3 / steps
    print(json.dumps({"median_ms": float(np.median(walls)), "p99_ms": float(np.percentile(walls, 99)),
                      "cpu_ms": cpu_ms, "same": same}))


if __name__ == "__main__":
    main()
