"""Old vs new edge controller in one process, step by step interleaved: CPU per control step, and equal actions.

    OMP_NUM_THREADS=1 taskset -c 0 python bench/edge_interleaved_old_vs_new.py OLD_SRC NEW_SRC OUT.jsonl FILE.edge [...] [--rounds 3]

Why. On a shared machine the CPU time of one process moves by 10-20 % between runs a minute apart (other jobs
share the caches and the core's clock), more than the change being measured; processes run one after the other
(``edge_split_old_vs_new.py``) see different moments. Here both controllers live in one process (OLD_SRC's
``cml``/``nlswarm_mj`` imported first, then, with those modules dropped from ``sys.modules``, NEW_SRC's: each
controller keeps its own code) and replay the file's recorded inputs together, one step of one then the same step
of the other (which goes first alternates every step), so both see the same load. Every step's actions must be
equal (the run stops at the first difference). Per file, ``rounds`` replays (each controller reset first); one JSON
line per file to OUT.jsonl and the table: the share of decision steps (some robot asked the planner), CPU ms
(``time.thread_time``) per step old → new as median, mean, decision-step median, holding-step median, and the
ratio of the means.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np


def _load(src: str, path: str):
    """The edge runtime of ``path`` built by the source tree ``src`` (its modules dropped again afterwards)."""
    for name in [m for m in sys.modules if m.split(".")[0] in ("cml", "nlswarm_mj")]:
        del sys.modules[name]
    sys.path.insert(0, src)
    try:
        from cml.edge import load_edge

        return load_edge(path)
    finally:
        sys.path.remove(src)


def _decided(runtime) -> list[int]:
    """A counter of the planner's ``act`` calls (a step with one is a decision step)."""
    planner, count = runtime.controller.planner, [0]
    act = planner.act

    def counted(*args, **kwargs):
        count[0] += 1
        return act(*args, **kwargs)

    planner.act = counted
    return count


def compare(old_src: str, new_src: str, path: str, rounds: int) -> dict:
    runtimes = {"old": _load(old_src, path), "new": _load(new_src, path)}
    counts = {v: _decided(r) for v, r in runtimes.items()}
    e = runtimes["new"].episode
    cpu = {"old": [], "new": []}
    decided = []
    for _ in range(rounds):
        for r in runtimes.values():
            r.controller.reset()
        for step, (s, t, m) in enumerate(zip(e["states"], e["targets"], e["masks"])):
            actions = {}
            for v in ("old", "new") if step % 2 == 0 else ("new", "old"):
                before = counts[v][0]
                start = time.thread_time()
                actions[v] = runtimes[v].controller.act(s, t, m)
                cpu[v].append((time.thread_time() - start) * 1e3)
                if v == "new":
                    decided.append(counts[v][0] > before)
            if not np.array_equal(actions["old"], actions["new"]):
                raise SystemExit(f"{path}: step {step}: old actions {actions['old'].tolist()} != new {actions['new'].tolist()}")
    d = np.array(decided)
    out = {"file": path, "steps": len(d), "decision_share": float(d.mean())}
    for v, ms in cpu.items():
        a = np.array(ms)
        out.update({f"cpu_median_ms_{v}": float(np.median(a)), f"cpu_mean_ms_{v}": float(a.mean()),
                    f"cpu_decision_median_ms_{v}": float(np.median(a[d])),
                    f"cpu_holding_median_ms_{v}": float(np.median(a[~d]))})
    out["cpu_ratio"] = out["cpu_mean_ms_old"] / out["cpu_mean_ms_new"]
    out["cpu_median_ratio"] = out["cpu_median_ms_old"] / out["cpu_median_ms_new"]
    return out


def table(lines: list[dict]) -> str:
    rows = ["| file | decision steps | CPU median ms old → new | CPU ms/step old → new | decision step CPU ms old → new "
            "| holding step CPU ms old → new | ratio of medians | ratio of means |", "|---|---:|---|---|---|---|---:|---:|"]
    for r in lines:
        pair = lambda k: f"{r[k + '_old']:.2f} → {r[k + '_new']:.2f}"  # noqa: E731
        rows.append(f"| {Path(r['file']).stem} | {r['decision_share']:.0%} | {pair('cpu_median_ms')} | {pair('cpu_mean_ms')} "
                    f"| {pair('cpu_decision_median_ms')} | {pair('cpu_holding_median_ms')} | {r['cpu_median_ratio']:.2f}x "
                    f"| {r['cpu_ratio']:.2f}x |")
    return "\n".join(rows)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("old_src")
    p.add_argument("new_src")
    p.add_argument("out")
    p.add_argument("files", nargs="+")
    p.add_argument("--rounds", type=int, default=3)
    a = p.parse_args()
    lines = []
    for f in a.files:
        r = compare(str(Path(a.old_src).resolve()), str(Path(a.new_src).resolve()), str(Path(f).resolve()), a.rounds)
        lines.append(r)
        with open(a.out, "a") as out:
            out.write(json.dumps(r) + "\n")
    print(table(lines))


if __name__ == "__main__":
    main()
