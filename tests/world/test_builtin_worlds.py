"""The six shipped worlds: closed, consistent, and with a route the benchmark can drive."""

from __future__ import annotations

import numpy as np
import pytest

from crowdnav_bench.sim.global_planner import GlobalPlanner, path_length
from crowdnav_bench.world.grid import FreeSpace, OccupancyGrid, component_of
from crowdnav_bench.world.loader import BUILTIN_WORLDS, load_world

PED_RADIUS = 0.3


@pytest.fixture(scope="module", params=BUILTIN_WORLDS)
def world(request):
    return load_world(request.param)


def _start_cell(grid, world):
    return tuple(grid.to_cell([[world.robot_start.x, world.robot_start.y]])[0])


def test_walls_are_closed(world):
    """Flood fill from the robot start on the bare (non-inflated) grid never reaches the border."""
    grid = OccupancyGrid.from_world(world, resolution=0.05)
    inside = component_of(~grid.occupied, _start_cell(grid, world))
    assert inside.any()
    assert not (inside[0].any() or inside[-1].any() or inside[:, 0].any() or inside[:, -1].any())


def test_places_are_free_and_connected(world):
    """Start, goals, waypoints and spawn rectangles all lie in the start's free component."""
    grid = OccupancyGrid.from_world(world, resolution=0.05, include_unmapped=True)
    reach = component_of(~grid.inflated(0.2), _start_cell(grid, world))
    goals = np.array([(world.robot_start.x, world.robot_start.y), *world.route])
    rc = grid.to_cell(goals)
    assert reach[rc[:, 0], rc[:, 1]].all()
    wps = np.array([(w.x, w.y) for w in world.waypoints])
    rc = grid.to_cell(wps)
    assert reach[rc[:, 0], rc[:, 1]].all()
    assert (grid.distance[rc[:, 0], rc[:, 1]] >= PED_RADIUS).all()
    for group in world.groups:
        (cx, cy), (sx, sy) = group.spawn, group.spread
        xs, ys = np.meshgrid(
            np.linspace(cx - sx / 2, cx + sx / 2, 7), np.linspace(cy - sy / 2, cy + sy / 2, 7)
        )
        rc = grid.to_cell(np.stack([xs.ravel(), ys.ravel()], axis=1))
        assert reach[rc[:, 0], rc[:, 1]].all(), group
        assert (grid.distance[rc[:, 0], rc[:, 1]] >= PED_RADIUS).all(), group


@pytest.mark.parametrize("crowd", [35, 55])
def test_spawn_rectangles_hold_the_crowd(world, crowd):
    for group, size in zip(world.groups, world.group_sizes(crowd), strict=True):
        # At least ~0.6 m^2 per person, so pedestrians of radius 0.3 m can start apart.
        assert group.spread[0] * group.spread[1] >= 0.6 * size, group


def test_route_legs_are_trial_length(world):
    assert len(world.route) == 20
    planner = GlobalPlanner(world)
    points = [(world.robot_start.x, world.robot_start.y), *world.route]
    legs = [path_length(planner.plan(a, b)) for a, b in zip(points[:-1], points[1:], strict=True)]
    assert all(8.0 <= leg <= 22.0 for leg in legs), legs


def test_route_reachable_with_unmapped_obstacles(world):
    planner = GlobalPlanner(world, include_unmapped=True)
    points = [(world.robot_start.x, world.robot_start.y), *world.route]
    for a, b in zip(points[:-1], points[1:], strict=True):
        planner.plan(a, b)


def test_free_space_samples_are_free_and_reachable(world):
    space = FreeSpace(world, clearance=0.4)
    points = space.sample(np.random.default_rng(0), 200)
    assert space.contains(points).all()
    grid = OccupancyGrid.from_world(world, resolution=0.05, include_unmapped=True)
    assert (grid.clearance_at(points) >= 0.35).all()
    reach = component_of(~grid.inflated(0.2), _start_cell(grid, world))
    rc = grid.to_cell(points)
    assert reach[rc[:, 0], rc[:, 1]].all()
    assert all(any(r.contains(*p) for r in world.free_regions) for p in points)
