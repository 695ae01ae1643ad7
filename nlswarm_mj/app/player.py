"""Player mode: one robot driven by a person, the rest keeping the formation around it.

The source paper's robustness test: the command names the player's robot as its object ("form a
circle around agent 0"), the person moves that robot, and the task controller's
``tasks.FormationTracker`` moves the targets with it every control period, so the others follow
live. The person's robot is never given a target; the driver chooses its action instead.

Drivers (each a ``pipeline.Driver``: (control period, the robot's observation) -> env action):

- :class:`WaypointDriver`: a scripted path, a list of (t, x, y) waypoints (s, m, m) followed in
  time with the robot's own discrete actions — for headless runs, tests and videos;
- :class:`ActionScript`: a scripted list of actions, one per control period (names or indices);
- :class:`KeyboardDriver`: keys in the terminal, in real time (w/a/s/d or arrows, space = stop,
  q = quit);
- :class:`ViewerDriver`: keys in a ``mujoco.viewer`` window, where a display exists.

A path file (``nlswarm play --path FILE``) is JSON: ``[[t, x, y], ...]`` or
``{"waypoints": [[t, x, y], ...]}`` for waypoints, ``["up", "up", "left", ...]`` or
``{"actions": [...]}`` for actions.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

import nlp
from nlswarm_mj.agents import SPECS
from nlswarm_mj.app.pipeline import Driver, EpisodeResult, FrameSink, RunConfig, run_commands

ARRIVED = 0.1
"""A waypoint follower this close (m) to where the path says it should be waits (stop)."""
SETTLE_S = 10.0
"""Seconds a scripted episode runs on after the path's last waypoint, so the formation settles."""


class WaypointDriver:
    """Follows a timed path: at time t it heads for the path's point at t (linear in between).

    Args:
        agent_type: the driven robot's type (its discrete actions).
        waypoints: K × 3 rows (t, x, y) in s and m, t increasing from >= 0.
        control_dt: the env's control period (s).

    Raises:
        ValueError: not K × 3 finite rows with K >= 1 and strictly increasing times.
    """

    def __init__(self, agent_type: str, waypoints: ArrayLike, control_dt: float = 0.1) -> None:
        w = np.asarray(waypoints, dtype=np.float64)
        if w.ndim != 2 or w.shape[1] != 3 or len(w) == 0 or not np.isfinite(w).all():
            raise ValueError(
                f"waypoints must be rows of (t, x, y) in s and m, at least one; got shape {w.shape}"
            )
        if (w[:, 0] < 0).any() or (np.diff(w[:, 0]) <= 0).any():
            raise ValueError("waypoint times must be >= 0 s and strictly increasing")
        self.agent_type = agent_type
        self.waypoints = w
        self.control_dt = control_dt
        self._actions = SPECS[agent_type].actions

    @property
    def duration_s(self) -> float:
        """Time of the last waypoint (s)."""
        return float(self.waypoints[-1, 0])

    def point(self, t: float) -> NDArray[np.float64]:
        """Where the path is at time ``t`` (s): interpolated, held at both ends (m)."""
        w = self.waypoints
        return np.array([np.interp(t, w[:, 0], w[:, 1]), np.interp(t, w[:, 0], w[:, 2])])

    def __call__(self, step: int, observation: NDArray[np.float64]) -> int:
        goal = self.point((step + 1) * self.control_dt)
        return self._action(observation, goal)

    def _action(self, obs: NDArray[np.float64], goal: NDArray[np.float64]) -> int:
        error = goal - obs[:2]
        distance = float(np.hypot(*error))
        name = "stop"
        if self.agent_type == "holonomic":
            if distance > ARRIVED:
                if abs(error[0]) >= abs(error[1]):
                    name = "right" if error[0] > 0 else "left"
                else:
                    name = "up" if error[1] > 0 else "down"
        elif distance > 2 * ARRIVED:
            turn = _wrap(math.atan2(error[1], error[0]) - obs[2])
            if self.agent_type == "tank":
                if abs(turn) > 0.35:
                    name = "rotate_left" if turn > 0 else "rotate_right"
                else:
                    name = "forward"
            else:
                side = "left" if turn > 0 else "right"
                if abs(turn) > 0.6:
                    name = f"steer_hard_{side}"
                elif abs(turn) > 0.15:
                    name = f"steer_{side}"
                else:
                    name = "forward"
        return self._actions.index(name)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


