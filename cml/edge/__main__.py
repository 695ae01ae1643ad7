"""``python -m cml.edge CONTROLLER --bench --json OUT``: replay the file's episode without torch.

Prints (and writes with ``--json``) ``{"agreement", "median_ms_per_step", "p99_ms_per_step",
"peak_rss_mb", "torch_imported", "n_agents", ...}``. A bad file or flag ends as one line on stderr,
exit code 2.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
from pathlib import Path

from cml.edge.file import EdgeFileError
from cml.edge.runtime import load_edge, replay

PROG = "python -m cml.edge"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog=PROG, description="The numpy-only CML controller of an edge file "
                                     "(nlswarm export): load it, replay its recorded episode, check the actions.")
    parser.add_argument("controller", help="edge controller file written by nlswarm export")
    parser.add_argument("--bench", action="store_true", help="replay the recorded episode and report agreement, speed, memory")
    parser.add_argument("--json", metavar="OUT", help="also write the report as JSON (atomically)")
    args = parser.parse_args(argv)
    try:
        runtime = load_edge(args.controller)
        report = {"agent_type": runtime.header["controller"]["agent_type"], "precision": runtime.header["precision"],
                  "matrix_bytes": runtime.matrix_bytes, "n_agents": int(runtime.episode["actions"].shape[1]),
                  "steps": int(runtime.episode["actions"].shape[0])}
        if args.bench:
            report.update(replay(runtime).summary())
        report["peak_rss_mb"] = peak_rss_mb()
        report["torch_imported"] = "torch" in sys.modules
        if args.json:
            _write_json(Path(args.json), report)
    except (EdgeFileError, FileNotFoundError, ValueError) as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 2
    print(json.dumps(report, sort_keys=True))
    return 0


def peak_rss_mb() -> float:
    """This process's peak resident memory (MB). Linux: VmHWM, which starts afresh at exec (ru_maxrss
    keeps the peak of the process that forked it, e.g. a benchmark driver that loaded torch)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux/BSD: KiB


def _write_json(path: Path, payload: dict) -> None:
    if not path.parent.is_dir():
        raise ValueError(f"--json {str(path)!r}: folder {str(path.parent)!r} does not exist")
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(payload, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, path)


if __name__ == "__main__":
    sys.exit(main())
