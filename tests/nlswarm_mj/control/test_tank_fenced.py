"""A tank fenced in at all four heading bins, with a way out between them (kinematic simulator, the
run's gate ±60°, 0.35 m): the gate vetoes the drives of its four world moves, forward and backward,
but a heading between two bins points through a gap between its neighbours (formation bench,
development seed 42, "surround agent 4": agent 9 waited there, 0.71 m from its point, for the last
50 s of the command; the gate's forward was free at headings 105-150°, the target's bearing 131°).

The tank detour waited there (a known miss, kept as a strict expected failure while it did; a
way out between the bins measured in round 19 was not kept: BENCHMARKS.md, "Tank-only swarms: a way out
between the heading bins, measured and not kept"). It now keeps the free drive the gate showed while it
turned to probe the bins and, fenced at all four, turns to that heading and drives out
(``nlswarm_mj.control.tank_gap``): the tank reaches its point and stops."""

from __future__ import annotations

import numpy as np

STOP = 4  # the tank's env action ``stop``

# seed 42, "surround agent 4", when the command ended: agent 9 (last row) and its point; the others stand
FENCE = np.array([[-2.724, -0.689, 0.022], [-2.25, 0.019, -0.114], [-4.168, -1.123, 1.557], [-2.651, 0.237, -1.613],
                  [-3.496, -0.466, 1.749], [-4.44, -0.376, 1.681], [-3.802, 0.515, -2.409], [-3.883, -1.404, -0.066],
                  [-3.297, -1.309, -1.455], [-3.03, -0.001, -0.65]])
POINT = (-3.496, 0.538)


def test_a_tank_fenced_at_its_four_heading_bins_takes_the_heading_between_them_to_its_point(drive_tank) -> None:
    path, actions = drive_tank(FENCE, 9, POINT, 300)
    assert np.hypot(*(path[-1] - POINT)) <= 0.5
    assert (actions[-20:] == STOP).all()  # and it stopped there
