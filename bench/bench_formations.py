"""The formation matrix: everyday commands × unseen seeds × swarms × simulators, as `nlswarm run` does them.

Run:  .venv/bin/python bench/bench_formations.py [--sims kinematic mujoco] [--swarms mixed tank bicycle]
      [--seeds 100-104] [--commands 0 2 5 | "form a star in the center" ...] [--resume]
      [--out bench/results/formations]

Every episode is one ``nlswarm run TEXT --agent-type SWARM --sim SIM --seed SEED`` with the run's
defaults (10 robots, gating on with run's gate, 600 periods per command, the shipped controllers):
``pipeline.run_commands`` on the text's commands (``sequence.parse_sequence``). A cell is one
(simulator, swarm, command) over the seeds; the summary pools a (simulator, swarm) over its
commands and seeds. Per cell and pooled:

- **formations reached**: episodes in which every command's formation was reached (every robot
  within one cell of its target and stopped), k/n with the Wilson 95 % interval
  (``nlswarm_mj.app.seeds``); an episode that ended before forming counts as not reached: its
  object agent found no room, or the shape did not fit beside the object agent where it stood
  (``nlswarm run`` refuses that as a user error; here it is a place the task controller fails);
- **placed per robot type**: of every (command, formation robot) of that type, the share within
  one cell of its target when the command ended;
- **time to formation**: median over the reached episodes of the simulated time from the start
  of the episode until its last formation was reached (s);
- **collisions**: robot-periods in contact with a wall, obstacle or robot, per episode;
- **missed robots by diagnosis**: ``nlswarm_mj.app.diagnosis`` (not stopped, timed out, gated,
  stuck, orbiting).

Writes ``<out>.json`` (config, every episode, the summary) after every episode, atomically, and
``<out>.md`` at the end. ``--resume`` keeps the episodes already in ``<out>.json`` (same robots,
periods and gating) and runs only the missing ones, so a long run can be split or restarted.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from nlswarm_mj.app import diagnosis
from nlswarm_mj.app.pipeline import EpisodeResult, RoomNotReached, RunConfig, run_commands
from nlswarm_mj.app.seeds import REPORT_SEEDS, interval_json, parse_seeds, wilson
from nlswarm_mj.app.sequence import parse_sequence

COMMANDS: tuple[str, ...] = (
    "form a circle around agent 1",
    "surround agent 4",
    "form a line at the top, then a circle around agent 3",
    "form a square in the top left corner",
    "make a triangle below agent 2",
    "form a hexagon on the right side",
    "line up left of agent 7",
    "form a star in the center",
    "form a pentagon in the bottom right corner",
    "make a diamond above agent 5",
)
"""The fixed matrix of everyday commands: the README's examples (the first three), shapes at
corners and sides, beside agents, in the centre."""

SWARMS: tuple[str, ...] = ("mixed", "tank", "bicycle")
"""``--agent-type`` of each swarm (mixed: holonomic, tank, bicycle in turn)."""

SIMS: tuple[str, ...] = ("kinematic", "mujoco")
TYPES: tuple[str, ...] = ("holonomic", "tank", "bicycle")
RUN = RunConfig()
"""``nlswarm run``'s defaults: what every episode runs with, but for swarm, simulator and seed."""


def episode_record(sim: str, swarm: str, text: str, seed: int) -> dict[str, Any]:
    """Run one episode and keep what the summary needs (and the per-robot diagnosis)."""
    config = RunConfig(agent_type=swarm, sim=sim, seed=seed)
    record: dict[str, Any] = {"sim": sim, "swarm": swarm, "command": text, "seed": seed}
    try:
        result = run_commands(text, parse_sequence(text), config)
    except (RoomNotReached, ValueError) as failure:  # no room for the object agent, or no fit beside it
        types = config.agent_types()
        kind = "room not reached" if isinstance(failure, RoomNotReached) else "does not fit"
        record.update(reached=False, time_to_formation_s=None, collisions=None, wall_s=None, error=str(failure),
                      failure=kind,
                      placed={t: 0 for t in TYPES}, targets={t: sum(k == t for k in types) for t in TYPES},
                      missed=[])  # fmt: skip
        return record
    record.update(episode_figures(result))
    return record


def episode_figures(result: EpisodeResult) -> dict[str, Any]:
    placed = {t: 0 for t in TYPES}
    targets = {t: 0 for t in TYPES}
    for segment in result.segments:
        for i, d in enumerate(segment.final_distances):
            if np.isfinite(d):
                kind = result.agent_types[i]
                targets[kind] += 1
                placed[kind] += bool(d <= segment.success_radius)
    reached = all(s.reached for s in result.segments)
    last = result.last
    return {
        "reached": reached,
        "time_to_formation_s": (last.start_step + last.reached_at) * result.control_dt if reached else None,
        "collisions": result.collisions, "wall_s": result.wall_s, "steps": result.steps,
        "placed": placed, "targets": targets,
        "missed": [{"segment": k, **m.as_dict()} for k, s in enumerate(result.segments) for m in result.missed(s)],
    }  # fmt: skip


