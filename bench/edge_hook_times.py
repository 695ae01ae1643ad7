"""CPU time of each planner piece's hooks and of the planner's calls, per control step of an edge file's replay.

    PYTHONPATH=. OMP_NUM_THREADS=1 taskset -c 0 python bench/edge_hook_times.py FILE.edge [ROUNDS]

Wraps every hook a piece overrides (``start``, ``ask``, ``restrict``, ``finish``), the hold's ``due``/``record``,
the tank detour's latent distance, hits and follower (inside its ``restrict``), the planner's ``act``/``_scores``,
the read-out and goal state, ``_decide`` and ``act`` with a ``time.thread_time`` timer, replays the file's recorded
inputs ROUNDS times (default 3), and prints per name: ms per step (CPU), calls per step, µs per call, largest first.
Nested timers overlap (``act`` holds all the others); the wrappers add about a microsecond per call. What a loaded
machine inflates least: CPU time of this thread.
"""

from __future__ import annotations

import sys
import time
from collections import Counter, defaultdict

from nlswarm_mj.control.piece import Piece


def main() -> None:
    from cml.edge import load_edge

    runtime = load_edge(sys.argv[1])
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    c, e = runtime.controller, runtime.episode
    spent: defaultdict[str, float] = defaultdict(float)
    calls: Counter[str] = Counter()

    def wrap(owner: object, name: str, label: str) -> None:
        call = getattr(owner, name)

        def timed(*args, **kwargs):
            start = time.thread_time()
            try:
                return call(*args, **kwargs)
            finally:
                spent[label] += time.thread_time() - start
                calls[label] += 1

        setattr(owner, name, timed)

    for piece in c.pieces:
        for hook in ("start", "ask", "restrict", "finish"):
            if getattr(type(piece), hook) is not getattr(Piece, hook):
                wrap(piece, hook, f"{type(piece).__name__}.{hook}")
        for inner in ("_cell_distance", "_hit", "_hit_spinning", "_follow"):  # the tank detour's parts of ``restrict``
            if hasattr(piece, inner):
                wrap(piece, inner, f"{type(piece).__name__}.{inner}")
        if hasattr(piece, "state") and hasattr(piece.state, "due"):
            wrap(piece.state, "due", "NodeHold.due")
            wrap(piece.state, "record", "NodeHold.record")
    wrap(c.planner, "act", "planner.act")
    wrap(c.planner, "_scores", "planner._scores")
    wrap(c.latent, "goal_states", "latent.goal_states")
    wrap(c.latent, "latent_states", "latent.latent_states")
    wrap(c, "_decide", "_decide")
    wrap(c, "act", "act")
    for _ in range(rounds):
        c.reset()
        for s, t, m in zip(e["states"], e["targets"], e["masks"]):
            c.act(s, t, m)
    steps = rounds * len(e["states"])
    for label, seconds in sorted(spent.items(), key=lambda kv: -kv[1]):
        print(f"{label:24s} {seconds / steps * 1e3:7.3f} ms/step  {calls[label] / steps:5.2f} calls/step  "
              f"{seconds / calls[label] * 1e6:7.1f} us/call")


if __name__ == "__main__":
    main()
