"""The ``nlswarm`` command line: one program, thin subcommands over the library.

Every user mistake (bad text, unknown agent type, missing checkpoint, no EGL) ends as one line
on stderr and exit code 2; set ``NLSWARM_DEBUG=1`` to see the traceback instead. A run whose
formation was not reached is no mistake of the user's: ``nlswarm run`` prints who missed and why
(``diagnosis``) and exits 1.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import nlp
from nlswarm_mj.agents import AGENT_TYPES
from nlswarm_mj.sim.backends import BACKENDS

EXIT_USER_ERROR = 2

DESCRIPTION = ("Natural-language control of a simulated robot swarm: text -> command -> one target per "
               "robot -> Cognitive Map Learner controllers -> MuJoCo physics or the kinematic baseline.")
"""The top-level --help text (plain: argparse prints it as it is)."""

EPILOG = ("Every user mistake ends as one line on stderr and exit code 2; set NLSWARM_DEBUG=1 to see "
          "the traceback instead. nlswarm run exits 1 when a formation was not reached, naming the robots "
          "that missed and why. Each subcommand has its own --help.")


class UserError(ValueError):
    """A mistake the user can fix; printed as one line, never as a traceback."""


def write_json(path: str | os.PathLike[str], payload: dict[str, Any]) -> None:
    """Write ``payload`` as JSON atomically (temp file, then rename), so no half-written file is left."""
    target = Path(path)
    if target.exists() and target.is_dir():
        raise UserError(f"--json {str(path)!r} is a folder; give a file path")
    if not target.parent.exists():
        raise UserError(f"--json {str(path)!r}: folder {str(target.parent)!r} does not exist")
    tmp = target.with_name(f".{target.name}.tmp")
    tmp.write_text(json.dumps(payload, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, target)


def _cmd_parse(args: argparse.Namespace) -> int:
    """One command prints as a JSON object, a sequence ("..., then ...") as a list of them: the
    same reading of the text as ``nlswarm run`` (``sequence.parse_sequence``)."""
    from nlswarm_mj.app.sequence import parse_sequence

    commands = [command.as_dict() for command in parse_sequence(args.text, backend=args.backend)]
    parsed = commands[0] if len(commands) == 1 else commands
    print(json.dumps(parsed))
    if args.json:
        key = "command" if len(commands) == 1 else "commands"
        write_json(args.json, {"text": args.text, "backend": args.backend, key: parsed})
    return 0


def _planner_options(args: argparse.Namespace, base):
    """Planner options from the command line (a flag per ``PlannerOptions`` field, same name), on top
    of a checkpoint's own, or of the source paper's planner with ``--paper-planner``."""
    from dataclasses import fields, replace

    from nlswarm_mj.control.controller import PlannerOptions

    if getattr(args, "paper_planner", False):
        base = PlannerOptions.paper()
    changes = {f.name: getattr(args, f.name) for f in fields(PlannerOptions) if getattr(args, f.name, None) is not None}
    if base is None:  # only asked whether any planner flag was given
        return changes
    return replace(base, **changes)


RECIPE_FLAGS: dict[str, str] = {
    "coding": "coding", "headings": "n_headings", "minibatches": "n_minibatches", "observation": "observation",
    "heading_weight": "heading_weight", "batch_size": "batch_size", "lr": "lr", "dim": "dim",
    "eval_every": "eval_every", "explore_align": "explore_align", "warm_start": "warm_start",
}
"""``nlswarm train`` flags (dest) and the ``LearnConfig`` field each sets over the shipped recipe."""


def _train_config(args: argparse.Namespace):
    """The run's ``LearnConfig``: the shipped controller's recipe for the type and simulator, the
    given flags over it, the arena's exploration (scaled with the area for a flat map)."""
    from dataclasses import replace

    from nlswarm_mj.app import training

    base = training.shipped_recipe(args.agent_type, args.sim)
    given = {field: getattr(args, dest) for dest, field in RECIPE_FLAGS.items() if getattr(args, dest) is not None}
    exploration = {} if args.hierarchical else training.arena_exploration(base, args.arena)
    if args.transitions is not None:
        exploration["n_transitions"] = args.transitions
    return replace(base, seed=args.seed, arena_size=args.arena, planner=_planner_options(args, base.planner),
                   obstacles=OBSTACLE_LAYOUT if args.obstacles else (), **exploration, **given)


def _cmd_train(args: argparse.Namespace) -> int:
    from nlswarm_mj.app import training

    config = _train_config(args)
    out = Path(args.out) if args.out else training.default_checkpoint(args.agent_type, args.sim, args.arena)
    if not out.parent.is_dir():
        raise UserError(f"--out {str(out)!r}: folder {str(out.parent)!r} does not exist")
    from nlswarm_mj.app.hierarchical_training import learn_and_save

    trained = learn_and_save(config, out, args.hierarchical, args.block, progress=not args.quiet)
    log = trained.log
    print(f"saved {out}  (kept the model of minibatch {log.best_minibatch}: mean final distance "
          f"{log.kept_distance:.3f} m, lowest seen {log.best_distance:.3f} m; "
          f"{trained.transitions} transitions, {log.wall_time_s:.1f} s)")
    if args.log:
        log.save(args.log)
    if args.plot:
        from nlswarm_mj.app.figures import training_figure

        training_figure(log, args.plot, title=f"CML training: {args.agent_type} on {args.sim}")
    if args.json:
        write_json(args.json, {"checkpoint": str(out), "config": config.to_dict(), "log": log.to_dict()})
    return 0


