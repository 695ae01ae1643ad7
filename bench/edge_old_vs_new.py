"""Old vs new control step, alternating: ``bench/edge_step_time.py`` from two source folders, each run its own process on one core.

    PYTHONPATH=. python bench/edge_old_vs_new.py OLD_SRC NEW_SRC OUT_DIR FILE.edge [FILE.edge ...] [--rounds 2] [--reps 2]

Per file and controller (``edge``, ``torch``): ``reps`` alternations of old then new, ``rounds`` replays per process,
pinned with ``taskset -c 0``; then per version ``python -m cml.edge FILE --bench`` (one replay, the shipped check, as a user runs it), also
alternating. Writes ``OUT_DIR/compare.jsonl`` (one line per process), ``OUT_DIR/<file>-<version>-<rep>.json`` (the
``cml.edge`` reports; ``<file>`` is the edge file's name without ``.edge``) and prints the table of BENCHMARKS.md's edge section (means over the alternations). Why
alternating: the machine is shared, and load drifts by the minute.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from cml.edge.file import read_edge_file

STEP_TIME = Path(__file__).resolve().parent / "edge_step_time.py"


def _run(src: str, args: list[str], one_thread: bool = True) -> dict:
    env = {"PYTHONPATH": src, "PATH": "/usr/bin:/bin", **({"OMP_NUM_THREADS": "1"} if one_thread else {})}
    out = subprocess.run(["taskset", "-c", "0", sys.executable, *args], cwd=src, env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("out", type=Path)
    parser.add_argument("files", nargs="+")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--reps", type=int, default=2)
    a = parser.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    rows, table = [], []
    with open(a.out / "compare.jsonl", "w") as log:
        for path in a.files:
            kind_of = read_edge_file(path)[1]["controller"]["agent_type"]
            label = Path(path).stem  # several files of one type (seeds) keep their own reports and rows
            for kind in ("edge", "torch"):
                got = {"old": [], "new": []}
                for rep in range(1, a.reps + 1):
                    for version, src in (("old", a.old), ("new", a.new)):
                        r = _run(src, [str(STEP_TIME), str(Path(path).resolve()), kind, str(a.rounds)])
                        got[version].append(r)
                        line = {"type": kind_of, "file": label, "kind": kind, "version": version, "rep": rep, "r": r}
                        log.write(json.dumps(line) + "\n")
                        log.flush()
                rows.append((label, kind, got))
            for rep in range(a.reps):
                for version, src in (("old", a.old), ("new", a.new)):
                    report = _run(src, ["-m", "cml.edge", str(Path(path).resolve()), "--bench"], one_thread=False)
                    (a.out / f"{label}-{version}-{rep + 1}.json").write_text(json.dumps(report, indent=2) + "\n")
                    table.append((label, version, report["median_ms_per_step"], report["agreement"]))
    print("| file | controller | median ms/step old → new | p99 ms/step old → new | CPU ms/step old → new | CPU ratio | same |")
    print("|---|---|---|---|---|---|---|")
    for t, kind, got in rows:
        m = {v: {k: float(np.mean([r[k] for r in got[v]])) for k in ("median_ms", "p99_ms", "cpu_ms")} for v in got}
        same = all(r["same"] for v in got for r in got[v])
        print(f"| {t} | {kind} | {m['old']['median_ms']:.2f} → {m['new']['median_ms']:.2f} | {m['old']['p99_ms']:.0f} → "
              f"{m['new']['p99_ms']:.0f} | {m['old']['cpu_ms']:.2f} → {m['new']['cpu_ms']:.2f} | "
              f"{m['old']['cpu_ms'] / m['new']['cpu_ms']:.2f}x | {same} |")
    print()
    for t, version, median, agreement in table:
        print(f"python -m cml.edge {t} {version}: median {median:.3f} ms/step, agreement {agreement}")


if __name__ == "__main__":
    main()
