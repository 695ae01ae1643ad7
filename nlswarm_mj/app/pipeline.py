"""One episode of the pipeline: text -> Command -> targets -> one CML per agent type -> physics.

``run(text, config)`` is what ``nlswarm run "form a circle around agent 1"`` does:

1. ``nlp.parse`` turns the text into a Command (``nlp.ParseError`` for anything else);
2. the swarm is placed at random free poses from ``config.seed``, and the task controller lays
   the formation out for where the robots are (``tasks.FormationTracker``, so targets follow the
   object agent if it is pushed, or, in player mode, driven);
3. one :class:`~nlswarm_mj.control.controller.CMLController` per agent type present — the shipped
   checkpoint of that type for the simulator (``training.load_default``) or the checkpoints
   given — plans one discrete action per robot each control period;
4. the parallel env steps until the formation is reached or ``config.steps`` periods have passed.

"Reached": every formation robot is within one grid cell (the controller's ``cell_size``, the
success radius of ``nlswarm evaluate``) of its target and stopped (:data:`STOPPED_SPEED`,
:data:`STOPPED_TURN_RATE`).
The object agent of "around agent K" has no target (a NaN row): its controller stops it.

The pieces are reusable: :class:`LiveEpisode` is a live episode (env, controllers, the record of paths,
targets and frames); :func:`hold_formation` drives it toward one Command until reached or timed
out, optionally with one robot driven from outside (player mode, :mod:`nlswarm_mj.app.player`);
:mod:`nlswarm_mj.app.sequence` calls it once per command of a sequence.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import nlp
from nlswarm_mj.app import training
from nlswarm_mj.agents import SPECS, check_agent_types
from nlswarm_mj.app import diagnosis, hud
from nlswarm_mj.app.evaluation import stack_masks
from nlswarm_mj.app.rl_checkpoint import load_any
from nlswarm_mj.sim.backends import BACKENDS
from nlswarm_mj.sim.backends.base import CAMERAS
from nlswarm_mj.sim.world import Obstacle
from nlswarm_mj.control.controller import CMLController
from nlswarm_mj.sim.env import SwarmParallelEnv, parallel_env
from tasks import Command, Formation, FormationConfig, FormationTracker, formation_targets
from tasks.formation import check_object_agent
from tasks.goal_swap import GoalSwapper
from tasks.room import fit_scale, room_for

class RoomNotReached(ValueError):
    """The object agent could not drive to where its formation fits: the episode failed there."""


STOPPED_SPEED = 0.05
"""A robot slower than this (m/s) counts as stopped for "the formation is reached"..."""
STOPPED_TURN_RATE = 0.1
"""... if it also turns slower than this (rad/s; tank and bicycle)."""

AGENT_TYPE_CHOICES: tuple[str, ...] = ("holonomic", "tank", "bicycle", "mixed")
"""What ``--agent-type`` accepts: one type for the whole swarm, or ``mixed`` (cycling the three)."""

FrameSink = Callable[[NDArray[np.uint8]], None]
"""Takes each video frame as it is rendered (a ``video.VideoWriter``'s ``append``)."""

Driver = Callable[[int, NDArray[np.float64]], int]
"""Player mode's hook: (control period, the driven robot's observation) -> its env action. It
raises StopIteration to end the episode (the person quit); a driver with ``bind(swarm)`` is
bound to the episode's swarm once it is built, one with ``close()`` is closed at the end."""


@dataclass(frozen=True)
class RunConfig:
    """The world and the episode of one ``nlswarm run``."""

    n_agents: int = 10
    """Robots in the swarm; the user's "agent K" is ``agent_K``, K in 0..n_agents-1."""
    agent_type: str = "holonomic"
    """One of :data:`AGENT_TYPE_CHOICES`."""
    sim: str = "mujoco"
    """Simulator: ``mujoco`` (physics) or ``kinematic`` (the baseline)."""
    parser: str = "hdc"
    """The ``nlp.parse`` backend (``nlp.BACKENDS``)."""
    gating: bool = True
    """Lidar gating of the actions (the source paper's winner-take-all with a mask)."""
    clearance: float = 0.35
    """Gating: free gap (m) wanted ahead of a robot's hull. Tighter than the env's 0.5 m default,
    with a wider cone below: with 8 rays, a ±45° cone often covers only two of them and a box
    corner or a robot 30–40° off the path slips between (contacts); ±60° always covers three, and
    0.35 m keeps the gaps beside robots parked at their targets open (bench/results/gating.md)."""
    gate_cone_deg: float = 60.0
    """Gating: half-angle (degrees) of the rays that cover a direction of motion."""
    steps: int = 600
    """Most control periods per formation (``control_dt`` = 0.1 s each)."""
    seed: int = 0
    """Seeds the robots' start poses."""
    arena_size: float = 10.0
    """Side of the square arena (m); the controllers must have been trained on the same."""
    obstacles: tuple[Obstacle, ...] = ()
    """Static box obstacles."""
    spacing: float = 1.0
    """Preferred spacing of neighbouring targets (m), ``FormationConfig.spacing``."""
    assignment: str = "optimal"
    """How robots are matched to the formation's points (``tasks.ASSIGNMENTS``)."""
    goal_swap: bool = True
    """A robot that stalls behind one parked at its target trades targets with it
    (``tasks.goal_swap``): the formation's far points are filled from inside it."""
    render: bool = False
    """Render a frame per control period (for the video)."""
    render_size: tuple[int, int] = (480, 480)
    """Frame width and height (px), both even (mp4); the caption and key bands take their
    share of it (``hud.scene_size``)."""
    camera: str = "top"
    """The video's view: ``top`` (straight down) or ``perspective`` (MuJoCo only)."""

    def __post_init__(self) -> None:
        if self.agent_type not in AGENT_TYPE_CHOICES:
            raise ValueError(
                f"unknown agent type {self.agent_type!r}; allowed: {', '.join(AGENT_TYPE_CHOICES)}"
            )
        if self.sim not in BACKENDS:
            raise ValueError(f"unknown simulator {self.sim!r}; allowed: {', '.join(BACKENDS)}")
        if self.parser not in nlp.BACKENDS:
            raise ValueError(
                f"unknown parser backend {self.parser!r}; allowed: {', '.join(nlp.BACKENDS)}"
            )
        for name in ("n_agents", "steps"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name} must be a whole number >= 1, got {value!r}")
        self.formation_config()  # refuses an unknown assignment or a bad spacing now
        w, h = self.render_size
        if w < 2 or h < 2 or w % 2 or h % 2:
            raise ValueError(f"render_size must be two even sizes >= 2 px, got {self.render_size}")
        hud.scene_size(self.render_size)  # refuses a frame too small for the bands
        if self.camera not in CAMERAS:
            raise ValueError(f"unknown camera {self.camera!r}; allowed: {', '.join(CAMERAS)}")
        if self.camera != "top" and self.sim != "mujoco":
            raise ValueError(
                f"camera {self.camera!r} needs the mujoco simulator: the {self.sim} one draws "
                "only the top view (its robots are discs)"
            )

    def agent_types(self) -> tuple[str, ...]:
        """One agent type per robot."""
        return check_agent_types(self.agent_type, self.n_agents)

    def formation_config(self) -> FormationConfig:
        """The task controller's geometry for this world."""
        return FormationConfig(
            spacing=self.spacing, arena_size=self.arena_size, assignment=self.assignment
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (in every result file)."""
        return {
            "n_agents": self.n_agents, "agent_type": self.agent_type, "sim": self.sim,
            "parser": self.parser, "gating": self.gating, "clearance": self.clearance,
            "gate_cone_deg": self.gate_cone_deg, "steps": self.steps, "seed": self.seed,
            "arena_size": self.arena_size, "spacing": self.spacing, "assignment": self.assignment,
            "goal_swap": self.goal_swap,
            "obstacles": [[o.x, o.y, o.half_x, o.half_y] for o in self.obstacles],
            "camera": self.camera,
        }  # fmt: skip


def load_controllers(
    agent_types: Sequence[str],
    sim: str,
    checkpoints: Sequence[str | os.PathLike[str]] = (),
    arena_size: float = 10.0,
    train_missing: bool = False,
) -> dict[str, tuple[training.Trained, Path]]:
    """One trained controller per agent type present, and the file it came from.

    Args:
        agent_types: the swarm's type per robot.
        sim: the simulator whose shipped checkpoints to use for types without a given one.
        checkpoints: explicit checkpoint files; each says its own agent type.
        arena_size: the world's arena (m); a controller trained on another is refused.
        train_missing: train (with progress bars) and save the default checkpoint of a type
            that has none, instead of refusing (``training.learn`` with its defaults: minutes).

    Raises:
        FileNotFoundError: a type with neither a given nor a shipped checkpoint (the message says
            how to train one), or a given file that does not exist.
        ValueError: two checkpoints for one type, one for a type the swarm lacks, or one trained
            on another arena.
    """
    given: dict[str, tuple[training.Trained, Path]] = {}
    for path in checkpoints:
        trained = load_any(path)  # a CML controller or an RL policy, by its metadata
        kind = trained.config.agent_type
        if kind in given:
            raise ValueError(f"two checkpoints for {kind} robots given; give one per agent type")
        if kind not in agent_types:
            raise ValueError(
                f"checkpoint {str(path)!r} is for {kind} robots, but the swarm has only "
                f"{', '.join(sorted(set(agent_types)))}"
            )
        given[kind] = (trained, Path(path))
    out: dict[str, tuple[training.Trained, Path]] = {}
    for kind in dict.fromkeys(agent_types):
        path = training.default_checkpoint(kind, sim, arena_size)
        if kind in given:
            trained, path = given[kind]
        elif train_missing and not path.is_file():
            trained = _train_default(kind, sim, arena_size, path)
        else:
            try:
                trained = training.load_default(kind, sim, arena_size=arena_size)
            except FileNotFoundError as missing:
                hint = "or let nlswarm run train it: --train-missing"
                raise FileNotFoundError(f"{missing}; {hint}") from None
        training.refuse_other_arena(trained, path, arena_size)
        out[kind] = (trained, path)
    return out


def _train_default(kind: str, sim: str, arena_size: float, path: Path) -> training.Trained:
    """Train and save the default controller of a type for an arena, with the shipped recipe: a
    flat map for the shipped arena, a hierarchical one beyond it (``nlswarm train --arena A
    --hierarchical``: its training time does not grow with the area)."""
    from dataclasses import replace

    from nlswarm_mj.app.hierarchical_training import learn_and_save

    recipe = replace(training.shipped_recipe(kind, sim), arena_size=arena_size)
    return learn_and_save(recipe, path, hierarchical=arena_size != training.DEFAULT_ARENA)


@dataclass
class Segment:
    """What happened while the swarm held one Command."""

    command: Command
    formation: Formation
    """The formation as it stood at the segment's end (targets NaN for the object agent)."""
    start_step: int
    """Control periods of the episode before this segment began."""
    steps: int
    """Control periods this segment ran."""
    reached_at: int | None
    """Periods into the segment when the formation was first reached, or None."""
    final_distances: NDArray[np.float64]
    """Each robot's distance to its target at the end (m); NaN for robots without one."""
    collisions: int
    """Robot-periods in contact with a wall, obstacle or robot during the segment."""
    success_radius: float
    """One grid cell (m): a robot this close to its target counts as arrived."""
    max_tracking_distance: float = float("nan")
    """Largest mean distance of the formation robots to their (moving) targets over the last
    half of the segment (m); the player-mode figure."""
    refusals: int = 0
    """Periods in which the tracker kept the previous formation because the shape did not fit
    around the object's new position (player mode)."""
    driven: int | None = None
    """The robot a driver moved (player mode), or None."""
    room_point: tuple[float, float] | None = None
    """Where the object agent first drove alone for the shape to fit (m), or None (it fitted)."""
    swaps: tuple[tuple[int, int], ...] = ()
    """Goal swaps made, as (stalled robot, parked robot) in order (``tasks.goal_swap``)."""

    @property
    def reached(self) -> bool:
        """Whether the formation was reached during the segment."""
        return self.reached_at is not None

    @property
    def success_rate(self) -> float:
        """Fraction of the formation robots within one cell of their targets at the end."""
        d = self.final_distances[np.isfinite(self.final_distances)]
        return float(np.mean(d <= self.success_radius)) if len(d) else 0.0

    @property
    def mean_final_distance(self) -> float:
        """Mean final distance of the formation robots to their targets (m)."""
        d = self.final_distances[np.isfinite(self.final_distances)]
        return float(d.mean()) if len(d) else float("nan")

    def as_dict(self, control_dt: float) -> dict[str, Any]:
        """JSON-ready figures of this segment."""
        return {
            "command": self.command.as_dict(),
            "success_rate": self.success_rate,
            "mean_final_distance": self.mean_final_distance,
            "reached": self.reached,
            "time_to_formation_s": None if self.reached_at is None
            else self.reached_at * control_dt,
            "steps": self.steps,
            "start_step": self.start_step,
            "collisions": self.collisions,
            "max_tracking_distance": None if np.isnan(self.max_tracking_distance)
            else self.max_tracking_distance,
            "refusals": self.refusals,
            "player": self.driven,
            "final_distances": [None if np.isnan(d) else float(d) for d in self.final_distances],
            "formation_scale": self.formation.scale,
            "room_point": None if self.room_point is None else list(self.room_point),
            "goal_swaps": [list(pair) for pair in self.swaps],
        }  # fmt: skip


class LiveEpisode:
    """A live episode: the env, one controller per agent type, and the record of what happened.

    Args:
        config: the world and episode settings.
        checkpoints: explicit controller checkpoints (see :func:`load_controllers`).
        train_missing: train the default checkpoint of a type that has none.

    Raises:
        FileNotFoundError, ValueError: as :func:`load_controllers`, or a bad world.
    """

    def __init__(
        self,
        config: RunConfig,
        checkpoints: Sequence[str | os.PathLike[str]] = (),
        train_missing: bool = False,
        frame_sink: FrameSink | None = None,
    ) -> None:
        self.config = config
        self.frame_sink = frame_sink
        """Where each rendered frame goes as soon as it is drawn (a video writer's ``append``);
        None keeps them in :attr:`frames`."""
        self.agent_types = config.agent_types()
        loaded = load_controllers(
            self.agent_types, config.sim, checkpoints, config.arena_size, train_missing
        )
        self.trained = {kind: trained for kind, (trained, _) in loaded.items()}
        self.checkpoints = {kind: str(path) for kind, (_, path) in loaded.items()}
        """The checkpoint file behind each agent type's controller."""
        self.controllers: dict[str, CMLController] = {
            kind: t.controller for kind, t in self.trained.items()
        }
        self.success_radius = max(t.config.cell_size for t in self.trained.values())
        types = np.array(self.agent_types)
        self._rows = {kind: np.flatnonzero(types == kind) for kind in self.controllers}
        self._speed_columns = {kind: _columns(kind, ("vx", "vy", "v")) for kind in self.controllers}
        self._turn_columns = {kind: _columns(kind, ("omega",)) for kind in self.controllers}
        scene_w, scene_h = hud.scene_size(config.render_size)
        self.env: SwarmParallelEnv = parallel_env(
            agent_types=list(self.agent_types), backend=config.sim, arena_size=config.arena_size,
            obstacles=config.obstacles, gating=config.gating, max_cycles=10**9,
            clearance=config.clearance, gate_cone=math.radians(config.gate_cone_deg),
            render_mode="rgb_array" if config.render else None,
            render_width=scene_w, render_height=scene_h, render_camera=config.camera,
            trails=config.render,
        )  # fmt: skip
        self.names = self.env.possible_agents
        self.control_dt = self.env.config.control_dt
        self.steps = 0
        self.paths: list[NDArray[np.float64]] = []
        """Positions (N × 2, m) at every period, the start included."""
        self.targets = np.full((config.n_agents, 2), np.nan)
        """The targets in force (N × 2, m; NaN = none): only :meth:`set_targets` changes them."""
        self.target_history: list[NDArray[np.float64]] = []
        """Targets (N × 2, m; NaN = none) in force at every period, the start included."""
        self.mask_history: list[NDArray[np.int8]] = []
        """The action masks (N × A, 1 = permitted, padded with 0) each period's actions were
        chosen under: what the gate vetoed, for the diagnosis of a miss."""
        self.heading_history: list[NDArray[np.float64]] = []
        """Headings (N, rad; NaN for holonomic robots) at every period, the start included."""
        self.stopped_history: list[NDArray[np.bool_]] = []
        """:meth:`stopped` at every period, the start included."""
        self.frames: list[NDArray[np.uint8]] = []
        """Rendered frames, one per period and the start (when ``config.render`` and no
        :attr:`frame_sink` takes them)."""
        self.frame_count = 0
        """Frames rendered so far."""
        self.title = ""
        """What the user typed: the video's caption."""
        self.status = ""
        """What the swarm is doing now: the caption's second line."""
        self.wall_s = 0.0
        """Seconds spent stepping, planning and rendering."""
        self._obs: dict[str, NDArray[np.float32]] = {}
        self._infos: dict[str, dict] = {}

    def reset(self, poses: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Place the robots (random free poses from the seed, or ``poses`` N × 3).

        Returns:
            Their positions (N × 2, m).
        """
        started = time.perf_counter()
        options = None if poses is None else {"poses": poses}
        self._obs, self._infos = self.env.reset(seed=self.config.seed, options=options)
        for controller in self.controllers.values():
            controller.reset()
        self.steps = 0
        self.paths = [self.positions()]
        self.targets = np.full((self.config.n_agents, 2), np.nan)
        self.target_history = [self.targets.copy()]
        self.mask_history = []
        self.heading_history = [self.headings()]
        self.stopped_history = [self.stopped()]
        self.frames = []
        self.frame_count = 0
        self.wall_s = time.perf_counter() - started
        return self.positions()

    def observation(self, i: int) -> NDArray[np.float64]:
        """Robot i's current observation (its type's Table I components)."""
        return np.asarray(self._obs[self.names[i]], dtype=np.float64)

    def positions(self) -> NDArray[np.float64]:
        """Current (x, y) of every robot (N × 2, m)."""
        return np.stack([np.asarray(self._obs[n][:2], dtype=np.float64) for n in self.names])

    def headings(self) -> NDArray[np.float64]:
        """Current heading of every robot (N, rad); NaN for holonomic ones (their moves are world-frame)."""
        out = np.full(len(self.names), np.nan)
        for kind, rows in self._rows.items():
            if "theta" in SPECS[kind].observation:
                column = SPECS[kind].observation.index("theta")
                out[rows] = [float(self._obs[self.names[i]][column]) for i in rows]
        return out

    def masks(self) -> NDArray[np.int8]:
        """The action masks the next actions are chosen under (N × A, padded with 0)."""
        return stack_masks(self._infos, self.names)

    def stopped(self) -> NDArray[np.bool_]:
        """Which robots are stopped: slower than :data:`STOPPED_SPEED` and, where the type turns,
        turning slower than :data:`STOPPED_TURN_RATE`."""
        out = np.zeros(len(self.names), dtype=bool)
        for kind, rows in self._rows.items():
            states = np.stack([self._obs[self.names[i]] for i in rows]).astype(np.float64)
            speed = np.linalg.norm(states[:, self._speed_columns[kind]], axis=1)
            turn = np.abs(states[:, self._turn_columns[kind]]).max(axis=1, initial=0.0)
            out[rows] = (speed < STOPPED_SPEED) & (turn < STOPPED_TURN_RATE)
        return out

    def set_targets(self, targets: NDArray[np.float64]) -> None:
        """The one route for targets (N × 2, NaN = no target): the planner of the next
        :meth:`step`, the env's reward and render, and the record all read them from here."""
        self.targets = np.array(targets, dtype=np.float64)
        self.env.set_targets(self.targets)
        self.target_history[-1] = self.targets.copy()
        if self.config.render and not self.frame_count:
            self._record_frame()

    def step(self, overrides: dict[int, int] | None = None) -> int:
        """One control period toward the targets in force (:meth:`set_targets`); robots in
        ``overrides`` take the given action.

        Returns:
            Robot-periods in contact during this period.
        """
        started = time.perf_counter()
        actions = np.zeros(len(self.names), dtype=np.int64)
        for kind, rows in self._rows.items():
            states = np.stack([self._obs[self.names[i]] for i in rows]).astype(np.float64)
            masks = np.stack([self._infos[self.names[i]]["action_mask"] for i in rows])
            actions[rows] = self.controllers[kind].act(states, self.targets[rows], masks)
        for i, action in (overrides or {}).items():
            actions[i] = action
        self.mask_history.append(self.masks())
        self._obs, _, _, _, self._infos = self.env.step(dict(zip(self.names, actions.tolist())))
        if not self._obs:
            raise RuntimeError(f"the {self.config.sim} simulation diverged at period {self.steps}")
        if any(info["diverged"] for info in self._infos.values()):
            raise RuntimeError(f"the {self.config.sim} simulation diverged at period {self.steps}")
        self.steps += 1
        self.paths.append(self.positions())
        self.target_history.append(self.targets.copy())
        self.heading_history.append(self.headings())
        self.stopped_history.append(self.stopped())
        if self.config.render:
            self._record_frame()
        self.wall_s += time.perf_counter() - started
        return sum(int(info["collisions"]) for info in self._infos.values())

    def _record_frame(self) -> None:
        """Render the scene, put the caption, clock and key around it, pass it on or keep it."""
        frame = hud.compose(self._render(), self.title, self.status,
                            self.steps * self.control_dt, self.agent_types)  # fmt: skip
        if self.frame_sink is not None:
            self.frame_sink(frame)
        else:
            self.frames.append(frame)
        self.frame_count += 1

    def _render(self) -> NDArray[np.uint8]:
        if self.frame_count:
            return self.env.render()
        try:  # the first frame creates the OpenGL context: where a missing EGL shows
            return self.env.render()
        except ValueError:
            raise
        except Exception as exc:  # noqa: BLE001 - every GL failure is the same user problem
            raise RuntimeError(
                f"cannot render the video: no working OpenGL/EGL ({type(exc).__name__}: {exc}); "
                "run with MUJOCO_GL=egl and Mesa's EGL installed, or with --sim kinematic"
            ) from exc

    def close(self) -> None:
        """Free the simulator and its renderer."""
        self.env.close()


def _columns(kind: str, names: tuple[str, ...]) -> list[int]:
    """Indices of those of ``names`` that ``kind``'s observation has."""
    observation = SPECS[kind].observation
    return [observation.index(c) for c in names if c in observation]


def hold_formation(
    swarm: LiveEpisode,
    command: Command,
    max_steps: int,
    driver: Driver | None = None,
    driven: int | None = None,
    until_reached: bool = True,
) -> Segment:
    """Drive ``swarm`` toward ``command``'s formation until reached or ``max_steps`` periods.

    Args:
        swarm: a reset swarm.
        command: the formation to hold.
        max_steps: most control periods.
        driver: player mode: gives robot ``driven``'s action every period; its robot is the
            object agent, so the formation follows it live.
        driven: index of the robot the driver moves.
        until_reached: stop as soon as the formation is reached (False: run all ``max_steps``,
            as player mode does while the person moves).

    Raises:
        ValueError: the formation does not fit, or the object agent does not exist.
    """
    start_step = swarm.steps
    collisions, room_steps, room_point = _make_room(swarm, command, max_steps)
    swarm.status = (f"the others form the {describe(command)}" if room_point is not None
                    else f"forming a {describe(command)}")  # fmt: skip
    tracker = FormationTracker(command, swarm.positions(), swarm.config.formation_config())
    formation = tracker.formation
    swarm.set_targets(formation.targets)
    swapper = GoalSwapper(swarm.success_radius) if swarm.config.goal_swap else None
    refusals = 0
    reached_at = None
    tracking: list[float] = []
    for k in range(room_steps + 1, max_steps + 1):
        overrides = None
        if driver is not None and driven is not None:
            try:
                overrides = {driven: int(driver(swarm.steps, swarm.observation(driven)))}
            except StopIteration:  # the person quit
                break
        collisions += swarm.step(overrides)
        formation = tracker.update(swarm.positions())
        refusals += tracker.refusal is not None
        swapped = None if swapper is None else swapper.update(swarm.positions(), formation.targets, formation.assignment)
        if swapped is not None:
            formation = tracker.reassign(swapped)
        swarm.set_targets(formation.targets)
        distances = _distances(swarm.positions(), formation.targets)
        active = np.isfinite(distances)
        tracking.append(float(distances[active].mean()) if active.any() else 0.0)
        arrived = distances[active] <= swarm.success_radius
        if reached_at is None and arrived.all() and swarm.stopped()[active].all():
            reached_at = k
            if until_reached:
                break
    final = _distances(swarm.positions(), formation.targets)
    half = tracking[len(tracking) // 2 :]
    return Segment(
        command=command, formation=formation, start_step=start_step,
        steps=swarm.steps - start_step, reached_at=reached_at, final_distances=final,
        collisions=collisions, success_radius=swarm.success_radius,
        max_tracking_distance=max(half) if half else float("nan"), refusals=refusals,
        driven=driven if driver is not None else None,
        room_point=None if room_point is None else (float(room_point[0]), float(room_point[1])),
        swaps=() if swapper is None else tuple(swapper.swaps),
    )  # fmt: skip


ROOM_STALL_STEPS = 20
"""Periods without 0.1 m of progress after which the object agent's walk to room ends, if the
shape fits where it is by then (gating may hold it behind a neighbour)."""


def describe(command: Command) -> str:
    """The command in a few words: "circle around agent 1", "line at top"."""
    return f"{command.shape} {command.preposition.replace('_', ' ')} {command.object.replace('_', ' ')}"


def _make_room(
    swarm: LiveEpisode, command: Command, max_steps: int
) -> tuple[int, int, NDArray[np.float64] | None]:
    """Drive the object agent to where its formation fits (see :func:`room_for`), the others
    stopped; returns (collisions, periods taken, that point or None). Nothing happens when it
    fits already. The caption says so while it drives.

    The walk ends once the agent has arrived or stalled (:data:`ROOM_STALL_STEPS`) where the
    shape fits; it takes at most half of ``max_steps``, so the formation keeps the other half.

    Raises:
        ValueError: the shape does not fit anywhere, or still not where the object agent got to.
    """
    point = room_for(command, swarm.positions(), swarm.config.formation_config())
    if point is None:
        return 0, 0, None
    agent = command.agent
    swarm.status = f"agent {agent} first drives to ({point[0]:.1f}, {point[1]:.1f}), where the {command.shape} fits"
    targets = np.full((swarm.config.n_agents, 2), np.nan)
    targets[agent] = point
    swarm.set_targets(targets)
    collisions = 0
    config = swarm.config.formation_config()
    budget = max(1, max_steps // 2)
    best, best_at = np.inf, 0
    for k in range(1, budget + 1):
        collisions += swarm.step()
        here = swarm.positions()
        distance = float(np.linalg.norm(here[agent] - point))
        if distance < best - 0.1:
            best, best_at = distance, k
        scale = fit_scale(command, here, config, agent, here[agent])
        done = distance <= swarm.success_radius or k - best_at >= ROOM_STALL_STEPS
        if scale > 0 and done:
            return collisions, k, point
    here = swarm.positions()
    if fit_scale(command, here, config, agent, here[agent]) > 0:
        return collisions, budget, point
    raise RoomNotReached(
        f"{command.shape} {command.preposition.replace('_', ' ')} {command.object}: agent "
        f"{agent} is too close to a wall for it and did not reach ({point[0]:.2f}, "
        f"{point[1]:.2f}) m, where it would fit, in {budget} periods"
    )


def _distances(positions: NDArray[np.float64], targets: NDArray[np.float64]) -> NDArray[np.float64]:
    """Distance of each robot to its target (m); NaN where it has none."""
    return np.linalg.norm(positions - targets, axis=1)


@dataclass
class EpisodeResult:
    """One episode: the commands, what each segment achieved, and the record for plots and video."""

    text: str
    config: RunConfig
    segments: list[Segment]
    agent_types: tuple[str, ...]
    paths: NDArray[np.float64]
    """Positions of every robot at every period (N × (steps + 1) × 2, m)."""
    targets: NDArray[np.float64]
    """Targets in force at every period (N × (steps + 1) × 2, m; NaN = none)."""
    frames: list[NDArray[np.uint8]] = field(default_factory=list)
    """One frame per period and the start (rendered episodes whose frames were not streamed)."""
    frame_count: int = 0
    """Frames rendered, kept here or streamed to a video."""
    control_dt: float = 0.1
    wall_s: float = 0.0
    """Seconds spent stepping, planning and rendering (building the world not included)."""
    checkpoints: dict[str, str] = field(default_factory=dict)
    """Which checkpoint file controlled each agent type."""
    planner: dict[str, dict[str, Any]] = field(default_factory=dict)
    """The planner options (``PlannerOptions`` fields) each agent type's controller planned with."""
    masks: NDArray[np.int8] | None = None
    """Action masks each period's actions were chosen under (N × steps × A; 1 = permitted)."""
    headings: NDArray[np.float64] | None = None
    """Headings at every period (N × (steps + 1), rad; NaN for holonomic robots)."""
    stopped: NDArray[np.bool_] | None = None
    """Whether each robot was stopped at every period (N × (steps + 1))."""

    def missed(self, segment: Segment) -> list[diagnosis.Miss]:
        """The robots that missed ``segment``'s formation, and why (:mod:`nlswarm_mj.app.diagnosis`);
        empty when it was reached."""
        if segment.reached:
            return []
        targets = self.targets.copy()  # the next command's first targets overwrite its last period's
        end = segment.start_step + segment.steps
        targets[:, end] = segment.formation.targets
        return diagnosis.missed_robots(
            self.paths, targets, self.agent_types, segment.success_radius, segment.start_step,
            segment.steps, self.masks if self.config.gating else None, self.headings, self.stopped,
            self.control_dt)  # fmt: skip

    @property
    def last(self) -> Segment:
        """The final segment (the only one for a single command)."""
        return self.segments[-1]

    @property
    def steps(self) -> int:
        """Control periods of the whole episode."""
        return int(self.paths.shape[1] - 1)

    @property
    def collisions(self) -> int:
        """Robot-periods in contact, over the whole episode."""
        return sum(s.collisions for s in self.segments)

    def as_dict(self) -> dict[str, Any]:
        """The JSON of ``nlswarm run``: the last formation's figures at the top level, every
        segment's under ``segments``."""
        last = self.last.as_dict(self.control_dt)
        commands = [s.command.as_dict() for s in self.segments]
        return {
            "text": self.text,
            "command": commands[0] if len(commands) == 1 else commands,
            "success_rate": last["success_rate"],
            "mean_final_distance": last["mean_final_distance"],
            "reached": all(s.reached for s in self.segments),
            "time_to_formation_s": last["time_to_formation_s"],
            "steps": self.steps,
            "collisions": self.collisions,
            "wall_s": self.wall_s,
            "success_radius": self.last.success_radius,
            "agent_types": list(self.agent_types),
            "checkpoints": self.checkpoints,
            "planner": self.planner,
            "config": self.config.to_dict(),
            "segments": [{**s.as_dict(self.control_dt), "missed": [m.as_dict() for m in self.missed(s)]}
                         for s in self.segments],
            "missed": [{"segment": k, **m.as_dict()} for k, s in enumerate(self.segments) for m in self.missed(s)],
            "start_positions": self.paths[:, 0].tolist(),
            "final_positions": self.paths[:, -1].tolist(),
            "frames": self.frame_count,
        }


def check_command(command: Command, config: RunConfig) -> Command:
    """Refuse what no start poses could make work, before any simulator is built: an object
    agent the swarm lacks, too few agents for the shape, or a shape that does not fit at its
    place (or, centred on an agent, not even with that agent at the arena's centre).

    Raises:
        ValueError: the task controller's reason.
    """
    check_object_agent(command, config.n_agents)
    anywhere = np.zeros((config.n_agents, 2))  # where the robots are does not change these fits
    if command.agent is None:
        formation_targets(command, anywhere, config.formation_config())
    elif command.preposition in ("around", "at"):
        room_for(command, anywhere, config.formation_config())
    return command


def run_commands(
    text: str,
    commands: Sequence[Command],
    config: RunConfig,
    checkpoints: Sequence[str | os.PathLike[str]] = (),
    driver: Driver | None = None,
    until_reached: bool = True,
    train_missing: bool = False,
    frame_sink: FrameSink | None = None,
) -> EpisodeResult:
    """One episode holding ``commands`` one after the other, each until reached or timed out.

    Args:
        text: what the user typed (kept in the result).
        commands: the parsed commands, in order.
        config: world and episode; ``config.steps`` is the budget of each command.
        checkpoints: explicit controller checkpoints.
        driver: player mode: moves each command's object agent (see :func:`hold_formation`).
        until_reached: end a command's segment once it is reached.
        train_missing: train the default checkpoint of an agent type that has none.
        frame_sink: takes each frame as it is rendered (``video.VideoWriter.append``), so
            that none is kept; None keeps them in the result.

    Raises:
        ValueError: an object agent the swarm lacks, or a formation that does not fit.
        FileNotFoundError: no controller for an agent type (the message says how to train one).
    """
    for command in commands:
        check_command(command, config)
    swarm = LiveEpisode(config, checkpoints, train_missing, frame_sink)
    swarm.title = text
    try:
        swarm.reset()
        if hasattr(driver, "bind"):  # e.g. a viewer window on this swarm's model
            driver.bind(swarm)
        segments = []
        for command in commands:
            driven = command.agent if driver is not None else None
            segments.append(
                hold_formation(swarm, command, config.steps, driver, driven, until_reached)
            )
        return EpisodeResult(
            text=text, config=config, segments=segments, agent_types=swarm.agent_types,
            paths=np.stack(swarm.paths, axis=1), targets=np.stack(swarm.target_history, axis=1),
            frames=swarm.frames, frame_count=swarm.frame_count, control_dt=swarm.control_dt,
            wall_s=swarm.wall_s,
            checkpoints=swarm.checkpoints,
            masks=np.stack(swarm.mask_history, axis=1) if swarm.mask_history else None,
            headings=np.stack(swarm.heading_history, axis=1), stopped=np.stack(swarm.stopped_history, axis=1),
            planner={kind: asdict(c.options) for kind, c in swarm.controllers.items()},
        )  # fmt: skip
    finally:
        if hasattr(driver, "close"):
            driver.close()
        swarm.close()


def run(
    text: str, config: RunConfig = RunConfig(), checkpoints: Sequence[str | os.PathLike[str]] = ()
) -> EpisodeResult:
    """``nlswarm run``: parse ``text`` and run one episode until the formation is reached.

    Raises:
        nlp.ParseError: the text is not a formation command.
        ValueError, FileNotFoundError: as :func:`run_commands`.
    """
    command = nlp.parse(text, backend=config.parser)
    return run_commands(text, [command], config, checkpoints)


def default_output_dir(text: str, root: str | os.PathLike[str] = "runs") -> Path:
    """``runs/<UTC time>-<slug of the text>/``: where ``nlswarm run`` writes what it is not told
    to write elsewhere (created on use)."""
    slug = "-".join("".join(c if c.isalnum() else " " for c in text.lower()).split())[:48]
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    return Path(root) / f"{stamp}-{slug or 'run'}"