def _cmd_rl(args: argparse.Namespace) -> int:
    """``nlswarm rl train``: train the deep-RL baseline's policy for one robot type."""
    from nlswarm_mj.app.rl_checkpoint import save_rl
    from nlswarm_mj.app.rl_training import RLConfig, learn_rl

    out = Path(args.out)
    if not out.parent.is_dir():
        raise UserError(f"--out {str(out)!r}: folder {str(out.parent)!r} does not exist")
    if args.plot:
        from nlswarm_mj.app.figures import check_figure_path

        check_figure_path(args.plot)
    tuned = {k: getattr(args, k) for k in ("lr", "ent_coef", "width", "depth", "swarms", "n_steps", "transitions")
             if getattr(args, k) is not None}
    warm = None
    if args.sim == "kinematic":
        if args.warm_start is not None:
            raise UserError("--warm-start is for --sim mujoco (fine-tuning a kinematic policy there)")
    elif args.warm_start != "none":
        from nlswarm_mj.app.rl_checkpoint import load_warm_start

        warm, tuned = load_warm_start(args.warm_start, args.agent_type, tuned)
    config = RLConfig.for_type(args.agent_type, sim=args.sim, seed=args.seed,
                               budget_s=args.budget_s if args.budget_s > 0 else None, **tuned)
    trained = learn_rl(config, progress=not args.quiet, warm_start=warm)
    save_rl(trained, out)
    rates = [p["arrival_rate"] for p in trained.curve if math.isfinite(p["arrival_rate"])]
    last = f"{100 * rates[-1]:.0f} %" if rates else "n/a"
    print(f"saved {out}  ({trained.env_samples} env samples in {trained.wall_time_s:.1f} s; robots arrived in "
          f"the last finished training episodes: {last})")
    if args.plot:
        from nlswarm_mj.app.figures import rl_curve_figure

        rl_curve_figure(trained.curve, args.plot, title=f"masked PPO: {args.agent_type} on {args.sim}")
    if args.json:
        write_json(args.json, {"checkpoint": str(out), "config": config.to_dict(), "wall_time_s": trained.wall_time_s,
                               "env_samples": trained.env_samples, "curve": trained.curve})
    return 0


def _refuse_other_agent_type(checkpoint: str | Path, trained, agent_type: str) -> None:
    """A checkpoint drives the robot type it was trained for: asking for another is a user error."""
    if trained.config.agent_type != agent_type:
        raise UserError(f"--checkpoint {str(checkpoint)!r} is for {trained.config.agent_type} robots, "
                        f"not --agent-type {agent_type}")


def _load_trained(args: argparse.Namespace):
    from nlswarm_mj.app import training
    from nlswarm_mj.app.rl_checkpoint import load_any
    from nlswarm_mj.app.rl_training import RLTrained

    arena = getattr(args, "arena", None)
    if args.checkpoint:
        trained = load_any(args.checkpoint)
        if args.agent_type is not None:
            _refuse_other_agent_type(args.checkpoint, trained, args.agent_type)
        if arena is not None:
            training.refuse_other_arena(trained, args.checkpoint, arena)
    else:
        trained = training.load_default(args.agent_type or "holonomic", args.sim or "mujoco",
                                        arena_size=training.DEFAULT_ARENA if arena is None else arena)
    if isinstance(trained, RLTrained):
        if getattr(args, "paper_planner", False) or _planner_options(args, None):
            raise UserError(f"--checkpoint {str(args.checkpoint)!r} is an RL policy: the CML planner flags do not apply to it")
        return trained
    return trained.with_options(_planner_options(args, trained.controller.options))


def _seeds(args: argparse.Namespace) -> tuple[int, ...]:
    """``--seeds`` (numbers and ranges, e.g. ``100-104``), else the one ``--seed``."""
    from nlswarm_mj.app.seeds import parse_seeds

    return parse_seeds(args.seeds) if args.seeds else (args.seed,)


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from dataclasses import asdict

    from nlswarm_mj.app import evaluation
    from nlswarm_mj.app.rl_training import RLTrained
    from nlswarm_mj.sim.world import Obstacle

    trained = _load_trained(args)
    # without --sim: the simulator the checkpoint was trained on; with it, e.g. a kinematic map on MuJoCo
    sim = args.sim or trained.config.sim
    # without --obstacles: the world the checkpoint was trained in (open for the shipped ones)
    obstacles = tuple(Obstacle(x, y) for x, y in OBSTACLE_LAYOUT) if args.obstacles else None
    gate = {"clearance": args.clearance, "gate_cone": None if args.gate_cone is None else math.radians(args.gate_cone)}
    seeds = _seeds(args)
    runs = evaluation.evaluate_seeds(
        lambda seed: trained.evaluate(episodes=args.episodes, seed=seed, n_agents=args.agents,
                                      max_steps=args.steps, gating=args.gating, obstacles=obstacles,
                                      world={"backend": sim, **{k: v for k, v in gate.items() if v is not None}}),
        seeds)  # fmt: skip
    result = runs.pooled
    payload = {
        "agent_type": trained.config.agent_type, "sim": sim, "trained_on": trained.config.sim,
        "arena_size": trained.config.arena_size, "gating": args.gating,
        "obstacles": bool(args.obstacles or getattr(trained.config, "obstacles", ())), "clearance": args.clearance,
        "gate_cone_deg": args.gate_cone, "coding": getattr(trained.config, "coding", None),
        "controller": "rl" if isinstance(trained, RLTrained) else "cml",
        "planner": asdict(trained.controller.options), "seed": seeds[0] if len(seeds) == 1 else None,
        "episodes_per_seed": args.episodes, **runs.as_dict(),
    }
    if args.gating:
        from nlswarm_mj.app.standing_robots import DEFINITION

        payload["path_length_ratio_standing_reference"] = DEFINITION
    ratio = "n/a" if result.path_length_ratio is None else f"{result.path_length_ratio:.3f}"
    trained_on = "" if sim == trained.config.sim else f", map trained on {trained.config.sim}"
    over = f"seed {seeds[0]}" if len(seeds) == 1 else f"{len(seeds)} seeds, pooled"
    print(f"{payload['agent_type']} on {sim} ({result.robots} robots, {over}, gating {'on' if args.gating else 'off'}{trained_on}): "
          f"success {100 * result.success_rate:.1f} %, mean final distance {result.mean_final_distance:.3f} m, "
          f"path-length ratio {ratio}"
          + ("" if result.path_length_ratio_standing is None else
             f" ({result.path_length_ratio_standing:.3f} against the robots as they stood, cells within "
             f"{result.blocked_radius_m:.2f} m of their starts blocked)")
          + f", stuck {100 * result.stuck_rate:.1f} %, collisions {result.collisions}")
    for line in evaluation.seeds_table(runs):
        print("  " + line)
    seen = payload["seen_seeds"]
    if seen:
        print(f"  note: seed{'s' if len(seen) > 1 else ''} {', '.join(map(str, seen))} "
              f"{'were' if len(seen) > 1 else 'was'} used while developing (docs/seeds.md); "
              "report figures on seeds nobody tuned on (docs/seeds.md names the fresh ones)")
    if args.json:
        write_json(args.json, payload)
    return 0


