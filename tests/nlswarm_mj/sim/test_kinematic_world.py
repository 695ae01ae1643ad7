"""The batched world (lidar of near pairs only, contacts of the overlapping swarms only) equals the single swarm's."""

import numpy as np
import pytest

from nlswarm_mj.sim.backends.kinematic_world import KinematicWorld
from nlswarm_mj.sim.world import Obstacle, WorldConfig


@pytest.mark.parametrize("rays", [4, 8, 13])
def test_batched_lidar_and_contacts_equal_each_swarm_alone(rays):
    # 12 robots in 3 m: discs overlap, touch, sit inside each other and inside a box
    world = KinematicWorld(
        WorldConfig(agent_types=("tank",) * 12, arena_size=3.0, lidar_rays=rays,
                    obstacles=(Obstacle(0.5, 0.5), Obstacle(-0.6, 0.2, 0.4, 0.1)))
    )
    rng = np.random.default_rng(rays)
    pos = rng.uniform(-1.3, 1.3, size=(40, 12, 2))
    pos[0, 1] = pos[0, 0]  # coincident centres
    pos[1, 2] = pos[1, 3] + [0.399999, 0.0]  # just touching
    theta = rng.uniform(-np.pi, np.pi, size=(40, 12))
    theta[2, :] = 0.0  # rays parallel to the walls
    batched = world.cast_rays(pos, theta)
    moved, pushed = world.resolve(pos)
    assert (batched < world.config.lidar_range).mean() > 0.3 and pushed.any()
    for k in range(len(pos)):
        np.testing.assert_array_equal(batched[k], world.cast_rays(pos[k], theta[k]))
        alone, hit = world.resolve(pos[k])
        np.testing.assert_array_equal(moved[k], alone)
        np.testing.assert_array_equal(pushed[k], hit)
    # turning some robots between casts refreshes the cached ray directions of those only
    theta[:, ::3] += 0.3
    again = world.cast_rays(pos, theta)
    for k in range(len(pos)):
        np.testing.assert_array_equal(again[k], world.cast_rays(pos[k], theta[k]))
