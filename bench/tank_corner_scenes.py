"""Lone tanks that start by an arena wall or in a corner: do they get going? (issue 11, round 21)

Run:  PYTHONPATH=. .venv/bin/python bench/tank_corner_scenes.py > OUT.txt

One tank, the shipped kinematic controller under the run's gate (±60°, 0.35 m), 400 periods, at 7 start
positions (3 corners 0.30-0.32 m from both walls, one corner 0.35/0.38 m, 3 single walls 0.32-0.34 m) x 8
headings x 3 targets 4-9 m away; one line per scene: its final distance to the target, how far it moved,
MISS where it ended more than 0.5 m from the target. Within about 0.39 m of both walls the gate vetoes the
drives of all four heading bins (docs/cml.md, the tank detour).
"""

from __future__ import annotations

import math
import sys

import numpy as np

sys.path.insert(0, ".")  # the tests' shared scene driver
from tests.nlswarm_mj.control.conftest import drive_tank_among  # noqa: E402

STARTS = [(4.7, 4.7), (4.65, 4.62), (-4.7, 4.68), (4.7, -4.7), (0.0, 4.68), (4.68, 0.5), (-2.0, -4.66)]


def main() -> None:
    for x, y in STARTS:
        for heading in range(0, 360, 45):
            for target in [(0.0, 0.0), (-x * 0.9, y * 0.95), (x * 0.95, -y * 0.9)]:
                path, _ = drive_tank_among(np.array([[x, y, math.radians(heading)]]), 0, target, 400)
                d = float(np.hypot(*(path[-1] - target)))
                moved = float(np.hypot(*(path[-1] - path[0])))
                print(f"({x},{y}) hd {heading} tgt {target} -> final {d:.2f} moved {moved:.2f} {'MISS' if d > 0.5 else ''}",
                      flush=True)


if __name__ == "__main__":
    main()