def summarise(episodes: list[dict[str, Any]]) -> dict[str, Any]:
    """Reached k/n with its interval, placed per type, median time, collisions, diagnosis counts."""
    n = len(episodes)
    k = sum(e["reached"] for e in episodes)
    times = [e["time_to_formation_s"] for e in episodes if e["time_to_formation_s"] is not None]
    collisions = [e["collisions"] for e in episodes if e["collisions"] is not None]
    placed = {}
    for t in TYPES:
        total = sum(e["targets"].get(t, 0) for e in episodes)
        hits = sum(e["placed"].get(t, 0) for e in episodes)
        placed[t] = None if not total else {"placed": hits, "targets": total, "rate": hits / total,
                                            "ci95": interval_json(wilson(hits, total))}  # fmt: skip
    misses = [diagnosis.Miss(**{key: m[key] for key in ("agent", "type", "distance_m", "reason", "detail")})
              for e in episodes for m in e["missed"]]  # fmt: skip
    return {
        "episodes": n, "reached": k, "reached_rate": k / n if n else None,
        "reached_ci95": interval_json(wilson(k, n)),
        "placed": placed,
        "median_time_to_formation_s": float(np.median(times)) if times else None,
        "collisions_per_episode": float(np.mean(collisions)) if collisions else None,
        "failed_before_forming": {kind: sum(e.get("failure") == kind for e in episodes)
                                  for kind in ("room not reached", "does not fit")},
        "missed": diagnosis.counts(misses),
        "missed_by_type": {t: diagnosis.counts([m for m in misses if m.type == t]) for t in TYPES},
    }  # fmt: skip


def summary(episodes: list[dict[str, Any]]) -> dict[str, Any]:
    """Per (sim, swarm), per (sim, swarm, command), per sim."""
    def group(*keys: str) -> dict[str, Any]:
        out: dict[str, list] = {}
        for e in episodes:
            out.setdefault(" / ".join(str(e[k]) for k in keys), []).append(e)
        return {name: summarise(part) for name, part in out.items()}

    return {"by_sim_swarm": group("sim", "swarm"), "by_cell": group("sim", "swarm", "command"),
            "by_sim": group("sim")}  # fmt: skip


def _pct(entry: dict | None) -> str:
    return "—" if entry is None else f"{100 * entry['rate']:.1f} % ({entry['placed']}/{entry['targets']})"


