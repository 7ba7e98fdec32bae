"""Each built-in world hosts the paper's crowds: clean spawns, nobody in a wall or off the map."""

import numpy as np
import pytest
from scipy import ndimage

from crowdnav_bench.sim.simulator import Simulator
from crowdnav_bench.world.geometry import signed_distance
from crowdnav_bench.world.grid import OccupancyGrid
from crowdnav_bench.world.loader import BUILTIN_WORLDS, load_world


def inside_map(world, points: np.ndarray) -> np.ndarray:
    """Whether points lie in the walled-in free space that holds the robot start."""
    grid = OccupancyGrid.from_world(world, resolution=0.1)
    labels, _ = ndimage.label(~grid.occupied)
    start = grid.to_cell([[world.robot_start.x, world.robot_start.y]])[0]
    cells = grid.to_cell(points)
    return labels[cells[:, 0], cells[:, 1]] == labels[start[0], start[1]]


@pytest.mark.parametrize("name", BUILTIN_WORLDS)
def test_55_pedestrians_spawn_apart_and_stay_in_the_map_for_2000_steps(name):
    world = load_world(name)
    sim = Simulator(world, num_pedestrians=55)
    sim.reset(np.random.default_rng(0))
    r = sim.cfg.crowd.radius
    pos = sim.ped_pos
    assert len(pos) == 55
    gaps = np.linalg.norm(pos[:, None] - pos[None], axis=-1) + np.eye(55) * 1e9
    assert gaps.min() >= 2 * r  # no overlap at spawn
    assert inside_map(world, pos).all()
    for step in range(2000):
        sim.step((0.0, 0.0))
        if step % 100 == 99:
            # centre outside every wall, disc at most 2 cm into one (pymunk's contact slop)
            assert (signed_distance(sim.geometry, sim.ped_pos) > r - 0.02).all(), step
            assert inside_map(world, sim.ped_pos).all(), step
    moved = np.linalg.norm(sim.ped_pos - pos, axis=1)
    assert np.median(moved) > 1.0  # the crowd walks rather than freezing
    assert np.isfinite(sim.ped_pos).all()
