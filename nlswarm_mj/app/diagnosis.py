"""Why a robot missed its target: classified from its recorded path and the episode's record.

A run that does not reach its formation should say which robots missed, by how much and why, so
that a person (or the next controller fix) knows where to look. Each missed robot — a formation
robot that, when its command ended, was not within the success radius of its target and stopped —
gets one of :data:`REASONS`, judged over the last :data:`WINDOW` periods of its command (fewer if
the command ran fewer), tried in this order:

- ``not stopped``: within the success radius but still moving faster than the stop speed (it
  arrived and never settled);
- ``timed out``: still closing in — it got at least :data:`PROGRESS` m closer than its best
  distance before the window — when the periods ran out;
- ``gated``: the lidar gate vetoed its move toward the target (the action whose direction is
  closest to the bearing of the target, if one lies within :data:`TOWARD` of it) in at least
  :data:`GATED_SHARE` of the window's periods in which it had such a move (the env's action
  masks, recorded per period);
- ``stuck``: it travelled less than :data:`STILL` m in the window, far from its target (a tank
  spinning in place, a robot pushing into another);
- ``orbiting``: it kept moving but got no closer (circling the target, or wandering).

Everything here works on arrays — positions, targets, masks, headings, stopped flags — so the
classification is tested on constructed paths, and the same code explains ``nlswarm run`` and
the formation bench.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.agents import HOLONOMIC_WORLD_ANGLE, SPECS

REASONS: tuple[str, ...] = ("not stopped", "timed out", "gated", "stuck", "orbiting")
"""The classes of a missed robot, in the order they are tried."""

WINDOW = 50
"""Periods (5 s at 0.1 s) at the end of a command over which a miss is judged."""
PROGRESS = 0.1
"""Metres closer than its best before the window that count as still closing in (evaluate's
``stuck_progress``)."""
STILL = 0.2
"""Metres travelled in the window below which a robot barely moved."""
GATED_SHARE = 0.5
"""Share of the window's periods with a move toward the target in which that move was vetoed."""
TOWARD = np.pi / 3
"""Largest angle (rad) between a move and the bearing of the target for it to count as toward it."""
MIN_TOWARD_PERIODS = 5
"""Fewest periods with a move toward the target for the gate to be judged at all."""


def move_directions(agent_type: str) -> tuple[NDArray[np.float64], bool]:
    """Direction of each action (rad; NaN = moves nothing: turns and stop) and whether they are
    world-frame (holonomic) rather than relative to the heading (tank, bicycle: forward 0,
    backward pi; a bicycle's steering primitives drive forward, so they count as forward)."""
    actions = SPECS[agent_type].actions
    if agent_type == "holonomic":
        return np.array([HOLONOMIC_WORLD_ANGLE[a] for a in actions]), True
    out = np.full(len(actions), np.nan)
    for i, a in enumerate(actions):
        if a == "forward" or a.startswith("steer"):
            out[i] = 0.0
        elif a == "backward":
            out[i] = np.pi
    return out, False


@dataclass(frozen=True)
class Miss:
    """One robot that missed: ``agent`` (its index), ``type`` (its robot type), ``distance_m``
    (to its target when the command ended), ``reason`` (one of :data:`REASONS`), ``detail`` (the
    evidence, in words)."""

    agent: int
    type: str
    distance_m: float
    reason: str
    detail: str

    def as_dict(self) -> dict:
        """The JSON entry of ``missed``."""
        return asdict(self)

    def line(self) -> str:
        """One line of the printed summary."""
        return f"agent {self.agent} ({self.type}) {self.distance_m:.2f} m off: {self.reason} — {self.detail}"


