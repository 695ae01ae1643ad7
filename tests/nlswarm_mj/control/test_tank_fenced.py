"""A tank fenced in at all four heading bins, with a way out between them (kinematic simulator, the
run's gate ±60°, 0.35 m): the gate vetoes the drives of its four world moves, forward and backward,
but a heading between two bins points through a gap between its neighbours (formation bench,
development seed 42, "surround agent 4": agent 9 waited there, 0.71 m from its point, for the last
50 s of the command; the gate's forward was free at headings 105-150°, the target's bearing 131°).

Two pieces now get it out, each alone: the tank detour keeps the free drive the gate showed while it
turned to probe the bins and, fenced at all four, turns to that heading and drives out
(``nlswarm_mj.control.tank_gap``, which also frees a tank trapped in an arena corner far from its
target); and near its point the tank closes in along the target's bearing (``fenced_close_in.py``,
``PlannerOptions.close_in_fenced``). With neither, the tank detour waits, as it did before round 21."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from nlswarm_mj.app import training
from nlswarm_mj.control.fenced_close_in import FencedCloseIn
from nlswarm_mj.control import tank_detour
from nlswarm_mj.control.tank_detour import TankDetour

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


def _without_close_in_fenced():
    trained = training.load_default("tank", "kinematic")
    assert trained.controller.options.close_in_fenced  # shipped on
    return trained.with_options(dataclasses.replace(trained.controller.options, close_in_fenced=False)).controller


def test_the_way_out_between_the_bins_alone_brings_the_fenced_tank_to_its_point(drive_tank) -> None:
    path, actions = drive_tank(FENCE, 9, POINT, 300, controller=_without_close_in_fenced())
    assert np.hypot(*(path[-1] - POINT)) <= 0.5
    assert (actions[-20:] == STOP).all()


def test_closing_in_along_the_bearing_alone_brings_the_fenced_tank_to_its_point(monkeypatch: pytest.MonkeyPatch,
                                                                               drive_tank) -> None:
    monkeypatch.setattr(tank_detour.GapMemory, "can_escape", lambda self, i: False)  # no way out between the bins
    path, actions = drive_tank(FENCE, 9, POINT, 300)
    assert np.hypot(*(path[-1] - POINT)) <= 0.5
    assert (actions[-20:] == STOP).all()


def test_with_neither_the_fenced_tank_waits_where_it_is(monkeypatch: pytest.MonkeyPatch, drive_tank) -> None:
    monkeypatch.setattr(tank_detour.GapMemory, "can_escape", lambda self, i: False)
    path, _ = drive_tank(FENCE, 9, POINT, 300, controller=_without_close_in_fenced())
    assert np.hypot(*(path - POINT).T).min() > 0.5  # never within the success radius of its point


def test_bad_arguments_are_refused() -> None:
    detour = next(p for p in training.load_default("tank", "kinematic").controller.pieces if isinstance(p, TankDetour))
    for radius, rest, reach in ((0.0, 30, 1.5), (0.4, -1, 1.5), (2.0, 30, 1.5)):
        with pytest.raises(ValueError, match="fenced close-in needs"):
            FencedCloseIn(detour, radius, rest, reach)
