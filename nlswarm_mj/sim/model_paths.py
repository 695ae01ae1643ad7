"""Where the MJCF files live and what their elements are called: names once, in one place.

The single-agent files in ``models/`` name their elements without a prefix; the swarm
composer attaches agent K under the prefix ``agent_K/`` (``agent_prefix``), so the compiled
swarm's names are e.g. ``agent_3/chassis``. The backend looks every id and address up once,
after compiling, from these names; a control step does no string lookups.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import models as _models_package

MODELS_DIR: Path = Path(str(resources.files(_models_package)))
"""The ``models/`` package folder (works for editable and plain installs)."""

AGENT_XML: dict[str, Path] = {
    "holonomic": MODELS_DIR / "holonomic" / "holonomic.xml",
    "tank": MODELS_DIR / "tank" / "tank.xml",
    "bicycle": MODELS_DIR / "bicycle" / "bicycle.xml",
}
"""One robot per file, per agent type."""

SCENE_XML: dict[str, Path] = {name: path.parent / "scene.xml" for name, path in AGENT_XML.items()}
"""Single-robot scenes (robot + floor + light) for ``python -m mujoco.viewer --mjcf=...``."""

ARENA_XML: Path = MODELS_DIR / "arena" / "arena.xml"
"""Floor, light and top-down camera; walls and obstacles are added in code (their size is config)."""

# --- element names inside one agent file -------------------------------------------------------
ROOT_BODY = "chassis"
"""The robot's root body: its pose is the agent's pose (x, y, yaw)."""
HULL_GEOM = "hull"
"""The chassis collision cylinder that spans the lidar plane, so other robots' rays hit it."""
LIDAR_BODY = "chassis"
"""Body that carries the lidar sites (rays exclude only this body's own geoms)."""
LIDAR_CLASS = "{agent_type}/lidar"
"""Name pattern of the default class of the lidar sites in each agent file."""
LIDAR_SITE = "lidar_{r}"
"""Name pattern of rangefinder site r; each agent file has r = 0..7, the composer rebuilds the
ring when the config asks for another count."""
LIDAR_SENSOR = "lidar_{r}"
"""Name pattern of rangefinder sensor r."""
LIDAR_HEIGHT = 0.15
"""Height of the lidar plane above the floor (m), as in the agent files: above every wheel,
inside every hull."""

HOLONOMIC_JOINTS = ("slide_x", "slide_y", "yaw")
"""Planar base: world-frame slides and a yaw hinge."""
HOLONOMIC_ACTUATORS = ("drive_x", "drive_y", "yaw_hold")
"""Velocity actuators on the slides; a position actuator that keeps the heading."""

TANK_ACTUATORS = ("left_wheel", "right_wheel")
"""Velocity actuators on the two driven wheel hinges."""
TANK_WHEEL_RADIUS = 0.06
"""Radius of the tank's wheels (m), as in tank.xml."""
TANK_TRACK = 0.32
"""Distance between the tank's wheel centres (m), as in tank.xml."""

BICYCLE_ACTUATORS = ("steer", "rear_wheel")
"""Position actuator on the steering hinge; velocity actuator on the rear wheel hinge."""
BICYCLE_STEER_JOINT = "steer"
"""The steering hinge (its angle is the ``steer`` observation)."""
BICYCLE_FRONT_BODY = "front_fork"
"""Steered body at the front axle; the composer moves it to set the wheelbase."""
BICYCLE_REAR_BODY = "rear_wheel"
"""Rear wheel body; the composer moves it to set the wheelbase."""
BICYCLE_WHEEL_RADIUS = 0.06
"""Radius of the bicycle's wheels (m), as in bicycle.xml."""

# --- names the composer gives --------------------------------------------------------------------
WALL_GEOMS = ("wall_east", "wall_west", "wall_north", "wall_south")
"""The four arena walls (their inner faces stand at ±arena_size/2)."""
OBSTACLE_GEOM = "obstacle_{k}"
"""Name pattern of obstacle box k."""
FLOOR_GEOM = "floor"
"""The arena floor (wheel–floor contact is not a collision)."""
TOP_CAMERA = "top"
"""Orthographic camera looking straight down at the arena."""
WALL_HEIGHT = 0.3
"""Height of walls and obstacles (m)."""
WALL_THICKNESS = 0.1
"""Thickness of the walls (m), outside the arena."""


def agent_prefix(index: int) -> str:
    """Name prefix of agent ``index`` in a composed swarm, e.g. ``agent_3/``."""
    return f"agent_{index}/"