def toward_vetoed(
    positions: NDArray[np.float64], targets: NDArray[np.float64], headings: NDArray[np.float64],
    masks: NDArray[np.int8], agent_type: str,
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Per period (T): whether the robot had a move toward its target, and whether the gate
    vetoed it. ``positions``, ``targets`` (T × 2) and ``headings`` (T) are where it stood when
    each period's action was chosen, ``masks`` (T × A) what it was allowed."""
    directions, world = move_directions(agent_type)
    delta = targets - positions
    bearing = np.arctan2(delta[:, 1], delta[:, 0])
    frame = np.zeros(len(bearing)) if world else headings
    angles = directions[None, :] + frame[:, None]  # T × A, world frame
    gap = np.abs((angles - bearing[:, None] + np.pi) % (2 * np.pi) - np.pi)
    gap = np.where(np.isnan(gap), np.inf, gap)
    best = np.argmin(gap, axis=1)
    has = (gap[np.arange(len(best)), best] <= TOWARD) & np.isfinite(bearing)
    vetoed = has & (masks[np.arange(len(best)), best] == 0)
    return has, vetoed


def classify(
    positions: NDArray[np.float64],
    targets: NDArray[np.float64],
    success_radius: float,
    agent_type: str,
    headings: NDArray[np.float64] | None = None,
    masks: NDArray[np.int8] | None = None,
    stopped: NDArray[np.bool_] | None = None,
    control_dt: float = 0.1,
    window: int = WINDOW,
) -> tuple[str, str]:
    """Why one robot missed: (reason, detail in words).

    Args:
        positions: its positions over its command (T + 1 × 2, m), the start included.
        targets: its target at each of those periods (T + 1 × 2; NaN rows, e.g. while the object
            agent first drove to room, are skipped).
        success_radius: the arrival radius (m).
        agent_type: its robot type (which moves head where).
        headings: its heading at each period (T + 1, rad; ignored for holonomic robots).
        masks: its action mask for each period's action (T × A, 1 = permitted); None: the gate
            is not judged (no record, or gating off).
        stopped: whether it was stopped at each period (T + 1); None: judged from its last step.
        control_dt: seconds per period.
        window: periods judged.
    """
    positions = np.asarray(positions, dtype=np.float64)
    targets = np.asarray(targets, dtype=np.float64)
    live = np.flatnonzero(np.isfinite(targets).all(axis=1))
    if not len(live):
        raise ValueError("the robot never had a target")
    first = max(live[0], len(positions) - 1 - window)
    distance = np.linalg.norm(positions - targets, axis=1)
    final = float(distance[-1])
    span = len(positions) - 1 - first
    seconds = span * control_dt
    steps = np.linalg.norm(np.diff(positions[first:], axis=0), axis=1)
    travelled = float(steps.sum())
    if final <= success_radius:
        moving = span if stopped is None else int((~np.asarray(stopped[first + 1:], dtype=bool)).sum())
        return "not stopped", (f"within {success_radius:g} m of its target but not settled: moving in {moving} "
                               f"of the last {span} periods")
    before = distance[live[0]: first + 1]
    best_before = float(np.nanmin(before))
    best_in = float(np.nanmin(distance[first + 1:])) if span else best_before
    if best_in <= best_before - PROGRESS and final <= best_before - PROGRESS / 2:
        return "timed out", (f"still closing in: {best_before - final:.2f} m closer in the last {seconds:.1f} s "
                             f"when the periods ran out")
    if masks is not None and span:
        heading = np.zeros(len(positions)) if headings is None else np.asarray(headings, dtype=np.float64)
        rows = slice(first, len(positions) - 1)  # the state each action was chosen in
        has, vetoed = toward_vetoed(positions[rows], targets[rows], heading[rows], np.asarray(masks)[rows], agent_type)
        if has.sum() >= MIN_TOWARD_PERIODS and vetoed.sum() >= GATED_SHARE * has.sum():
            return "gated", (f"its lidar gate vetoed the move toward its target in {int(vetoed.sum())} of the "
                             f"{int(has.sum())} periods it had one, in the last {seconds:.1f} s")
    if travelled < STILL:
        return "stuck", f"moved {travelled:.2f} m in the last {seconds:.1f} s"
    return "orbiting", (f"moved {travelled:.1f} m in the last {seconds:.1f} s but got no closer than "
                        f"{best_in:.2f} m (best before {best_before:.2f} m)")


def missed_robots(
    paths: NDArray[np.float64],
    targets: NDArray[np.float64],
    agent_types: Sequence[str],
    success_radius: float,
    start: int,
    steps: int,
    masks: NDArray[np.int8] | None = None,
    headings: NDArray[np.float64] | None = None,
    stopped: NDArray[np.bool_] | None = None,
    control_dt: float = 0.1,
    window: int = WINDOW,
) -> list[Miss]:
    """Every formation robot of one command that, at its end, was not within ``success_radius``
    of its target and stopped, with why (:func:`classify`).

    Args:
        paths: every robot's positions over the episode (N × (S + 1) × 2).
        targets: the targets in force (N × (S + 1) × 2; NaN = none).
        agent_types: one per robot.
        success_radius: arrival radius (m).
        start, steps: the command's first period and how many it ran.
        masks: action masks per period (N × S × A) or None.
        headings: headings (N × (S + 1)) or None.
        stopped: stopped flags (N × (S + 1)) or None (then a robot within the radius counts as
            arrived).
    """
    end = start + steps
    out = []
    for i, kind in enumerate(agent_types):
        target = targets[i, start: end + 1]
        if not np.isfinite(target[-1]).all():
            continue  # the object agent, or a robot without a target
        distance = float(np.linalg.norm(paths[i, end] - target[-1]))
        settled = True if stopped is None else bool(stopped[i, end])
        if distance <= success_radius and settled:
            continue
        reason, detail = classify(
            paths[i, start: end + 1], target, success_radius, kind,
            None if headings is None else headings[i, start: end + 1],
            None if masks is None else masks[i, start: end],
            None if stopped is None else stopped[i, start: end + 1], control_dt, window,
        )  # fmt: skip
        out.append(Miss(i, kind, distance, reason, detail))
    return out


def counts(misses: Sequence[Miss]) -> dict[str, int]:
    """How many misses of each reason (every reason listed, zeros included)."""
    return {reason: sum(m.reason == reason for m in misses) for reason in REASONS}
