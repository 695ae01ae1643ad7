"""Compose the MuJoCo model of a swarm from the single-agent MJCF files and a WorldConfig.

The arena file gives floor, light and camera; walls (at ±arena_size/2) and obstacle boxes come
from the config, so they are added here. Each agent K is loaded from its type's file, which
carries the default lidar ring (8 rangefinders); the ring is kept when ``config.lidar_rays`` is
its size and rebuilt through the spec with the file's site class, height and sensor data
otherwise, and every ray gets the cutoff ``config.lidar_range``. The agent gets its hull radius
and (bicycle) its wheelbase, and is attached under the prefix ``agent_K/`` with
``mujoco.MjSpec.attach``. Nothing is ever written as one XML per N.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from nlswarm_mj.sim import model_paths as mp
from nlswarm_mj.sim.world import WorldConfig

WALL_CONTACT_BITS = 2
"""Contact bit shared by walls, obstacles and robot hulls; wheels and the floor use bit 1 (tank)
or bit 4 (bicycle: its wheels reach past its hull, so bit 4 is one only the floor accepts), so a
wheel touches only the floor and a robot meets walls and other robots with its hull alone."""

MIN_AGENT_RADIUS = 0.18
"""Smallest hull radius (m) that still covers the wheels (tank wheels reach 0.175 m sideways)."""


def ray_quat(angle: float) -> np.ndarray:
    """Quaternion of a site whose +z axis (the rangefinder's ray) points along body angle ``angle``.

    The agent files' lidar sites carry exactly these values, for ``angle = 2*pi*r/8``.
    """
    down_to_x = np.array([math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0])  # z -> +x
    about_z = np.array([math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)])
    quat = np.zeros(4)
    mujoco.mju_mulQuat(quat, about_z, down_to_x)
    return quat


def _set_lidar(spec: mujoco.MjSpec, agent_type: str, rays: int, cutoff: float) -> None:
    """Give the robot ``rays`` rangefinders with ``cutoff``, keeping the file's ring if it fits.

    A ring of another size replaces the file's: same body, class, height and sensor data, only
    the count (and so the angles) differ, so it sees the world the way the file's ring does.
    """
    ring: list[mujoco.MjsSensor] = []
    while (sensor := spec.sensor(mp.LIDAR_SENSOR.format(r=len(ring)))) is not None:
        ring.append(sensor)
    if not ring:
        first = mp.LIDAR_SENSOR.format(r=0)
        raise ValueError(f"{mp.AGENT_XML[agent_type]} has no lidar ring (no sensor {first!r})")
    if len(ring) != rays:
        template = spec.site(ring[0].objname)
        body, default, z = template.parent, template.classname, float(template.pos[2])
        intprm = list(ring[0].intprm)
        for sensor in ring:
            site = spec.site(sensor.objname)
            spec.delete(sensor)
            spec.delete(site)
        ring = []
        for r in range(rays):
            site = body.add_site(
                default=default,
                name=mp.LIDAR_SITE.format(r=r),
                pos=[0.0, 0.0, z],
                quat=ray_quat(2.0 * math.pi * r / rays),
            )
            ring.append(
                spec.add_sensor(
                    name=mp.LIDAR_SENSOR.format(r=r),
                    type=mujoco.mjtSensor.mjSENS_RANGEFINDER,
                    objtype=mujoco.mjtObj.mjOBJ_SITE,
                    objname=site.name,
                    intprm=intprm,
                )
            )
    for sensor in ring:
        sensor.cutoff = cutoff


def agent_spec(agent_type: str, config: WorldConfig) -> mujoco.MjSpec:
    """One robot of ``agent_type``, set up for ``config``: lidar ring, hull radius, wheelbase.

    Args:
        agent_type: one of ``agents.AGENT_TYPES``.
        config: the world (lidar rays and range, agent radius, bicycle wheelbase).

    Returns:
        An uncompiled spec of the robot, element names unprefixed.

    Raises:
        ValueError: an unknown type, or a hull too small to cover the wheels.
    """
    if agent_type not in mp.AGENT_XML:
        raise ValueError(f"unknown agent type {agent_type!r}; allowed: {', '.join(mp.AGENT_XML)}")
    if config.agent_radius < MIN_AGENT_RADIUS:
        raise ValueError(
            f"agent_radius {config.agent_radius} m is below {MIN_AGENT_RADIUS} m, the smallest hull "
            "that covers the MuJoCo robots' wheels"
        )
    spec = mujoco.MjSpec.from_file(str(mp.AGENT_XML[agent_type]))
    hull = spec.geom(mp.HULL_GEOM)
    hull.size = [config.agent_radius, hull.size[1], hull.size[2]]
    if agent_type == "bicycle":
        half = config.bicycle_wheelbase / 2.0
        spec.body(mp.BICYCLE_FRONT_BODY).pos = [half, 0.0, 0.0]
        spec.body(mp.BICYCLE_REAR_BODY).pos = [-half, 0.0, 0.0]
    _set_lidar(spec, agent_type, config.lidar_rays, config.lidar_range)
    return spec


def _add_box(
    spec: mujoco.MjSpec, name: str, x: float, y: float, half_x: float, half_y: float
) -> None:
    spec.worldbody.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half_x, half_y, mp.WALL_HEIGHT / 2.0],
        pos=[x, y, mp.WALL_HEIGHT / 2.0],
        rgba=[0.45, 0.45, 0.5, 1.0],
        friction=[0.5, 0.005, 0.0001],
        contype=WALL_CONTACT_BITS,
        conaffinity=WALL_CONTACT_BITS,
    )


def swarm_spec(config: WorldConfig) -> mujoco.MjSpec:
    """The whole world as a spec: arena, walls, obstacles and one attached robot per agent.

    Every robot is attached at the origin; the backend's ``reset`` places them.

    Args:
        config: the world to build.

    Returns:
        An uncompiled spec; agent K's elements are named ``agent_K/<name>``.

    Raises:
        ValueError: a bad agent type or radius (see :func:`agent_spec`).
    """
    spec = mujoco.MjSpec.from_file(str(mp.ARENA_XML))
    half = config.arena_size / 2.0
    t = mp.WALL_THICKNESS / 2.0
    span = half + mp.WALL_THICKNESS
    east, west, north, south = mp.WALL_GEOMS
    _add_box(spec, east, half + t, 0.0, t, span)
    _add_box(spec, west, -half - t, 0.0, t, span)
    _add_box(spec, north, 0.0, half + t, span, t)
    _add_box(spec, south, 0.0, -half - t, span, t)
    for k, ob in enumerate(config.obstacles):
        _add_box(spec, mp.OBSTACLE_GEOM.format(k=k), ob.x, ob.y, ob.half_x, ob.half_y)
    for i, agent_type in enumerate(config.agent_types):
        frame = spec.worldbody.add_frame()
        spec.attach(agent_spec(agent_type, config), prefix=mp.agent_prefix(i), frame=frame)
    return spec


def compile_swarm(config: WorldConfig) -> mujoco.MjModel:
    """Compile :func:`swarm_spec` into a model."""
    return swarm_spec(config).compile()
