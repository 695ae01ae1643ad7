"""Every MJCF scene compiles, is fully named, carries and reads its lidar ring, and steps 2 s of
random actions with no MuJoCo warning."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from nlswarm_mj.sim import model_paths as mp
from nlswarm_mj.agents import AGENT_TYPES, SPECS
from nlswarm_mj.sim.backends.mujoco_backend import MujocoBackend
from nlswarm_mj.sim.world import Obstacle, WorldConfig
from nlswarm_mj.sim.composition import agent_spec, compile_swarm, ray_quat

NAMED = (
    (mujoco.mjtObj.mjOBJ_BODY, "nbody"),
    (mujoco.mjtObj.mjOBJ_JOINT, "njnt"),
    (mujoco.mjtObj.mjOBJ_GEOM, "ngeom"),
    (mujoco.mjtObj.mjOBJ_SITE, "nsite"),
    (mujoco.mjtObj.mjOBJ_ACTUATOR, "nu"),
    (mujoco.mjtObj.mjOBJ_SENSOR, "nsensor"),
)


@pytest.mark.parametrize("agent_type", AGENT_TYPES)
def test_single_agent_scene_steps_without_warnings(agent_type: str) -> None:
    model = mujoco.MjModel.from_xml_path(str(mp.SCENE_XML[agent_type]))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    lo, hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    for _ in range(20):  # 2 s, a new random command every 0.1 s
        data.ctrl[:] = rng.uniform(lo, hi) * 0.3
        mujoco.mj_step(model, data, nstep=round(0.1 / model.opt.timestep))
    assert all(w.number == 0 for w in data.warning)
    assert np.isfinite(data.qpos).all()


@pytest.mark.parametrize("agent_type", AGENT_TYPES)
def test_every_element_of_the_agent_file_is_named(agent_type: str) -> None:
    model = mujoco.MjModel.from_xml_path(str(mp.AGENT_XML[agent_type]))
    for objtype, count in NAMED:
        for i in range(1 if objtype == mujoco.mjtObj.mjOBJ_BODY else 0, getattr(model, count)):
            assert mujoco.mj_id2name(model, objtype, i), f"{agent_type}: unnamed {objtype.name} {i}"
    assert model.body(mp.ROOT_BODY).id == 1


def test_swarm_has_one_lidar_ring_per_agent_with_the_configured_cutoff() -> None:
    config = WorldConfig(("tank", "bicycle", "holonomic"), lidar_rays=12, lidar_range=2.5)
    model = compile_swarm(config)
    assert model.nsensor == 3 * 12
    assert np.all(model.sensor_type == mujoco.mjtSensor.mjSENS_RANGEFINDER)
    np.testing.assert_allclose(model.sensor_cutoff, 2.5)
    for i in range(3):
        assert model.site(f"{mp.agent_prefix(i)}{mp.LIDAR_SITE.format(r=11)}").id >= 0


FILE_RAYS = 8
"""The ring each agent file carries (WorldConfig's default lidar_rays)."""


@pytest.mark.parametrize("agent_type", AGENT_TYPES)
def test_agent_scene_alone_carries_an_eight_ray_lidar_ring_on_named_sites(agent_type: str) -> None:
    model = mujoco.MjModel.from_xml_path(str(mp.SCENE_XML[agent_type]))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert model.nsensor == FILE_RAYS
    chassis = model.body(mp.ROOT_BODY).id
    for r in range(FILE_RAYS):
        sensor = model.sensor(mp.LIDAR_SENSOR.format(r=r))
        site = model.site(mp.LIDAR_SITE.format(r=r))
        assert sensor.type[0] == mujoco.mjtSensor.mjSENS_RANGEFINDER
        assert sensor.objtype[0] == mujoco.mjtObj.mjOBJ_SITE and sensor.objid[0] == site.id
        assert sensor.cutoff[0] == WorldConfig(("holonomic",)).lidar_range
        assert site.bodyid[0] == chassis
        assert data.site_xpos[site.id, 2] == pytest.approx(mp.LIDAR_HEIGHT, abs=1e-12)
        # the file's rays follow the composer's convention, so a rebuilt ring of any count matches
        np.testing.assert_allclose(site.quat, ray_quat(2 * math.pi * r / FILE_RAYS), atol=1e-15)
    spec = mujoco.MjSpec.from_file(str(mp.SCENE_XML[agent_type]))
    assert spec.site(mp.LIDAR_SITE.format(r=0)).classname.name == mp.LIDAR_CLASS.format(
        agent_type=agent_type
    )


@pytest.mark.parametrize("agent_type", AGENT_TYPES)
def test_agent_scene_lidar_reads_the_distance_to_a_box_facing_each_ray(agent_type: str) -> None:
    spec = mujoco.MjSpec.from_file(str(mp.SCENE_XML[agent_type]))
    distances = 0.6 + 0.15 * np.arange(FILE_RAYS)  # ray r faces a box whose near face is this far
    for r, dist in enumerate(distances):
        angle = 2 * math.pi * r / FILE_RAYS
        depth = 0.05
        spec.worldbody.add_geom(
            name=f"box_{r}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[depth, 0.08, 0.15],
            pos=[(dist + depth) * math.cos(angle), (dist + depth) * math.sin(angle), 0.15],
            quat=[math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)],
        )
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)  # the robot stands at the origin, heading +x
    ranges = [
        data.sensordata[model.sensor_adr[model.sensor(mp.LIDAR_SENSOR.format(r=r)).id]]
        for r in range(FILE_RAYS)
    ]
    np.testing.assert_allclose(ranges, distances, atol=1e-6)  # the robot stands exactly at qpos0


