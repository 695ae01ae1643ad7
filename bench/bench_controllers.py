"""tank and bicycle CML controllers, from the source paper's plain CML to the shipped options.

Run:  .venv/bin/python bench/bench_controllers.py [--types tank bicycle] [--sims kinematic mujoco]
      [--episodes 10] [--agents 10] [--out bench/results/controllers-table]

For each robot type and simulator, the rows add one change at a time, on the same seeds (training
seed 0, evaluation seed 0: the same 100 start/target pairs for every row, as ``nlswarm evaluate
--episodes 10 --agents 10``). A row that changes only planner options re-uses the previous row's
trained CML; a row that changes the coding, the observation code or the lattice trains a new one
(from the same exploration where the lattice is the same). Figures are those of
``nlswarm_mj.app.evaluation``: success (final distance <= one 0.5 m cell), path-length ratio (node hops
until first entering the goal cell / BFS hops on the graph the exploration revealed; successful
robots), stuck rate, collisions. Writes ``<out>.json`` and ``<out>.md`` (a markdown table); rows already in
``<out>.json`` that this run does not redo are kept, so simulators and rows can be run one at a time.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import torch

from nlswarm_mj.app import training
from nlswarm_mj.control.controller import PlannerOptions

PAPER_OUTCOME = {"tank": "spun in place, did not converge", "bicycle": "oscillated, did not converge"}
"""What the source paper reports for its CML on these robots (no figures given)."""

TRAIN = {"batch_size": 256, "lr": 0.3, "n_minibatches": 12000, "eval_every": 2000, "n_transitions": 80000}
"""Training budget shared by every row (so rows differ only in what the row names)."""


@dataclass(frozen=True)
class Step:
    """One row: what changed, the training settings and the planner options."""

    label: str
    learn: dict | None = field(default_factory=dict)
    """Training settings over ``TRAIN``; None = the shipped default checkpoint, as it is."""
    planner: PlannerOptions | None = field(default_factory=PlannerOptions)
    """Planner options; None = the checkpoint's own."""


PAPER = PlannerOptions(goal="paper")
HOLD = dict(hold=True, revisit_memory=8)


def steps(agent_type: str) -> list[Step]:
    """The rows for one robot type, cumulative: each adds one change to the row before it."""
    k = 3 if agent_type == "tank" else 2  # bicycle: 48 heading codes make 3-step sequences slow, 2 did as well
    onehot = {"coding": "plain", "observation": "onehot", "n_headings": 8, "dim": 512}
    heading = {**onehot, "coding": "heading"}
    factored = {**heading, "observation": "factored", "dim": 256}
    rows = [
        Step("plain CML as the paper built it (plain codes, one-hot, goal 'paper', greedy)", onehot, PAPER),
        Step("+ heading-conditioned codes", heading, PAPER),
        Step("+ goal 'cell' (mean of the target cell's headings)", heading, replace(PAPER, goal="cell")),
        Step(f"+ {k}-step latent lookahead", heading, PlannerOptions(goal="cell", lookahead=k)),
        Step("+ goal 'nearest' (goal set, nearest member)", heading, PlannerOptions(goal="nearest", lookahead=k)),
        Step("+ factored population-coded observation", factored, PlannerOptions(goal="nearest", lookahead=k)),
        Step("+ hold per node, revisit memory 8", factored, PlannerOptions(goal="nearest", lookahead=k, **HOLD)),
        Step("+ approach inside the goal cell", factored,
             PlannerOptions(goal="nearest", lookahead=k, approach=True, **HOLD)),
    ]
    if agent_type == "tank":
        aligned = PlannerOptions(goal="nearest", lookahead=k, approach=True, align=True, **HOLD)
        rows += [Step("+ aligned turns and drives", factored, aligned),
                 Step("+ commit: a drive is kept while it closes in", factored, replace(aligned, commit=True)),
                 Step("+ 4 heading bins, aligned exploration, trained here from scratch",
                      {**factored, "n_headings": 4, "explore_align": True}, replace(aligned, commit=True)),
                 Step("shipped: + 4 heading bins, aligned exploration (MuJoCo: kinematic map fine-tuned)", None, None)]
    else:
        bearing = PlannerOptions(goal="bearing", lookahead=k, **HOLD)
        pose = {**heading, "observation": "pose", "heading_weight": 2.0, "dim": 256}
        rows += [Step("goal 'bearing' (heading towards the target) instead of 'nearest', approach off", factored, bearing),
                 Step("+ pose code, fixed encoding, only W_v learned (heading weight 2)", pose, bearing),
                 Step("shipped checkpoint (pose code, goal 'bearing', lookahead 2, hold, revisit 8)", None, None)]
    return rows