def _run_config(args: argparse.Namespace, render: bool, steps: int | None = None):
    """The pipeline's RunConfig from the world flags of run/play."""
    from nlswarm_mj.app.pipeline import RunConfig

    return RunConfig(n_agents=args.agents, agent_type=args.agent_type, sim=args.sim,
                     parser=args.backend, gating=args.gating, steps=steps or args.steps, seed=args.seed,
                     render=render, camera=args.camera, arena_size=args.arena, goal_swap=args.goal_swap)


def _episode_files(args: argparse.Namespace):
    """Output files of run/play: the named ones, else all three in the default run folder; the
    paths plot in that folder too unless named or --no-plot."""
    from nlswarm_mj.app.episode_files import EpisodeFiles
    from nlswarm_mj.app.pipeline import default_output_dir

    folder = args.out or default_output_dir(args.text)
    return EpisodeFiles.resolve(args.video, args.plot, args.json, folder, want_video=not args.no_video,
                                want_plot=not args.no_plot)


EXIT_NOT_REACHED = 1
"""``nlswarm run``'s exit status when a formation was not reached (2 stays for user mistakes)."""


def _finish_episode(episode, files, fail_unreached: bool = False) -> int:
    """Run ``episode`` (a function of where its frames go) with its video streamed to the file
    as it is rendered, print the parsed commands and the result table (with the robots that
    missed and why), write the other files; with ``fail_unreached``, exit 1 when a formation
    was not reached."""
    from nlswarm_mj.app.episode_files import run_and_write, summary_lines
    from nlswarm_mj.app.pipeline import RoomNotReached

    try:
        result, written = run_and_write(episode, files)
    except RoomNotReached as failure:  # the controllers failed, not the user
        if not fail_unreached:
            raise
        print(f"formation not reached: {failure}")
        return EXIT_NOT_REACHED
    for line in summary_lines(result):
        print(line)
    if written:
        print("wrote " + ", ".join(written.values()))
    if fail_unreached and not all(segment.reached for segment in result.segments):
        return EXIT_NOT_REACHED
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from nlswarm_mj.app.sequence import run_sequence

    files = _episode_files(args)
    config = _run_config(args, render=files.video is not None)
    return _finish_episode(lambda sink: run_sequence(args.text, config, args.checkpoint,
                                                     train_missing=args.train_missing, frame_sink=sink), files,
                           fail_unreached=True)


