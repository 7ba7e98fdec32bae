"""Unmapped obstacles of CrowdSurfer's expert data: placed on paths, never closing a passage."""

from dataclasses import replace

import numpy as np
import pytest

from crowdnav_bench.envs.crowd_nav_env import resolve_world
from crowdnav_bench.planners.crowdsurfer.data import collect
from crowdnav_bench.planners.crowdsurfer.data.obstacles import (
    SPACING,
    WALL_GAP,
    path_obstacles,
    reach,
)
from crowdnav_bench.sim.global_planner import GlobalPlanner, resample
from crowdnav_bench.world.grid import OccupancyGrid
from crowdnav_bench.world.schema import BoxObstacle, DiscObstacle


@pytest.fixture(scope="module")
def lobby():
    return resolve_world("lobby")


def test_obstacles_keep_their_distance_from_walls_and_each_other(lobby):
    obstacles = path_obstacles(lobby, np.random.default_rng(5), 8)
    assert len(obstacles) == 8
    assert {type(o) for o in obstacles} == {DiscObstacle, BoxObstacle}
    centres = np.array([o.center for o in obstacles])
    clearance = OccupancyGrid.from_world(lobby, 0.05).clearance_at(centres)
    assert np.all(clearance >= [reach(o) + WALL_GAP for o in obstacles])
    gaps = np.hypot(*(centres[:, None] - centres[None]).transpose(2, 0, 1))
    assert gaps[~np.eye(8, dtype=bool)].min() >= SPACING


def test_obstacles_sit_on_prior_map_paths_and_block_them_in_the_changed_map(lobby):
    """Each obstacle is on the prior-map path of some pair of points, and the changed map's own
    planner then has to go round it."""
    obstacles = path_obstacles(lobby, np.random.default_rng(5), 8)
    changed = replace(lobby, unmapped_obstacles=obstacles)
    prior = GlobalPlanner(changed)  # the prior map: the obstacles are not in it
    aware = GlobalPlanner(changed, include_unmapped=True)
    for o in obstacles:
        c = np.asarray(o.center)
        a, b = c - [1.5, 0.0], c + [1.5, 0.0]
        if prior.grid.clearance_at(np.array([a, b])).min() < 0.4:
            a, b = c - [0.0, 1.5], c + [0.0, 1.5]
        straight = resample(prior.plan(a, b), 0.05)
        assert np.hypot(*(straight - c).T).min() < reach(o)  # the prior plan runs through it
        around = resample(aware.plan(a, b), 0.05)
        assert np.hypot(*(around - c).T).min() > reach(o)


def test_placement_is_seeded(lobby):
    first = path_obstacles(lobby, np.random.default_rng(3), 4)
    assert path_obstacles(lobby, np.random.default_rng(3), 4) == first
    assert path_obstacles(lobby, np.random.default_rng(4), 4) != first


def test_impossible_count_is_a_clear_error(lobby):
    with pytest.raises(ValueError, match=r"could place only \d+ of 100 obstacles in 'lobby'"):
        path_obstacles(lobby, np.random.default_rng(0), 100, max_tries=100)


def test_obstacle_shards_drive_in_the_changed_map(lobby):
    cfg = collect.CollectSettings(
        shards=2, obstacle_shards=1, obstacles=3, peds=6, sparse_shards=1, sparse_obstacles=5,
        sparse_peds=2,
    )  # fmt: skip
    plain, changed = collect.make_env(cfg, 1), collect.make_env(cfg, 2)
    assert not plain.changed_map and plain.world == lobby and plain.num_pedestrians == 6
    assert changed.changed_map and len(changed.world.unmapped_obstacles) == 3
    assert changed.num_pedestrians == 6
    assert collect.make_env(cfg, 2).world == changed.world  # from the shard's seed
    sparse = collect.make_env(cfg, 3)
    assert sparse.changed_map and len(sparse.world.unmapped_obstacles) == 5
    assert sparse.num_pedestrians == 2
    assert [collect.shard_kind(cfg, i) for i in range(4)] == [
        "plain", "plain", "obstacle", "sparse_obstacle"]  # fmt: skip
