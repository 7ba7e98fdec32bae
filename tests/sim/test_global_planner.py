"""Global planner on small constructed worlds, with each of its searches; A* against Dijkstra."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from crowdnav_bench.sim.global_planner import (
    SEARCHES,
    GlobalPlanner,
    NoPathError,
    path_length,
    resample,
    straight_line,
)
from crowdnav_bench.sim.grid_search import cheapest_path
from crowdnav_bench.world.geometry import signed_distance, static_geometry
from crowdnav_bench.world.loader import load_world, parse_world

ROOT = Path(__file__).resolve().parents[2]  # the repository root: subprocesses start there
each_search = pytest.mark.parametrize("search", SEARCHES)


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


@each_search
def test_path_goes_through_the_doorway_and_clears_walls(search):
    # A wall across the room at x = 5 with a doorway at y in [4, 6] (minus the thickness).
    world = _room([{"points": [[5, 0], [5, 4.2]]}])
    path = GlobalPlanner(world, search=search).plan((1, 3), (9, 3))
    assert np.allclose(path[0], (1, 3)) and np.allclose(path[-1], (9, 3))
    dense = resample(path, 0.02)
    clearance = signed_distance(static_geometry(world), dense)
    assert clearance.min() >= 0.2 - 0.06  # robot radius, less about half a grid cell
    # It must detour via the doorway: longer than straight, through y > 4.3 at x = 5.
    assert path_length(path) > 8.5
    near = dense[np.abs(dense[:, 0] - 5) < 0.05]
    assert (near[:, 1] > 4.3).all()
    assert len(path) < 15  # simplified, not a staircase of cells


@each_search
def test_path_keeps_extra_clearance_when_there_is_room(search):
    world = _room([{"points": [[5, 1.5], [5, 4.5]]}])
    dense = resample(GlobalPlanner(world, search=search).plan((1, 3), (9, 3)), 0.05)
    assert signed_distance(static_geometry(world), dense).min() > 0.4


@each_search
def test_unreachable_goal_raises(search):
    world = _room([{"points": [[5, 0], [5, 6]]}])
    planner = GlobalPlanner(world, search=search)
    with pytest.raises(NoPathError, match="not reachable"):
        planner.plan((1, 3), (9, 3))
    with pytest.raises(NoPathError, match="inside a wall"):
        GlobalPlanner(world, snap_distance=0.2, search=search).plan((1, 3), (5, 3))
    with pytest.raises(NoPathError, match="outside the extent"):
        planner.plan((1, 3), (12, 3))


@each_search
def test_unmapped_obstacles_only_when_asked(search):
    world = _room([], unmapped=[{"box": {"center": [5, 3], "size": [1, 5.6]}}])
    assert path_length(GlobalPlanner(world, search=search).plan((1, 3), (9, 3))) < 8.2
    with pytest.raises(NoPathError):
        GlobalPlanner(world, include_unmapped=True, search=search).plan((1, 3), (9, 3))


@each_search
def test_start_just_inside_the_inflation_is_snapped(search):
    world = _room([])
    path = GlobalPlanner(world, search=search).plan((0.25, 3), (9, 3))  # 0.15 m from the wall face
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


def _grid_cost(cost: np.ndarray, cells: np.ndarray) -> float:
    """MCP_Geometric's cost of a cell path: mean of the two cells' costs times the move length."""
    a, b = cost[cells[:-1, 0], cells[:-1, 1]], cost[cells[1:, 0], cells[1:, 1]]
    return float((0.5 * (a + b) * np.hypot(*np.diff(cells, axis=0).T)).sum())


@pytest.mark.parametrize("name", ["lobby", "freiburg"])
def test_astar_finds_paths_as_cheap_as_dijkstra(name):
    from skimage.graph import MCP_Geometric

    planner = GlobalPlanner(load_world(name))
    free = np.argwhere(planner.free)
    rng = np.random.default_rng(3)
    checked = 0
    while checked < 25:
        s, g = (tuple(int(v) for v in free[i]) for i in rng.integers(len(free), size=2))
        if planner.labels[s] != planner.labels[g]:
            continue
        mcp = MCP_Geometric(planner.cost)
        cumulative, _ = mcp.find_costs([s], [g], find_all_ends=False)
        cells = cheapest_path(planner.cost, s, g, min_cost=1.0)
        assert tuple(cells[0]) == s and tuple(cells[-1]) == g
        steps = np.abs(np.diff(cells, axis=0))
        assert steps.max() <= 1 and (steps.sum(axis=1) > 0).all()  # 8-connected moves
        assert np.isfinite(planner.cost[cells[:, 0], cells[:, 1]]).all()
        assert _grid_cost(planner.cost, cells) == pytest.approx(cumulative[g], rel=1e-12)
        checked += 1


def test_astar_without_a_path_and_bad_input():
    cost = np.ones((5, 5))
    cost[:, 2] = np.inf  # a wall across the grid
    assert cheapest_path(cost, (0, 0), (0, 4), min_cost=1.0).shape == (0, 2)
    assert cheapest_path(cost, (0, 0), (0, 2), min_cost=1.0).shape == (0, 2)  # goal in the wall
    assert cheapest_path(cost, (0, 0), (0, 0), min_cost=1.0).tolist() == [[0, 0]]
    with pytest.raises(ValueError, match="min_cost"):
        cheapest_path(cost, (0, 0), (4, 0), min_cost=0.0)
    with pytest.raises(ValueError, match="search must be one of"):
        GlobalPlanner(_room([]), search="bfs")


def test_env_resets_with_astar_plan_the_same_legs_as_cheaply():
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv

    envs = {s: CrowdNavEnv("cumberland", num_pedestrians=5, global_search=s) for s in SEARCHES}
    for seed in range(6):
        paths = {}
        for search, env in envs.items():
            env.reset(seed=seed)
            paths[search] = env.global_path
        a, b = paths["dijkstra"], paths["astar"]
        assert np.array_equal(a[[0, -1]], b[[0, -1]])  # the same start and goal were drawn
        # Equally cheap grid paths; their simplified polylines differ by a cell or so.
        assert path_length(b) == pytest.approx(path_length(a), rel=0.02, abs=0.1)


_PATHS_SCRIPT = """
import hashlib, sys
import numpy as np
from crowdnav_bench.sim.global_planner import GlobalPlanner
from crowdnav_bench.world.loader import load_world
planner = GlobalPlanner(load_world("autolab"), search="astar")
rng = np.random.default_rng(11)
free = np.argwhere(planner.free)
h = hashlib.sha256()
for _ in range(12):
    a, b = planner.grid.to_world(free[rng.integers(len(free), size=2)])
    try:
        h.update(planner.plan(a, b).tobytes())
    except Exception as exc:
        h.update(type(exc).__name__.encode())
print(h.hexdigest())
"""


def test_astar_paths_are_the_same_with_numba_compiling_for_a_generic_cpu(tmp_path):
    import os
    import subprocess
    import sys

    def digest(extra: dict) -> str:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "-".join(extra) or "host"), **extra)
        out = subprocess.run([sys.executable, "-c", _PATHS_SCRIPT], env=env, cwd=ROOT,
                             capture_output=True, text=True)  # fmt: skip
        assert out.returncode == 0, out.stderr
        return out.stdout.strip()

    assert digest({}) == digest({"NUMBA_CPU_NAME": "generic"})