def _cmd_play(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from nlswarm_mj.app import player

    files = _episode_files(args)
    config = _run_config(args, render=files.video is not None, steps=args.steps or 3000)
    kind = config.agent_types()[player.check_player_command(args.text, args.backend, args.agents).agent]
    if args.path:
        driver = player.load_script(args.path, kind)
        config = replace(config, steps=args.steps or player.scripted_steps(driver, 0.1))
        return _finish_episode(lambda sink: player.play(args.text, config, driver, args.checkpoint, sink), files)
    if args.viewer:
        return _finish_episode(
            lambda sink: player.play(args.text, config, player.ViewerDriver(kind), args.checkpoint, sink), files)

    def keyboard_episode(sink):
        with player.KeyboardDriver(kind) as driver:  # the terminal is back to normal before printing
            return player.play(args.text, config, driver, args.checkpoint, sink)

    return _finish_episode(keyboard_episode, files)


def _cmd_compare(args: argparse.Namespace) -> int:
    from nlswarm_mj.app import compare, training
    from nlswarm_mj.app.figures import check_figure_path

    seeds = None if args.seeds is None and args.seed is None else _seeds(args)
    config = compare.CompareConfig(agent_types=tuple(args.agent_types), sims=tuple(args.sims),
                                   episodes=args.episodes, n_agents=args.agents, steps=args.steps,
                                   gating=args.gating, seeds=seeds, arena_size=args.arena)
    from nlswarm_mj.app.pipeline import default_output_dir

    outputs = {"json": args.json, "markdown": args.markdown, "plot": args.plot}
    folder = None
    if not any(outputs.values()):
        folder = default_output_dir("compare")
        outputs = {"json": folder / "compare.json", "markdown": folder / "compare.md",
                   "plot": folder / "compare.png"}
    for flag, path in outputs.items():
        if folder is None and path is not None and not Path(path).parent.is_dir():
            raise UserError(f"--{flag} {str(path)!r}: folder {str(Path(path).parent)!r} does not exist")
    if outputs["plot"] and folder is None:
        check_figure_path(outputs["plot"])
    given = {}
    for path in args.checkpoint:
        trained = training.load(path)
        given[(trained.config.agent_type, trained.config.sim)] = path
    rows = compare.compare(config, given, progress=lambda line: print(line, file=sys.stderr))
    table = compare.markdown_table(rows)
    print(table, end="")
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
    if outputs["json"]:
        write_json(outputs["json"], compare.as_json(rows, config))
    if outputs["markdown"]:
        Path(outputs["markdown"]).write_text(table)
    if outputs["plot"]:
        compare.compare_figure(rows, outputs["plot"])
    print("wrote " + ", ".join(str(p) for p in outputs.values() if p))
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from nlswarm_mj.app import sweep, sweep_report
    from nlswarm_mj.app.figures import check_figure_path
    from nlswarm_mj.app.seeds import parse_seeds

    config = sweep.SweepConfig(
        controllers=tuple(args.controllers), agent_types=tuple(args.agent_types), sims=tuple(args.sims),
        seeds=parse_seeds(args.seeds), episodes=args.episodes, mujoco_episodes=args.mujoco_episodes,
        n_agents=args.agents, steps=args.steps,
        gating=args.gating, transitions=args.transitions, minibatches=args.minibatches, shipped=args.shipped)
    for flag, path in (("json", args.json), ("markdown", args.markdown)):
        if path and not Path(path).parent.is_dir():
            raise UserError(f"--{flag} {path!r}: folder {str(Path(path).parent)!r} does not exist")
    if args.plot:
        check_figure_path(args.plot)
    if args.address and args.num_cpus is not None:
        raise UserError("--num-cpus sizes a local Ray; a cluster joined with --address has its own cores")
    payload = sweep.run_sweep(config, args.json, lambda data: write_json(args.json, data), address=args.address,
                              num_cpus=args.num_cpus, checkpoints=args.checkpoints, progress=not args.quiet)
    table = sweep_report.markdown(payload)
    print(table, end="")
    run = payload["run"]
    print(f"{len(run['ran'])} cells ran, {len(run['skipped'])} skipped (done in {args.json}), "
          f"{len(run['failed'])} failed{': ' + ', '.join(run['failed']) if run['failed'] else ''}; "
          f"checkpoints {payload['checkpoints']}; Ray {payload['ray_version']}, {payload['cluster_cpus']} CPUs")
    if args.markdown:
        sweep_report.write_text(args.markdown, table)
    if args.plot:
        sweep_report.figure(payload, args.plot)
    return 1 if run["failed"] else 0


def _cmd_figures(args: argparse.Namespace) -> int:
    from nlswarm_mj.app import figures, training
    from nlswarm_mj.app.pipeline import RunConfig, run

    checkpoint = Path(args.checkpoint) if args.checkpoint else training.default_checkpoint(args.agent_type, args.sim)
    trained = training.load(checkpoint) if args.checkpoint else training.load_default(args.agent_type, args.sim)
    _refuse_other_agent_type(checkpoint, trained, args.agent_type)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {args.out!r} is a file; give a folder")
    out.mkdir(parents=True, exist_ok=True)
    log_path = Path(args.log) if args.log else figures.training_log_path(checkpoint)
    try:
        log, source = figures.load_training_log(log_path), str(log_path)
    except FileNotFoundError as missing:
        log, source = None, str(missing)
        print(f"nlswarm figures: Fig. 3 skipped: {missing}", file=sys.stderr)

    def episode(text: str, gating: bool, obstacles: tuple):
        config = RunConfig(agent_type=args.agent_type, sim=args.sim, gating=gating, steps=args.steps,
                           seed=args.seed, obstacles=obstacles)
        return run(text, config, [checkpoint] if args.checkpoint else ())

    summary = figures.reproduce(out, episode, log, source,
                                f"CML training: {args.agent_type} on {trained.config.sim}")
    write_json(out / "figures.json", summary)
    for name in ("fig2", "fig3", "fig4"):
        entry = summary[name]
        if entry.get("path"):
            extra = "" if "success_rate" not in entry else f" (success {100 * entry['success_rate']:.1f} %)"
            print(f"{name}: {entry['path']}{extra}")
    print(f"wrote {out / 'figures.json'}")
    return 0


def _gate_defaults() -> tuple[float, float, float, float]:
    """The two gates' defaults, read where they are defined: the env's (clearance m, cone degrees),
    which ``evaluate --gating`` uses, and ``RunConfig``'s, which ``run`` and ``play`` use."""
    from nlswarm_mj.app.pipeline import RunConfig
    from nlswarm_mj.sim.env import ARGUMENTS

    return ARGUMENTS["clearance"], math.degrees(ARGUMENTS["gate_cone"]), RunConfig.clearance, RunConfig.gate_cone_deg


EVALUATE_EPILOG = (
    "With --checkpoint, --sim picks the simulator to evaluate on (default: the one it was trained on), "
    "and --agent-type, if given, must be the checkpoint's. Gating is off by default because evaluate "
    "measures the learned map and its planner (success, path-length ratio against the shortest path on "
    "the graph), as training's own evaluations do; run, play and compare gate by default because robots "
    "forming a shape meet each other. With --gating and no --clearance or --gate-cone, the gate is the "
    "PettingZoo env's default ({env_cone:g} degrees, {env_clearance:g} m), kept so that measurements "
    "made with it reproduce; run, play and compare use a wider cone and a smaller clearance "
    "({run_cone:g} degrees, {run_clearance:g} m: with 8 rays 45 degrees apart a narrower cone often "
    "covers only two rays and a box corner or a robot between them is hit; the smaller clearance keeps "
    "the gaps beside parked robots open). To evaluate run's gate: --gating --gate-cone {run_cone:g} "
    "--clearance {run_clearance:g}."
)
"""Why evaluate's gating defaults differ from run's (printed under ``nlswarm evaluate --help``,
with the values of :func:`_gate_defaults` filled in)."""


OBSTACLE_LAYOUT: tuple[tuple[float, float], ...] = ((-2.0, 1.5), (2.0, -1.5), (0.0, 3.0), (1.5, 2.0))
"""Box obstacles (centres, m) of the ``--obstacles`` evaluation world."""


def _add_planner_flags(parser: argparse.ArgumentParser) -> None:
    """The planner options, each left unset (None) unless given: ``_planner_options`` lays the
    given ones over the checkpoint's own (train: over the shipped controller's, ``training.shipped_recipe``)."""
    from nlswarm_mj.control.controller import GOALS, READOUTS

    p = parser.add_argument_group(
        "planner", "How the CML plans. A flag not given keeps the checkpoint's own setting (train: the "
                   "shipped controller's for the type and simulator, e.g. for another --arena; --paper-planner: "
                   "the source paper's greedy planner with every piece off).")
    p.add_argument("--lookahead", type=int, help="action sequences imagined in latent space (1 = the paper)")
    p.add_argument("--revisit-memory", dest="revisit_memory", type=int, help="decisions remembered to break loops")
    p.add_argument("--goal", choices=GOALS,
                   help="goal: any heading at the target cell (mean, or nearest member), the paper's masked observation, "
                        "or that with the heading towards the target")
    p.add_argument("--reverse-beyond", dest="reverse_beyond", type=float,
                   help="with goal bearing: a target more than this many degrees (90-180) off a robot's heading "
                        "gets the goal heading away from it (the robot backs up to it)")
    p.add_argument("--reverse-within", dest="reverse_within", type=float,
                   help="with --reverse-beyond: only targets no farther than this (m)")
    p.add_argument("--hold", action=argparse.BooleanOptionalAction, default=None,
                   help="decide once per node: hold each action until the node changes")
    p.add_argument("--align", action=argparse.BooleanOptionalAction, default=None,
                   help="with --hold: hold a turn in place until the heading reaches a bin centre")
    p.add_argument("--edge-margin", dest="edge_margin", type=float,
                   help="with --hold: a node change ends a hold only this fraction of a bin (0-0.5) past the edge")
    p.add_argument("--approach", action=argparse.BooleanOptionalAction, default=None,
                   help="with --hold: a robot entering its goal cell keeps driving while it closes in")
    p.add_argument("--commit", action=argparse.BooleanOptionalAction, default=None,
                   help="with --hold: keep a drive at the next node while it still closes in on the goal (no zig-zag)")
    p.add_argument("--readout", choices=READOUTS, help="observation code: one-hot cell (the paper) or bilinear population code")
    p.add_argument("--paper-planner", dest="paper_planner", action="store_true",
                   help="plan as the source paper did (goal: the target observation, the rest masked to the robot's own; greedy eq. 5, one-hot read-out, no planner pieces), whatever the checkpoint says")
    p.add_argument("--unstick", type=int, help="periods a motion that did not move the robot stays ruled out (0 = off)")
    p.add_argument("--detour", action=argparse.BooleanOptionalAction, default=None,
                   help="holonomic, gated: follow what vetoes the CML's best move until the CML is closer to the goal")
    p.add_argument("--arrive-radius", dest="arrive_radius", type=float, help="stop within this distance (m) of the target (default: on entering its cell)")


def _add_world_flags(p: argparse.ArgumentParser, checkpoint_defaults: bool = False, seeds: bool = False) -> None:
    """--agent-type, --sim and --seed of train and evaluate; with ``checkpoint_defaults`` the first
    two default to the checkpoint's own (None here); with ``seeds`` also ``--seeds``, exclusive
    with ``--seed``."""
    own = " (default: the checkpoint's; without --checkpoint, {})" if checkpoint_defaults else ""
    p.add_argument("--agent-type", default=None if own else "holonomic", choices=AGENT_TYPES,
                   help="robot type" + own.format("holonomic"))
    p.add_argument("--sim", default=None if own else "mujoco", choices=BACKENDS,
                   help="simulator" + own.format("mujoco"))
    where = p.add_mutually_exclusive_group() if seeds else p
    where.add_argument("--seed", type=int, default=0, help="random seed: the same seed gives the same result")
    if seeds:
        _add_seeds_flag(where)


def _arena(text: str) -> float:
    """``--arena``'s value: a side in metres, > 0 (the CML's cells must tile it: checked where it is used)."""
    try:
        side = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of metres: {text!r}") from None
    if not math.isfinite(side) or side <= 0:
        raise argparse.ArgumentTypeError(f"the arena side must be > 0 m, got {text!r}")
    return side


def _add_arena_flag(p, own_default: bool = False) -> None:
    """``--arena`` of train, evaluate, run, play and compare (with ``own_default``: the checkpoint's)."""
    from nlswarm_mj.app.training import DEFAULT_ARENA

    default = "the checkpoint's; without --checkpoint, 10" if own_default else None
    p.add_argument("--arena", type=_arena, default=None if own_default else DEFAULT_ARENA, metavar="SIDE",
                   help="side of the square arena (m); controllers are trained for one arena (shipped: 10 m)"
                        + (f" (default: {default})" if default else ""))


def _add_seeds_flag(p) -> None:
    """``--seeds`` of evaluate and compare."""
    p.add_argument("--seeds", nargs="+", metavar="SEED",
                   help="several seeds, e.g. 100 101 102 or 100-104: per-seed figures, pooled, worst seed and 95 %% "
                        "intervals (seeds below 100 were used while developing: docs/seeds.md)")


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows each flag's default, but not the "no default" markers (None, False, []) that mean
    "not given": those flags say in words what happens without them."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if isinstance(action, argparse.BooleanOptionalAction) and isinstance(action.default, bool):
            return f"{action.help} (default: {action.option_strings[0 if action.default else 1]})"
        if action.default is None or action.default is False or action.default == []:
            return action.help
        if isinstance(action.default, (list, tuple)):  # nargs="+": as it would be typed
            return f"{action.help} (default: {' '.join(map(str, action.default))})"
        return super()._get_help_string(action)


def _subcommand(sub, name: str, help: str, **kwargs) -> argparse.ArgumentParser:
    """A subcommand whose --help shows defaults and whose bad flags end as one line."""
    return _one_line_errors(sub.add_parser(name, help=help, description=help,
                                           formatter_class=_HelpFormatter, **kwargs))



def _parse_flags(sub) -> None:
    """The ``parse`` subcommand and its flags."""
    p = _subcommand(sub, "parse", SUBCOMMANDS["parse"])
    p.add_argument("text", help='e.g. "form a circle around agent 1"; several: "..., then ..."')
    p.add_argument("--backend", default=nlp.DEFAULT_BACKEND, choices=nlp.BACKENDS,
                   help="parser backend: hdc is embedded, llm loads a local language model")
    p.add_argument("--json", metavar="PATH",
                   help="also write {text, backend, command} (one command) or {..., commands} (several)")
    p.set_defaults(func=_cmd_parse)


def _train_flags(sub) -> None:
    """The ``train`` subcommand and its flags."""
    from nlswarm_mj.app.hierarchical_training import HierarchyConfig

    p = _subcommand(sub, "train", SUBCOMMANDS["train"])
    _add_world_flags(p)
    _add_arena_flag(p)
    p.add_argument("--out", metavar="PATH",
                   help="checkpoint to write (default: the one nlswarm run loads for this type, sim and arena)")
    p.add_argument("--hierarchical", action="store_true",
                   help="a hierarchical CML (coarse map over regions, window map that serves every place): "
                        "trains in about the same time for any arena, where a flat map's grows with the area")
    p.add_argument("--block", type=int, default=HierarchyConfig.block,
                   help="with --hierarchical: cells along each side of a region")
    recipe = " (default: the shipped controller's for the type and simulator)"
    p.add_argument("--coding", choices=("plain", "heading"), help="CML action coding" + recipe)
    p.add_argument("--headings", type=int, help="heading bins of the graph (tank, bicycle)" + recipe)
    p.add_argument("--transitions", type=int,
                   help="graph edges to explore (default: the shipped recipe's, times the arena's area over 10 m × 10 m "
                        "for a flat map)")
    p.add_argument("--minibatches", type=int, help="most minibatches" + recipe)
    p.add_argument("--observation", choices=("onehot", "factored", "pose"),
                   help="node code while learning (onehot: the paper; pose: fixed encoding, only W_v learned)" + recipe)
    p.add_argument("--heading-weight", dest="heading_weight", type=float,
                   help="with --observation pose: latent distance (cells) between adjacent heading bins" + recipe)
    p.add_argument("--batch-size", dest="batch_size", type=int, help="transitions per minibatch" + recipe)
    p.add_argument("--lr", type=float, help="λ_q = λ_v of the delta rules" + recipe)
    p.add_argument("--dim", type=int, help="latent dimension of the CML" + recipe)
    p.add_argument("--eval-every", dest="eval_every", type=int,
                   help="minibatches between training-time evaluations" + recipe)
    p.add_argument("--explore-align", dest="explore_align", action="store_true", default=None,
                   help="explore with aligned turns and drives (tank), as an aligned controller acts")
    p.add_argument("--warm-start", dest="warm_start", metavar="PATH",
                   help="start from this checkpoint's weights (same type, lattice, coding, observation, dim), e.g. fine-tune a kinematic map on mujoco")
    p.add_argument("--obstacles", action="store_true",
                   help="explore and learn among the box obstacles of OBSTACLE_LAYOUT (the map bends around them)")
    _add_planner_flags(p)
    p.add_argument("--log", metavar="PATH", help="write the training log (JSON)")
    p.add_argument("--plot", metavar="PATH", help="write the training curves (PNG)")
    p.add_argument("--json", metavar="PATH", help="write the run's settings and log as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=_cmd_train)


def _evaluate_flags(sub) -> None:
    """The ``evaluate`` subcommand and its flags."""
    env_clearance, env_cone_deg, run_clearance, run_cone_deg = _gate_defaults()
    epilog = EVALUATE_EPILOG.format(env_cone=env_cone_deg, env_clearance=env_clearance,
                                    run_cone=run_cone_deg, run_clearance=run_clearance)
    p = _subcommand(sub, "evaluate", SUBCOMMANDS["evaluate"], epilog=epilog)
    p.add_argument("--checkpoint", metavar="PATH", help="checkpoint (default: the shipped one for --agent-type/--sim)")
    _add_world_flags(p, checkpoint_defaults=True, seeds=True)
    _add_arena_flag(p, own_default=True)
    p.add_argument("--episodes", type=int, default=10, help="episodes per seed (each with --agents robots)")
    p.add_argument("--agents", type=int, default=10, help="robots per episode")
    p.add_argument("--steps", type=int, default=400, help="control periods per episode (0.1 s each)")
    p.add_argument("--gating", action=argparse.BooleanOptionalAction, default=False,
                   help="lidar gating (off: the map and planner alone, as training evaluates them)")
    p.add_argument("--obstacles", action="store_true", help="add the box obstacles of OBSTACLE_LAYOUT")
    p.add_argument("--clearance", type=float,
                   help=f"gating: free gap (m) wanted ahead of a robot's hull (default: the env's {env_clearance:g}; "
                        f"nlswarm run uses {run_clearance:g})")
    p.add_argument("--gate-cone", dest="gate_cone", type=float,
                   help=f"gating: half-angle (degrees) of the lidar rays that cover a direction of motion "
                        f"(default: the env's {env_cone_deg:g}; nlswarm run uses {run_cone_deg:g})")
    _add_planner_flags(p)
    p.add_argument("--json", metavar="PATH", help="write the figures as JSON")
    p.set_defaults(func=_cmd_evaluate)


def _rl_flags(sub) -> None:
    """The ``rl`` subcommand (action ``train``) and its flags."""
    from nlswarm_mj.app.rl_training import RLConfig

    p = _subcommand(sub, "rl", SUBCOMMANDS["rl"])

    def _recipe(key: str) -> str:
        """Each type's recipe value of one setting, for the help text."""
        return ", ".join(f"{t} {getattr(RLConfig.for_type(t), key):g}" for t in AGENT_TYPES)

    p.add_argument("action", choices=("train",), help="train: a masked-PPO policy for one robot type")
    p.add_argument("--agent-type", default="holonomic", choices=AGENT_TYPES, help="robot type")
    p.add_argument("--sim", default="kinematic", choices=BACKENDS,
                   help="simulator to train on: kinematic (the batched env) or mujoco (fine-tunes --warm-start there)")
    p.add_argument("--warm-start", dest="warm_start", metavar="POLICY",
                   help="--sim mujoco: the policy to fine-tune (default: the shipped <type>-kinematic-rl policy; "
                        "'none': train on MuJoCo from fresh weights)")
    p.add_argument("--budget-s", dest="budget_s", type=float, default=RLConfig.budget_s,
                   help="wall-time budget in seconds (0: only --transitions bounds the run)")
    p.add_argument("--transitions", type=int, help="environment-sample budget (robot-periods), with or instead of --budget-s")
    p.add_argument("--out", metavar="PATH", required=True, help="policy checkpoint to write (.safetensors)")
    p.add_argument("--seed", type=int, default=0, help="random seed: the same seed gives the same policy")
    p.add_argument("--lr", type=float, help=f"PPO learning rate (default: the type's recipe, {_recipe('lr')})")
    p.add_argument("--ent-coef", dest="ent_coef", type=float, help=f"entropy bonus (default: the type's recipe, {_recipe('ent_coef')})")
    p.add_argument("--width", type=int, help=f"units per hidden layer (default: the type's recipe, {_recipe('width')})")
    p.add_argument("--depth", type=int, help=f"hidden layers (default: the type's recipe, {_recipe('depth')})")
    p.add_argument("--swarms", type=int, help=f"swarms of 10 robots stepped at once (default: the type's recipe, {_recipe('swarms')})")
    p.add_argument("--n-steps", dest="n_steps", type=int, help=f"periods per robot per rollout (default: the type's recipe, {_recipe('n_steps')})")
    p.add_argument("--plot", metavar="PATH", help="learning-curve plot (.png, .pdf, .svg)")
    p.add_argument("--json", metavar="PATH", help="write the settings, cost and learning curve as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_rl)


def _run_flags(sub) -> None:
    """The ``run`` subcommand and its flags."""
    p = _subcommand(sub, "run", SUBCOMMANDS["run"])
    p.add_argument("text", help='e.g. "form a circle around agent 1"; several: "..., then ..."')
    _add_episode_flags(p)
    p.add_argument("--train-missing", dest="train_missing", action="store_true",
                   help="train and save the default checkpoint of an agent type that has none (minutes)")
    p.set_defaults(func=_cmd_run)


def _play_flags(sub) -> None:
    """The ``play`` subcommand and its flags."""
    p = _subcommand(sub, "play", SUBCOMMANDS["play"])
    p.add_argument("text", help='a formation around or beside the player, e.g. "form a circle around agent 0"')
    _add_episode_flags(p, steps_help="most control periods (default: the --path script's length, else 3000)")
    how = p.add_mutually_exclusive_group()
    how.add_argument("--path", metavar="FILE", help="scripted drive: JSON [[t, x, y], ...] waypoints or [actions]")
    how.add_argument("--keyboard", action="store_true", help="keys in this terminal (the default without --path)")
    how.add_argument("--viewer", action="store_true", help="keys in a mujoco.viewer window (needs a display)")
    p.set_defaults(func=_cmd_play, steps=None)


def _compare_flags(sub) -> None:
    """The ``compare`` subcommand and its flags."""
    from nlswarm_mj.app.compare import CompareConfig

    p = _subcommand(sub, "compare", SUBCOMMANDS["compare"])
    p.add_argument("--agent-types", nargs="+", default=list(CompareConfig.agent_types), choices=AGENT_TYPES,
                   help="robot types, one row per type and simulator")
    p.add_argument("--sims", nargs="+", default=list(CompareConfig.sims), choices=BACKENDS,
                   help="simulators side by side")
    p.add_argument("--episodes", type=int, default=CompareConfig.episodes,
                   help="episodes per agent type and simulator, from seeds 0..K-1 (with --seeds: per seed, "
                        "from its start poses, episode e holding command e mod 4)")
    seeds = p.add_mutually_exclusive_group()
    seeds.add_argument("--seed", type=int, help="one seed, as --seeds K")
    _add_seeds_flag(seeds)
    p.add_argument("--agents", type=int, default=CompareConfig.n_agents, help="robots per episode")
    p.add_argument("--steps", type=int, default=CompareConfig.steps, help="most control periods per episode")
    p.add_argument("--gating", action=argparse.BooleanOptionalAction, default=CompareConfig.gating,
                   help="lidar gating (run's gate)")
    p.add_argument("--checkpoint", action="append", default=[], metavar="PATH",
                   help="a controller instead of the shipped one for its type and simulator (repeatable)")
    _add_arena_flag(p)
    p.add_argument("--json", metavar="PATH", help="figures as JSON")
    p.add_argument("--markdown", metavar="PATH", help="the table as markdown")
    p.add_argument("--plot", metavar="PATH", help="the figure (.png, .pdf, .svg)")
    p.set_defaults(func=_cmd_compare)


def _figures_flags(sub) -> None:
    """The ``figures`` subcommand and its flags."""
    from nlswarm_mj.app.pipeline import RunConfig

    p = _subcommand(sub, "figures", SUBCOMMANDS["figures"])
    p.add_argument("--out", required=True, metavar="DIR", help="folder for fig2_paths.png, fig3_training.png, fig4_gated.png")
    p.add_argument("--agent-type", default=RunConfig.agent_type, choices=AGENT_TYPES, help="robot type")
    p.add_argument("--sim", default=RunConfig.sim, choices=BACKENDS, help="simulator")
    p.add_argument("--seed", type=int, default=RunConfig.seed, help="seeds the start poses")
    p.add_argument("--steps", type=int, default=RunConfig.steps, help="most control periods per episode")
    p.add_argument("--checkpoint", metavar="PATH", help="controller (default: the shipped one)")
    p.add_argument("--log", metavar="PATH", help="training log for Fig. 3 (default: <checkpoint>.log.json)")
    p.set_defaults(func=_cmd_figures)


def _export_flags(sub) -> None:
    """The ``export`` subcommand and its flags."""
    p = _subcommand(sub, "export", SUBCOMMANDS["export"])
    p.add_argument("--checkpoint", required=True, metavar="PATH", help="controller checkpoint to export")
    p.add_argument("--out", required=True, metavar="CONTROLLER", help="edge file to write (run it: python -m cml.edge CONTROLLER --bench)")
    p.add_argument("--precision", default="float32", choices=("float32", "float16", "int8"),
                   help="how the matrices are stored (int8: one float32 scale per row)")
    p.add_argument("--sim", default=None, choices=BACKENDS, help="simulator of the recorded episode (default: the checkpoint's)")
    p.add_argument("--seed", type=int, default=0, help="seeds the recorded episode's poses and targets")
    p.add_argument("--steps", type=int, default=200, help="control periods of the recorded episode")
    p.add_argument("--agents", type=int, default=10, help="robots of the recorded episode")
    p.add_argument("--gating", action=argparse.BooleanOptionalAction, default=True, help="lidar gating in the recorded episode")
    p.set_defaults(func=_cmd_export)


def _cmd_export(args: argparse.Namespace) -> int:
    from nlswarm_mj.app.export import export_controller

    path = export_controller(args.checkpoint, args.out, precision=args.precision, sim=args.sim, seed=args.seed,
                             steps=args.steps, n_agents=args.agents, gating=args.gating)
    print(f"wrote {path}")
    return 0


def _sweep_flags(sub) -> None:
    """The ``sweep`` subcommand and its flags."""
    from nlswarm_mj.app.sweep_controllers import CONTROLLERS

    p = _subcommand(sub, "sweep", SUBCOMMANDS["sweep"])
    p.add_argument("--controllers", nargs="+", default=["cml"], choices=list(CONTROLLERS),
                   help="controllers compared, one pooled row per controller, type and simulator")
    p.add_argument("--agent-types", nargs="+", default=["holonomic"], choices=AGENT_TYPES, help="robot types")
    p.add_argument("--sims", nargs="+", default=["kinematic"], choices=BACKENDS, help="simulators")
    p.add_argument("--seeds", nargs="+", default=["100-104"], metavar="SEED",
                   help="seeds, e.g. 100 101 102 or 100-104; each seeds its cell's training and evaluation")
    p.add_argument("--episodes", type=int, default=10, help="evaluation episodes per cell")
    p.add_argument("--mujoco-episodes", dest="mujoco_episodes", type=int,
                   help="evaluation episodes per MuJoCo cell (default: --episodes); the markdown says so")
    p.add_argument("--agents", type=int, default=10, help="robots per evaluation episode")
    p.add_argument("--steps", type=int, default=400, help="control periods per evaluation episode (0.1 s each)")
    p.add_argument("--gating", action=argparse.BooleanOptionalAction, default=False,
                   help="lidar gating in the evaluation (off: as nlswarm evaluate)")
    p.add_argument("--transitions", type=int, help="training budget: exploration transitions (default: each recipe's)")
    p.add_argument("--minibatches", type=int, help="training budget: most minibatches (default: each recipe's)")
    p.add_argument("--shipped", action="store_true",
                   help="evaluate the shipped checkpoints instead of training one per cell")
    p.add_argument("--json", required=True, metavar="PATH",
                   help="results, rewritten after every cell; an existing file is resumed (its done cells skipped)")
    p.add_argument("--markdown", metavar="PATH", help="the tables as markdown")
    p.add_argument("--plot", metavar="PATH", help="the figure (.png, .pdf, .svg)")
    p.add_argument("--checkpoints", metavar="DIR", help="keep each trained cell's checkpoint in this folder")
    p.add_argument("--address", metavar="ADDRESS",
                   help="join this Ray cluster (e.g. 10.0.0.1:6379 or auto); default: start a local Ray")
    p.add_argument("--num-cpus", dest="num_cpus", type=int, help="cores of the local Ray (default: all)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_sweep)


SUBCOMMANDS: dict[str, str] = {
    "parse": "text -> Command JSON: an object for one command, a list for several (\"..., then ...\")",
    "train": "train a CML controller on a simulator",
    "evaluate": "measure a controller toward random targets",
    "run": "text -> formation: one episode, with video, paths plot and JSON",
    "play": "player mode: you drive one robot, the formation follows it",
    "compare": "MuJoCo vs kinematic baseline: same commands and seeds, side by side",
    "figures": "reproduce the paper's Fig. 2 (paths), 3 (training), 4 (gating)",
    "export": "a checkpoint as a numpy-only edge controller file with a recorded episode",
    "rl": "deep-RL baseline: rl train trains a masked-PPO policy (evaluate and run take it as --checkpoint)",
    "sweep": "controllers x robot types x simulators x seeds, one Ray task per cell, pooled over seeds with CIs",
}
"""Each subcommand and its one-line help (the top-level --help lists them without importing torch)."""

_FLAGS = {
    "parse": _parse_flags,
    "train": _train_flags,
    "evaluate": _evaluate_flags,
    "run": _run_flags,
    "play": _play_flags,
    "compare": _compare_flags,
    "figures": _figures_flags,
    "export": _export_flags,
    "rl": _rl_flags,
    "sweep": _sweep_flags,
}


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The argument parser (exposed for the docs and tests).

    Every subcommand is listed; only ``only``'s flags are added when it is given (``""``: none),
    because their defaults come from configs whose modules import torch: ``nlswarm --help`` and
    ``nlswarm parse`` need none of them and start in a fraction of the time.
    """
    parser = _one_line_errors(argparse.ArgumentParser(prog="nlswarm", description=DESCRIPTION, epilog=EPILOG))
    sub = parser.add_subparsers(dest="subcommand", required=True, metavar="SUBCOMMAND")
    for name, help in SUBCOMMANDS.items():
        if only is None or only == name:
            _FLAGS[name](sub)
        else:
            sub.add_parser(name, help=help)
    return parser


def _chosen_subcommand(argv: Sequence[str]) -> str:
    """The subcommand named in ``argv`` (the first word that is one), or "" for none."""
    return next((a for a in argv if a in SUBCOMMANDS), "")


def _one_line_errors(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Bad flags of ``p`` (an unknown agent type, a missing value) end as one line and exit 2."""

    def error(message: str) -> None:
        p.exit(EXIT_USER_ERROR, f"{p.prog}: error: {message} (see {p.prog} --help)\n")

    p.error = error  # type: ignore[method-assign]
    return p


def _add_episode_flags(p: argparse.ArgumentParser, steps_help: str | None = None) -> None:
    """World, controller and output flags of run and play, their defaults ``RunConfig``'s
    (``steps_help``: play's own words for a --steps that defaults to None)."""
    from nlswarm_mj.app.pipeline import AGENT_TYPE_CHOICES, CAMERAS, RunConfig

    _, _, clearance, cone_deg = _gate_defaults()
    p.add_argument("--agents", type=int, default=RunConfig.n_agents, help="robots in the swarm")
    p.add_argument("--agent-type", default=RunConfig.agent_type, choices=AGENT_TYPE_CHOICES,
                   help="robot type of the whole swarm (mixed: the three types in turn)")
    p.add_argument("--sim", default=RunConfig.sim, choices=BACKENDS, help="simulator")
    _add_arena_flag(p)
    p.add_argument("--backend", default=RunConfig.parser, choices=nlp.BACKENDS,
                   help="parser backend: hdc is embedded, llm loads a local language model")
    p.add_argument("--gating", action=argparse.BooleanOptionalAction, default=RunConfig.gating,
                   help=f"lidar gating: a move is vetoed when a lidar ray within ±{cone_deg:g} degrees of it "
                        f"reads less than {clearance:g} m beyond the hull (a wider, closer gate than "
                        "evaluate's: see nlswarm evaluate --help)")
    p.add_argument("--goal-swap", action=argparse.BooleanOptionalAction, default=RunConfig.goal_swap,
                   help="a robot stalled behind one parked at its target trades targets with it")
    p.add_argument("--steps", type=int, default=RunConfig.steps,
                   help=steps_help or "most control periods per command (0.1 s each)")
    p.add_argument("--seed", type=int, default=RunConfig.seed, help="seeds the start poses")
    p.add_argument("--checkpoint", action="append", default=[], metavar="PATH",
                   help="controller checkpoint (repeat for several agent types; default: the shipped ones)")
    p.add_argument("--out", metavar="DIR", help="folder for the default outputs (default: runs/<time>-<text>/)")
    p.add_argument("--video", metavar="PATH", help="episode video (.mp4 or .gif)")
    p.add_argument("--no-video", dest="no_video", action="store_true", help="do not render a video")
    p.add_argument("--camera", default=RunConfig.camera, choices=CAMERAS,
                   help="video view: top (straight down) or perspective (mujoco only: bodies, wheels, shadows)")
    p.add_argument("--plot", metavar="PATH",
                   help="paths plot (.png, .pdf, .svg; default: paths.png in the --out folder)")
    p.add_argument("--no-plot", dest="no_plot", action="store_true", help="do not draw the paths plot")
    p.add_argument("--json", metavar="PATH", help="figures as JSON")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``nlswarm`` program."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(only=_chosen_subcommand(argv))
    args = parser.parse_args(argv)
    if args.subcommand != "parse":
        # The CML's matrices are small: a second torch thread only contends for the CPU (20× slower
        # updates measured on a loaded 2-core machine), so the CLI plans and trains on one.
        import torch

        torch.set_num_threads(1)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError, RuntimeError) as exc:  # user-facing errors are these
        if os.environ.get("NLSWARM_DEBUG"):
            raise
        print(f"nlswarm {args.subcommand}: error: {exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print(f"nlswarm {args.subcommand}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `nlswarm run ... | head`: the reader left, nothing to report
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
