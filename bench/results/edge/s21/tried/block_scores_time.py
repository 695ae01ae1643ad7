import time, numpy as np
from cml.edge import load_edge
rt = load_edge('/tmp/e21/tank-s89.edge'); p = rt.controller.planner; W = p.model.W_q
rng = np.random.default_rng(0)
for B, mixed in ((1, False), (2, False), (2, True), (3, True)):
    nodes = rng.integers(0, 1600, B); tc = rng.integers(0, 400, B)
    if not mixed: nodes = nodes - nodes % 4 + 1
    goals = np.ascontiguousarray(W[:, (tc[:, None]*4 + np.arange(4)).reshape(-1)].T.reshape(B, 4, -1))
    blocks = nodes % 4
    res = {}
    for rep in range(3):
        for name, f in (("full", lambda: p._scores(nodes, goals)), ("block", lambda: p.block_scores(nodes, goals, blocks, 4))):
            for _ in range(100): f()
            t = time.thread_time()
            for _ in range(1000): f()
            res.setdefault(name, []).append((time.thread_time() - t) * 1e3)
    print(B, mixed, {k: round(min(v), 1) for k, v in res.items()}, "us")