class ActionScript:
    """Plays a list of actions, one per control period; ``stop`` after the last.

    Raises:
        ValueError: an action the robot's type does not have (names or indices).
    """

    def __init__(
        self, agent_type: str, actions: Sequence[int | str], control_dt: float = 0.1
    ) -> None:
        names = SPECS[agent_type].actions
        out = []
        for k, action in enumerate(actions):
            if isinstance(action, str) and action in names:
                out.append(names.index(action))
            elif isinstance(action, int) and not isinstance(action, bool) and (
                0 <= action < len(names)
            ):
                out.append(action)
            else:
                raise ValueError(
                    f"action {k} of the script, {action!r}, is not one of the {agent_type} "
                    f"robot's: {', '.join(names)} (or 0..{len(names) - 1})"
                )
        self.actions = out
        self.control_dt = control_dt
        self._stop = len(names) - 1

    @property
    def duration_s(self) -> float:
        """How long the script lasts (s)."""
        return self.control_dt * len(self.actions)

    def __call__(self, step: int, observation: NDArray[np.float64]) -> int:
        return self.actions[step] if step < len(self.actions) else self._stop


def load_script(
    path: str | os.PathLike[str], agent_type: str, control_dt: float = 0.1
) -> WaypointDriver | ActionScript:
    """A scripted driver from a path file (see the module docstring for the format).

    Raises:
        FileNotFoundError: no such file.
        ValueError: not JSON, or neither waypoints nor actions.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no path file {str(path)!r}")
    try:
        data: Any = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise ValueError(f"path file {str(path)!r} is not JSON: {err}") from err
    if isinstance(data, dict):
        if set(data) == {"waypoints"}:
            return WaypointDriver(agent_type, data["waypoints"], control_dt)
        if set(data) == {"actions"}:
            return ActionScript(agent_type, data["actions"], control_dt)
        raise ValueError(
            f"path file {str(path)!r}: an object must have exactly one key, 'waypoints' or "
            f"'actions'; got {sorted(data)}"
        )
    if isinstance(data, list) and data and all(isinstance(a, (str, int)) for a in data):
        return ActionScript(agent_type, data, control_dt)
    if isinstance(data, list):
        return WaypointDriver(agent_type, data, control_dt)
    raise ValueError(f"path file {str(path)!r}: expected a list of [t, x, y] or of actions")


KEYS: dict[str, dict[str, str]] = {
    "holonomic": {"w": "up", "s": "down", "a": "left", "d": "right"},
    "tank": {"w": "forward", "s": "backward", "a": "rotate_left", "d": "rotate_right"},
    "bicycle": {"w": "forward", "s": "backward", "a": "steer_left", "d": "steer_right",
                "A": "steer_hard_left", "D": "steer_hard_right"},
}  # fmt: skip
"""Keys of each type's actions; arrows act as w/a/s/d, space stops, q quits."""

_ARROWS = {"\x1b[A": "w", "\x1b[B": "s", "\x1b[D": "a", "\x1b[C": "d"}
_GLFW_KEYS = {265: "w", 264: "s", 263: "a", 262: "d", 87: "w", 83: "s", 65: "a", 68: "d", 32: " ",
              81: "q"}  # fmt: skip


class _KeyState:
    """The action a key chose; it holds until another key (space: stop) — keys are sticky."""

    def __init__(self, agent_type: str) -> None:
        self.names = SPECS[agent_type].actions
        self.keys = KEYS[agent_type]
        self.action = len(self.names) - 1
        self.quit = False

    def press(self, key: str) -> None:
        key = _ARROWS.get(key, key)
        if key == "q":
            self.quit = True
        elif key == " ":
            self.action = len(self.names) - 1
        elif key in self.keys:
            self.action = self.names.index(self.keys[key])
        elif key.lower() in self.keys:
            self.action = self.names.index(self.keys[key.lower()])


def _keys(typed: str) -> list[str]:
    """Split what the terminal delivered into keys: single characters and arrow sequences."""
    keys, i = [], 0
    while i < len(typed):
        width = 3 if typed.startswith("\x1b[", i) else 1
        keys.append(typed[i : i + width])
        i += width
    return keys