@pytest.mark.parametrize("rays", [5, FILE_RAYS, 12])
def test_composer_keeps_or_rebuilds_the_ring_like_the_files(rays: int) -> None:
    config = WorldConfig(("tank",), lidar_rays=rays, lidar_range=2.0)
    file_spec = mujoco.MjSpec.from_file(str(mp.AGENT_XML["tank"]))
    file_site = file_spec.site(mp.LIDAR_SITE.format(r=0))
    spec = agent_spec("tank", config)
    assert len(spec.sensors) == rays and len(spec.sites) == rays
    for r in range(rays):
        site = spec.site(mp.LIDAR_SITE.format(r=r))
        assert site.parent.name == mp.LIDAR_BODY
        assert site.classname.name == mp.LIDAR_CLASS.format(agent_type="tank")
        assert site.group == file_site.group
        np.testing.assert_array_equal(site.pos, file_site.pos)
        np.testing.assert_allclose(site.quat, ray_quat(2 * math.pi * r / rays), atol=1e-15)
        sensor = spec.sensor(mp.LIDAR_SENSOR.format(r=r))
        assert sensor.objname == site.name and sensor.cutoff == 2.0
        np.testing.assert_array_equal(sensor.intprm, file_spec.sensor("lidar_0").intprm)


SWARMS = {
    "holonomic": WorldConfig(("holonomic",) * 4),
    "tank": WorldConfig(("tank",) * 4),
    "bicycle": WorldConfig(("bicycle",) * 4),
    "mixed": WorldConfig(("holonomic", "tank", "bicycle") * 2),
    "obstacles": WorldConfig(
        ("holonomic", "tank", "bicycle") * 2,
        arena_size=6.0,
        obstacles=(Obstacle(1.0, 1.0), Obstacle(-1.5, 0.5, 0.5, 0.2)),
    ),
}


@pytest.mark.parametrize("name", SWARMS)
def test_swarm_steps_two_seconds_of_random_actions_without_warnings(name: str) -> None:
    config = SWARMS[name]
    backend = MujocoBackend(config)
    rng = np.random.default_rng(1)
    backend.reset(rng)
    n_actions = np.array([len(SPECS[t].actions) for t in config.agent_types])
    for _ in range(round(2.0 / config.control_dt)):
        report = backend.step(rng.integers(0, n_actions))
        assert report.warnings == [] and not report.diverged
    poses = backend.poses()
    assert np.all(np.abs(poses[:, :2]) < config.arena_size / 2)
    # wheeled robots stay upright: the chassis z axis still points up
    for i in np.flatnonzero(np.array(config.agent_types) != "holonomic"):
        zaxis = backend.data.xmat[
            backend.model.body(f"{mp.agent_prefix(i)}{mp.ROOT_BODY}").id
        ].reshape(3, 3)[:, 2]
        assert zaxis[2] > 0.98
    backend.close()