def run(agent_type: str, sim: str, episodes: int, agents: int, only: list[int] | None = None) -> list[dict]:
    """The rows of ``steps(agent_type)`` on ``sim`` (those numbered in ``only``, all when None)."""
    rows: list[dict] = []
    explored: dict[tuple, object] = {}
    trained: dict[tuple, training.Trained] = {}
    for number, step in enumerate(steps(agent_type)):
        if only is not None and number not in only:
            continue
        if step.learn is None:
            shipped = training.load_default(agent_type, sim)
            result = shipped.evaluate(episodes=episodes, seed=0, n_agents=agents, max_steps=400)
            rows.append({"agent_type": agent_type, "sim": sim, "step": step.label, "learn": shipped.config.to_dict(),
                         "planner": vars(shipped.controller.options), "train_s": None, **result.as_dict()})
            print(f"{agent_type:8s} {sim:9s} {step.label[:60]:60s} success {100 * result.success_rate:5.1f} %  "
                  f"ratio {_ratio(result.path_length_ratio)}", flush=True)
            continue
        settings = {**TRAIN, **step.learn}
        config = training.LearnConfig(agent_type=agent_type, sim=sim, seed=0, planner=step.planner, **settings)
        key = tuple(sorted(settings.items()))
        start = time.perf_counter()
        if key not in trained:
            world = (config.n_headings, config.explore_align)
            if world not in explored:
                explored[world] = training.explore_for(config)
            trained[key] = training.learn(config, progress=False, transitions=explored[world])
        train_s = time.perf_counter() - start
        result = trained[key].evaluate(episodes=episodes, seed=0, n_agents=agents, max_steps=400,
                                       options=step.planner)
        rows.append({"agent_type": agent_type, "sim": sim, "step": step.label, "learn": settings,
                     "planner": vars(step.planner), "train_s": round(train_s, 1), **result.as_dict()})
        print(f"{agent_type:8s} {sim:9s} {step.label[:60]:60s} success {100 * result.success_rate:5.1f} %  "
              f"ratio {_ratio(result.path_length_ratio)}", flush=True)
    return rows


def markdown(rows: list[dict]) -> str:
    """The side-by-side table: the paper's outcome, then every row, per type and simulator."""
    lines = ["| robot | simulator | controller | success | path-length ratio | stuck | collisions |",
             "|---|---|---|---|---|---|---|"]
    seen = set()
    for r in rows:
        if (r["agent_type"], r["sim"]) not in seen:
            seen.add((r["agent_type"], r["sim"]))
            lines.append(f"| {r['agent_type']} | {r['sim']} | source paper (reported) | "
                         f"{PAPER_OUTCOME[r['agent_type']]} | – | – | – |")
        lines.append(f"| {r['agent_type']} | {r['sim']} | {r['step']} | {100 * r['success_rate']:.0f} % | "
                     f"{_ratio(r['path_length_ratio'])} | {100 * r['stuck_rate']:.0f} % | {r['collisions']} |")
    return "\n".join(lines) + "\n"


def _merge(earlier: list[dict], new: list[dict]) -> list[dict]:
    """Earlier rows overwritten by the new ones of the same robot, simulator and step; rows whose step
    is no longer in ``steps()`` dropped; in table order (robot, simulator, step number)."""
    sims = ("kinematic", "mujoco")
    numbers = {(t, label): i for t in PAPER_OUTCOME for i, label in enumerate(s.label for s in steps(t))}
    by_key = {(r["agent_type"], r["sim"], r["step"]): r for r in earlier + new
              if (r["agent_type"], r["step"]) in numbers}
    return sorted(by_key.values(), key=lambda r: (list(PAPER_OUTCOME).index(r["agent_type"]),
                                                 sims.index(r["sim"]), numbers[(r["agent_type"], r["step"])]))


def _ratio(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--types", nargs="+", default=["tank", "bicycle"], choices=["tank", "bicycle"])
    parser.add_argument("--sims", nargs="+", default=["kinematic", "mujoco"], choices=["kinematic", "mujoco"])
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--agents", type=int, default=10)
    parser.add_argument("--rows", type=int, nargs="+", help="row numbers to run (default all; 0 = the paper's CML)")
    parser.add_argument("--out", default="bench/results/controllers-table", help="path prefix of the .json and .md written")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows = [row for t in args.types for s in args.sims for row in run(t, s, args.episodes, args.agents, args.rows)]
    out = Path(args.out)
    if out.with_suffix(".json").is_file():  # keep the rows of an earlier run that this run did not redo
        rows = _merge(json.loads(out.with_suffix(".json").read_text())["rows"], rows)
    out.with_suffix(".json").write_text(json.dumps({"rows": rows}, indent=2) + "\n")
    out.with_suffix(".md").write_text(markdown(rows))
    print(markdown(rows))


if __name__ == "__main__":
    main()
