"""The batched world (lidar of near pairs only, contacts of the overlapping swarms only) equals the single swarm's."""

import numpy as np
import pytest

from nlswarm_mj.sim.backends.kinematic_world import KinematicWorld, _directions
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


def test_a_large_swarm_casts_only_near_rays_with_the_dense_casts_ranges():
    """Beyond DENSE_CAST_MAX robots one swarm casts the near pairs' rays only: the same ranges to the bit."""
    from nlswarm_mj.sim.backends.kinematic_world import DENSE_CAST_MAX

    n = 3 * DENSE_CAST_MAX
    world = KinematicWorld(WorldConfig(agent_types=("holonomic",) * n, arena_size=8.0, obstacles=(Obstacle(1.0, 1.0),)))
    rng = np.random.default_rng(5)
    pos = rng.uniform(-3.8, 3.8, size=(n, 2))
    pos[1] = pos[0] + [0.399999, 0.0]  # just touching
    pos[3] = pos[2]  # coincident centres
    theta = rng.uniform(-np.pi, np.pi, size=n)
    theta[:5] = 0.0
    ranges = world.cast_rays(pos, theta)
    walls_only = KinematicWorld(WorldConfig(agent_types=("holonomic",), arena_size=8.0, obstacles=(Obstacle(1.0, 1.0),)))
    dense = np.minimum(np.stack([walls_only.cast_rays(pos[i:i + 1], theta[i:i + 1])[0] for i in range(n)]),
                       world._disc_ranges_dense(pos, *_directions(theta, world.ray_angles)))
    assert (ranges < world.config.lidar_range).mean() > 0.3
    np.testing.assert_array_equal(ranges, dense)
