"""Global planner on small constructed worlds."""

from __future__ import annotations

import time

import numpy as np
import pytest

from crowdnav_bench.sim.global_planner import (
    GlobalPlanner,
    NoPathError,
    path_length,
    resample,
    straight_line,
)
from crowdnav_bench.world.geometry import signed_distance, static_geometry
from crowdnav_bench.world.loader import load_world, parse_world


def _room(inner_walls: list, unmapped: list | None = None) -> object:
    walls = [{"points": [[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]]}, *inner_walls]
    return parse_world(
        {
            "name": "room",
            "extent": {"x": [0, 10], "y": [0, 6]},
            "walls": walls,
            "unmapped_obstacles": unmapped or [],
            "robot_start": [1, 3],
            # On the start's side of every inner wall: the loader refuses walled-off goals,
            # and these tests ask the planner about the far side themselves.
            "route": [[2, 1], [1, 5]],
        }
    )


def test_path_goes_through_the_doorway_and_clears_walls():
    # A wall across the room at x = 5 with a doorway at y in [4, 6] (minus the thickness).
    world = _room([{"points": [[5, 0], [5, 4.2]]}])
    path = GlobalPlanner(world).plan((1, 3), (9, 3))
    assert np.allclose(path[0], (1, 3)) and np.allclose(path[-1], (9, 3))
    dense = resample(path, 0.02)
    clearance = signed_distance(static_geometry(world), dense)
    assert clearance.min() >= 0.2 - 0.06  # robot radius, less about half a grid cell
    # It must detour via the doorway: longer than straight, through y > 4.3 at x = 5.
    assert path_length(path) > 8.5
    near = dense[np.abs(dense[:, 0] - 5) < 0.05]
    assert (near[:, 1] > 4.3).all()
    assert len(path) < 15  # simplified, not a staircase of cells


def test_path_keeps_extra_clearance_when_there_is_room():
    world = _room([{"points": [[5, 1.5], [5, 4.5]]}])
    dense = resample(GlobalPlanner(world).plan((1, 3), (9, 3)), 0.05)
    assert signed_distance(static_geometry(world), dense).min() > 0.4


def test_unreachable_goal_raises():
    world = _room([{"points": [[5, 0], [5, 6]]}])
    planner = GlobalPlanner(world)
    with pytest.raises(NoPathError, match="not reachable"):
        planner.plan((1, 3), (9, 3))
    with pytest.raises(NoPathError, match="inside a wall"):
        GlobalPlanner(world, snap_distance=0.2).plan((1, 3), (5, 3))
    with pytest.raises(NoPathError, match="outside the extent"):
        planner.plan((1, 3), (12, 3))


def test_unmapped_obstacles_only_when_asked():
    world = _room([], unmapped=[{"box": {"center": [5, 3], "size": [1, 5.6]}}])
    assert path_length(GlobalPlanner(world).plan((1, 3), (9, 3))) < 8.2
    with pytest.raises(NoPathError):
        GlobalPlanner(world, include_unmapped=True).plan((1, 3), (9, 3))


def test_start_just_inside_the_inflation_is_snapped():
    world = _room([])
    path = GlobalPlanner(world).plan((0.25, 3), (9, 3))  # 0.15 m from the wall face
    assert np.allclose(path[0], (0.25, 3))


def test_straight_line_and_length():
    line = straight_line(np.array([0.0, 0.0]), (3.0, 4.0))
    assert line.shape == (2, 2) and path_length(line) == pytest.approx(5.0)
    assert path_length(np.zeros((1, 2))) == 0.0
    pts = resample(line, 1.0)
    assert len(pts) == 6 and np.allclose(pts[-1], (3, 4))


def test_plan_is_fast_on_a_30m_world():
    planner = GlobalPlanner(load_world("lobby"))
    planner.plan((1, 1), (28, 10))
    t0 = time.perf_counter()
    for _ in range(5):
        planner.plan((1, 1), (28, 10))
    # Generous bound for a shared CI core; a benchmark, not this test, measures the real figure.
    assert (time.perf_counter() - t0) / 5 < 0.5