def markdown(data: dict[str, Any]) -> str:
    """The tables of ``<out>.md``."""
    s = data["summary"]
    reasons = " / ".join(diagnosis.REASONS)
    lines = [
        f"Seeds {', '.join(map(str, data['config']['seeds']))}; {len(data['config']['commands'])} commands; "
        f"{RUN.n_agents} robots, gating on (±{RUN.gate_cone_deg:g}°, {RUN.clearance:g} m), {RUN.steps} periods per command, "
        "shipped controllers.",
        "",
        f"| simulator | swarm | formations reached [95 % CI] | placed: holonomic | tank | bicycle "
        f"| time to formation (median) | collisions / episode | missed: {reasons} |",
        "|---|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for name, row in list(s["by_sim_swarm"].items()) + [(f"{k} / all", v) for k, v in s["by_sim"].items()]:
        sim, swarm = name.split(" / ")
        lo, hi = row["reached_ci95"]
        time_cell = "—" if row["median_time_to_formation_s"] is None else f"{row['median_time_to_formation_s']:.1f} s"
        coll = "—" if row["collisions_per_episode"] is None else f"{row['collisions_per_episode']:.1f}"
        missed = " / ".join(str(row["missed"][r]) for r in diagnosis.REASONS)
        bold = "**" if swarm == "all" else ""
        lines.append(
            f"| {bold}{sim}{bold} | {bold}{swarm}{bold} | {row['reached']}/{row['episodes']} "
            f"[{100 * lo:.0f}–{100 * hi:.0f} %] | {_pct(row['placed']['holonomic'])} | {_pct(row['placed']['tank'])} | "
            f"{_pct(row['placed']['bicycle'])} | {time_cell} | {coll} | {missed} |"
        )
    groups = list(s["by_sim_swarm"])
    lines += ["", "Formations reached per command (k of the seeds):", "",
              "| command | " + " | ".join(groups) + " |", "|---|" + "---:|" * len(groups)]  # fmt: skip
    for text in data["config"]["commands"]:
        cells = []
        for g in groups:
            row = s["by_cell"].get(f"{g} / {text}")
            cells.append("—" if row is None else f"{row['reached']}/{row['episodes']}")
        lines.append(f"| {text} | " + " | ".join(cells) + " |")
    for sim, row in s["by_sim"].items():
        for kind, count in row["failed_before_forming"].items():
            if count:
                why = ("the object agent found no room" if kind == "room not reached"
                       else "the shape did not fit beside the object agent where it stood")
                lines += ["", f"{sim}: {count} episode(s) ended before forming, {kind}: {why} (counted not reached; "
                              "their robots count as not placed)."]
    return "\n".join(lines) + "\n"


def write_json(path: Path, payload: dict[str, Any]) -> None:
    """``payload`` as JSON at ``path``, atomically (a temporary file, then a rename)."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(payload, indent=2) + "\n")
    os.replace(tmp, path)


def _commands(picks: list[str] | None) -> tuple[str, ...]:
    """``--commands``: indices into :data:`COMMANDS` or texts of their own."""
    if not picks:
        return COMMANDS
    return tuple(COMMANDS[int(p)] if p.isdigit() and int(p) < len(COMMANDS) else p for p in picks)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sims", nargs="+", default=list(SIMS), choices=SIMS)
    parser.add_argument("--swarms", nargs="+", default=list(SWARMS), choices=SWARMS)
    parser.add_argument("--seeds", nargs="+", default=[f"{REPORT_SEEDS[0]}-{REPORT_SEEDS[-1]}"],
                        help="seeds and ranges (default: the never-tuned 100-104)")
    parser.add_argument("--commands", nargs="+", help="indices into COMMANDS or command texts (default: all)")
    parser.add_argument("--resume", action="store_true", help="keep the episodes already in <out>.json")
    parser.add_argument("--out", default="bench/results/formations", help="<out>.json and <out>.md")
    args = parser.parse_args(argv)
    try:
        seeds = parse_seeds(args.seeds)
        commands = _commands(args.commands)
        for text in commands:
            parse_sequence(text)  # refused now, not after an hour of episodes
    except ValueError as error:
        print(f"bench_formations: error: {error}", file=sys.stderr)
        return 2
    import torch

    torch.set_num_threads(1)  # as the CLI: the CML's matrices are small
    out = Path(args.out)
    if not out.parent.is_dir():
        print(f"bench_formations: error: folder {str(out.parent)!r} does not exist", file=sys.stderr)
        return 2
    world = {"n_agents": RUN.n_agents, "steps": RUN.steps, "gating": RUN.gating, "clearance": RUN.clearance,
             "gate_cone_deg": RUN.gate_cone_deg}  # fmt: skip
    episodes: list[dict[str, Any]] = []
    json_path = out.with_suffix(".json")
    if args.resume and json_path.is_file():
        old = json.loads(json_path.read_text())
        if old["config"]["world"] != world:
            print(f"bench_formations: error: {json_path} was run with {old['config']['world']}, not {world}",
                  file=sys.stderr)  # fmt: skip
            return 2
        episodes = old["episodes"]
    done = {(e["sim"], e["swarm"], e["command"], e["seed"]) for e in episodes}
    todo = [(sim, swarm, text, seed) for sim in args.sims for swarm in args.swarms for text in commands
            for seed in seeds if (sim, swarm, text, seed) not in done]  # fmt: skip
    all_seeds = sorted({*seeds, *(e["seed"] for e in episodes)})
    all_commands = list(dict.fromkeys([*commands, *(e["command"] for e in episodes)]))
    config = {"seeds": all_seeds, "commands": all_commands, "world": world}
    started = time.perf_counter()
    for n, (sim, swarm, text, seed) in enumerate(todo, 1):
        record = episode_record(sim, swarm, text, seed)
        episodes.append(record)
        write_json(json_path, {"config": config, "episodes": episodes, "summary": summary(episodes)})
        missed = ", ".join(f"{m['agent']} {m['type']} {m['reason']}" for m in record["missed"]) or "none"
        print(f"[{n}/{len(todo)} {time.perf_counter() - started:.0f} s] {sim} {swarm} seed {seed} {text!r}: "
              f"{'reached' if record['reached'] else 'NOT reached'}; missed: {missed}", file=sys.stderr, flush=True)
    data = {"config": config, "episodes": episodes, "summary": summary(episodes)}
    write_json(json_path, data)
    md = markdown(data)
    tmp = out.with_suffix(".md.tmp")
    tmp.write_text(md)
    os.replace(tmp, out.with_suffix(".md"))
    print(md, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
