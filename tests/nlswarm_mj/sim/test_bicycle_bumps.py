"""MuJoCo bicycles bump into each other and stay upright: their wheels (which reach past the hull)
touch only the floor, so a driven tyre cannot climb a neighbour's wheel and roll the robot over.

The scenarios are the bumps that overturned a bicycle when wheels still met wheels: driven head-on
into a parked bicycle's front wheel, into its rear wheel, and reversing on a hard steer into its
side (the misses of ``nlswarm evaluate --agent-type bicycle --sim mujoco``, BENCHMARKS.md issue 11).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from nlswarm_mj.agents import SPECS
from nlswarm_mj.sim import model_paths as mp
from nlswarm_mj.sim.backends.mujoco_backend import MujocoBackend
from nlswarm_mj.sim.world import WorldConfig

ACTIONS = SPECS["bicycle"].actions
FORWARD, BACKWARD, STOP = (ACTIONS.index(a) for a in ("forward", "backward", "stop"))
HARD_LEFT, HARD_RIGHT = ACTIONS.index("steer_hard_left"), ACTIONS.index("steer_hard_right")
UPRIGHT_DEG = 15.0
"""Largest tilt a bump may cause: a low-speed push rocks a bicycle on its outriggers, no more."""


def _tilt_deg(backend: MujocoBackend, agent: int) -> float:
    """Angle (deg) of the chassis' z axis from the vertical."""
    body = backend.model.body(mp.agent_prefix(agent) + mp.ROOT_BODY).id
    return math.degrees(math.acos(min(1.0, max(-1.0, backend.data.xmat[body][8]))))


@pytest.mark.parametrize(
    ("bearing_deg", "heading_deg", "motions"),
    [
        (0, 180, [FORWARD] * 30),  # head-on into the parked bicycle's front wheel (overturned it)
        (0, 180, [FORWARD] * 3 + [HARD_LEFT] * 27),  # the same, turning as it pushes (overturned it)
        (180, 0, [FORWARD] * 3 + [HARD_LEFT] * 27),  # into its rear wheel (tilted it 30 deg)
        (150, 330, [BACKWARD] * 3 + [HARD_RIGHT] * 27),  # reversing on a hard steer into its side
        (210, 30, [BACKWARD] * 3 + [HARD_LEFT] * 27),
    ],
)
def test_a_bicycle_driven_into_a_parked_one_leaves_both_upright(
    bearing_deg: float, heading_deg: float, motions: list[int]
) -> None:
    backend = MujocoBackend(WorldConfig(("bicycle", "bicycle")))
    b = math.radians(bearing_deg)
    pusher = [0.5 * math.cos(b), 0.5 * math.sin(b), math.radians(heading_deg)]
    backend.reset(np.random.default_rng(0), poses=np.array([[0.0, 0.0, 0.0], pusher]))
    worst, bumps = 0.0, 0
    for motion in motions:  # 3 s at the sim's speeds
        report = backend.step(np.array([STOP, motion]))
        worst = max(worst, _tilt_deg(backend, 0), _tilt_deg(backend, 1))
        bumps += int(report.collisions[1])
    assert not report.diverged
    assert bumps > 0  # the two did meet
    assert worst < UPRIGHT_DEG, f"a bicycle tilted {worst:.1f} deg"


def test_bicycle_wheels_can_touch_the_floor_and_nothing_else() -> None:
    """In a mixed swarm, a bicycle wheel or outrigger pairs with the floor and with no geom of
    another robot (MuJoCo collides two geoms when either's contype meets the other's conaffinity)."""
    backend = MujocoBackend(WorldConfig(("bicycle", "tank", "holonomic", "bicycle")))
    m = backend.model
    floor = m.geom(mp.FLOOR_GEOM).id
    pre = mp.agent_prefix(0)
    names = ("rear_wheel", "front_wheel", "outrigger_left", "outrigger_right")
    rolling = [m.geom(pre + name).id for name in names]
    own_body = m.body(pre + mp.ROOT_BODY).id
    for g in rolling:
        pairs = (m.geom_contype[g] & m.geom_conaffinity) | (m.geom_conaffinity[g] & m.geom_contype)
        touching = set(np.flatnonzero(pairs != 0)) - {g}
        others = {k for k in touching if m.body_rootid[m.geom_bodyid[k]] != own_body}
        assert others == {floor}, [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, k) for k in others]