class KeyboardDriver:
    """Keys typed in the terminal drive the robot, one control period of real time per step.

    Use it as a context manager: it switches the terminal to unbuffered input and restores it.

    Raises:
        ValueError: standard input is not a terminal (use a path file instead).
    """

    def __init__(self, agent_type: str, control_dt: float = 0.1) -> None:
        if not sys.stdin.isatty():
            raise ValueError(
                "keyboard control needs a terminal; for a headless run give --path FILE "
                "(a JSON list of [t, x, y] waypoints or of actions)"
            )
        self.state = _KeyState(agent_type)
        self.control_dt = control_dt
        self._saved: Any = None
        self._next = time.monotonic()

    def __enter__(self) -> KeyboardDriver:
        import termios
        import tty

        self._saved = termios.tcgetattr(sys.stdin)
        tty.setcbreak(sys.stdin.fileno())
        keys = ", ".join(f"{k}={v}" for k, v in self.state.keys.items())
        print(f"player keys: {keys}, arrows = w/a/s/d, space=stop, q=quit", file=sys.stderr)
        return self

    def __exit__(self, *exc: object) -> None:
        import termios

        termios.tcsetattr(sys.stdin, termios.TCSADRAIN, self._saved)

    def __call__(self, step: int, observation: NDArray[np.float64]) -> int:
        import select

        self._next += self.control_dt
        while True:
            wait = self._next - time.monotonic()
            ready, _, _ = select.select([sys.stdin], [], [], max(wait, 0.0))
            if not ready:
                break
            for key in _keys(os.read(sys.stdin.fileno(), 64).decode(errors="ignore")):
                self.state.press(key)
        self._next = max(self._next, time.monotonic())
        if self.state.quit:
            raise StopIteration
        return self.state.action


class ViewerDriver:
    """Keys in a ``mujoco.viewer`` window drive the robot; the window shows the physics live.

    The window opens when the episode's swarm is built (:meth:`bind`) and closes with it.

    Raises:
        ValueError: no display to open a window on.
    """

    def __init__(self, agent_type: str) -> None:
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise ValueError(
                "no display for mujoco.viewer (DISPLAY is unset); use --keyboard or --path FILE"
            )
        self.state = _KeyState(agent_type)
        self._handle: Any = None
        self._next = 0.0
        self._dt = 0.1

    def bind(self, swarm: Any) -> None:
        """Open the window on ``swarm``'s MuJoCo model.

        Raises:
            ValueError: the swarm does not run on MuJoCo.
        """
        backend = swarm.env.backend
        if not hasattr(backend, "model"):
            raise ValueError(
                "the viewer shows the MuJoCo simulator; use --sim mujoco or --keyboard"
            )
        import mujoco.viewer

        self._handle = mujoco.viewer.launch_passive(
            backend.model, backend.data,
            key_callback=lambda code: self.state.press(_GLFW_KEYS.get(code, "")),
        )  # fmt: skip
        self._dt = swarm.control_dt
        self._next = time.monotonic()

    def __call__(self, step: int, observation: NDArray[np.float64]) -> int:
        self._handle.sync()
        self._next += self._dt
        time.sleep(max(0.0, self._next - time.monotonic()))
        if self.state.quit or not self._handle.is_running():
            raise StopIteration
        return self.state.action

    def close(self) -> None:
        """Close the window."""
        if self._handle is not None:
            self._handle.close()


def check_player_command(text: str, parser: str, n_agents: int) -> nlp.Command:
    """The command of a player episode: it must name the player's robot as its object.

    Raises:
        nlp.ParseError: not a command.
        ValueError: its object is a place, or an agent the swarm lacks.
    """
    command = nlp.parse(text, backend=parser)
    if command.agent is None:
        raise ValueError(
            f"player mode needs a formation relative to the player's robot, e.g. 'form a circle "
            f"around agent 0' or 'a line left of agent 2'; {text!r} is at {command.object}"
        )
    if command.agent >= n_agents:
        raise ValueError(
            f"agent {command.agent} does not exist: agents are numbered 0..{n_agents - 1}"
        )
    return command


def play(
    text: str,
    config: RunConfig,
    driver: Driver,
    checkpoints: Sequence[str | os.PathLike[str]] = (),
    frame_sink: FrameSink | None = None,
) -> EpisodeResult:
    """One player episode: ``text``'s object robot moved by ``driver`` for ``config.steps``
    periods (or until the driver stops), the others holding the formation around it; frames go
    to ``frame_sink`` as they are rendered (``pipeline.run_commands``).

    Raises:
        nlp.ParseError, ValueError: as :func:`check_player_command`, or a formation that does not
            fit around the player's start.
        FileNotFoundError: no controller for an agent type.
    """
    command = check_player_command(text, config.parser, config.n_agents)
    return run_commands(text, [command], config, checkpoints, driver=driver, until_reached=False,
                        frame_sink=frame_sink)  # fmt: skip


def scripted_steps(driver: WaypointDriver | ActionScript, control_dt: float) -> int:
    """Periods a scripted episode runs: the script's length plus :data:`SETTLE_S`."""
    return int(math.ceil((driver.duration_s + SETTLE_S) / control_dt))
