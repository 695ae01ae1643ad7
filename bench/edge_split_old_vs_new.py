"""Old vs new decision/holding split of the edge step, alternating: ``bench/edge_step_split.py`` under two source folders.

    PYTHONPATH=. python bench/edge_split_old_vs_new.py OLD_SRC NEW_SRC OUT.jsonl FILE.edge [FILE.edge ...] [--reps 3] [--rounds 2]
    PYTHONPATH=. python bench/edge_split_old_vs_new.py --table OUT.jsonl      # the table of an earlier run

Per file, ``reps`` alternations of old then new, each its own process pinned to one core (``taskset -c 0``,
``OMP_NUM_THREADS=1``), ``rounds`` replays per process; this checkout's ``edge_step_split.py`` times both (it only
times: the controller is the source folder's). Appends one JSON line per process to OUT.jsonl and prints the
table of BENCHMARKS.md (means over the alternations): wall median, CPU ms per step (mean and median), the
decision step's wall and CPU medians, the share of decision steps. CPU time (``time.thread_time``) is what
a loaded machine inflates least; compare old and new within one run.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

SPLIT = Path(__file__).resolve().parent / "edge_step_split.py"
COLUMNS = ("median_ms", "cpu_mean_ms", "cpu_median_ms", "decision_median_ms", "cpu_decision_median_ms",
           "cpu_holding_median_ms")


def run(src: str, path: str, rounds: int) -> dict:
    env = {"PYTHONPATH": src, "PATH": "/usr/bin:/bin", "OMP_NUM_THREADS": "1"}
    out = subprocess.run(["taskset", "-c", "0", sys.executable, str(SPLIT), str(Path(path).resolve()), str(rounds)],
                         cwd=src, env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def table(lines: list[dict]) -> str:
    got: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in lines:
        got[(Path(r["file"]).stem, r["version"])].append(r)
    rows = ["| file | decision steps | wall median ms old → new | CPU ms/step old → new | CPU median ms old → new "
            "| decision step wall ms old → new | decision step CPU ms old → new | holding step CPU ms old → new "
            "| CPU ratio |", "|---|---:|---|---|---|---|---|---|---:|"]
    for name in sorted({k[0] for k in got}):
        m = {v: {c: float(np.mean([r[c] for r in got[(name, v)]])) for c in COLUMNS} for v in ("old", "new")}
        share = got[(name, "new")][0]["decision_share"]
        cells = [f"{m['old'][c]:.2f} → {m['new'][c]:.2f}" for c in COLUMNS]
        rows.append(f"| {name} | {share:.0%} | " + " | ".join(cells) +
                    f" | {m['old']['cpu_mean_ms'] / m['new']['cpu_mean_ms']:.2f}x |")
    return "\n".join(rows)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("old", nargs="?")
    parser.add_argument("new", nargs="?")
    parser.add_argument("out", nargs="?", type=Path)
    parser.add_argument("files", nargs="*")
    parser.add_argument("--reps", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--table", type=Path, help="print the table of an earlier OUT.jsonl and stop")
    a = parser.parse_args()
    if a.table:
        print(table([json.loads(line) for line in a.table.read_text().splitlines() if line.strip()]))
        return
    if not (a.old and a.new and a.out and a.files):
        parser.error("need OLD_SRC NEW_SRC OUT.jsonl and at least one FILE.edge (or --table OUT.jsonl)")
    lines = []
    with open(a.out, "a") as log:
        for path in a.files:
            for rep in range(1, a.reps + 1):
                for version, src in (("old", a.old), ("new", a.new)):
                    line = {**run(src, path, a.rounds), "version": version, "rep": rep}
                    lines.append(line)
                    log.write(json.dumps(line) + "\n")
                    log.flush()
    print(table(lines))


if __name__ == "__main__":
    main()
