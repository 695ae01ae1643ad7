"""Does an RL policy reach formations in ``nlswarm run``? (BENCHMARKS.md, "RL robots that settle").

    .venv/bin/python bench/bench_rl_formations.py --label after --seeds 105-109 [--sim kinematic] [--commands TEXT ...]

Runs ``nlswarm run TEXT --checkpoint CKPT --sim SIM --seed S --no-video --no-plot --json ...`` for
each command and seed through the CLI's own ``main`` (in one process, so the imports are paid once)
and records the exit status (0 = formation reached, 1 = not reached) with the figures of run's JSON.
Raw results: ``bench/results/rl-settle/run-<label>-<sim>.json``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bench_formations import write_json  # noqa: E402
from nlswarm_mj.app import cli  # noqa: E402
from nlswarm_mj.app.seeds import parse_seeds  # noqa: E402

COMMANDS = ("form a circle around agent 1", "form a square at the center", "form a line at the top")
CHECKPOINT = "nlswarm_mj/checkpoints/holonomic-kinematic-rl.safetensors"
OUT = Path(__file__).resolve().parent / "results" / "rl-settle"


def run_once(text: str, seed: int, checkpoint: str, sim: str) -> dict:
    """One ``nlswarm run``: its exit status and the figures of its JSON."""
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "run.json"
        argv = ["run", text, "--checkpoint", checkpoint, "--sim", sim, "--seed", str(seed),
                "--no-video", "--no-plot", "--out", folder, "--json", str(out)]
        with contextlib.redirect_stdout(io.StringIO()) as printed:
            status = cli.main(argv)
        record = json.loads(out.read_text()) if out.is_file() else {}
    segments = record.get("segments") or [record]
    last = segments[-1]
    return {"text": text, "seed": seed, "exit_status": status, "reached": status == 0,
            "time_to_formation_s": last.get("time_to_formation_s"), "success_rate": last.get("success_rate"),
            "mean_final_distance": last.get("mean_final_distance"), "printed": printed.getvalue().splitlines()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--label", required=True, help="names the results file (before/after)")
    parser.add_argument("--seeds", default="105-109")
    parser.add_argument("--sim", default="kinematic", choices=("kinematic", "mujoco"))
    parser.add_argument("--checkpoint", default=CHECKPOINT)
    parser.add_argument("--commands", nargs="+", default=list(COMMANDS), help="texts (default: COMMANDS)")
    args = parser.parse_args(argv)
    seeds = parse_seeds([args.seeds])
    runs = []
    for text in args.commands:
        for seed in seeds:
            r = run_once(text, seed, args.checkpoint, args.sim)
            runs.append(r)
            print(f"{text!r} seed {seed}: exit {r['exit_status']}, time {r['time_to_formation_s']}, "
                  f"success {r['success_rate']}, final {r['mean_final_distance']}", flush=True)
    reached = sum(r["reached"] for r in runs)
    print(f"reached {reached}/{len(runs)}")
    OUT.mkdir(parents=True, exist_ok=True)
    write_json(OUT / f"run-{args.label}-{args.sim}.json",
               {"checkpoint": args.checkpoint, "sim": args.sim, "seeds": list(seeds), "commands": args.commands,
                "reached": reached, "runs": runs})
    return 0


if __name__ == "__main__":
    sys.exit(main())
