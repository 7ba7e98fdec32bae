"""Unmapped obstacles dropped onto likely robot paths, for expert data the prior map hides.

The global planner only knows the prior map, so in the plain expert data a static obstacle never
sits on the global path and the prior never sees the expert leave the path to pass one. Shards
collected with these obstacles (the env's ``changed_map``) show it doing so; with the mirror
augmentation of training, every pass on one side also teaches the pass on the other.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from crowdnav_bench.sim.global_planner import GlobalPlanner, resample
from crowdnav_bench.world.grid import FreeSpace, OccupancyGrid
from crowdnav_bench.world.schema import BoxObstacle, DiscObstacle, Obstacle, World

# Sizes of the dropped obstacles: bins and pillars (discs), boxes and trolleys (boxes).
DISC_RADIUS = (0.25, 0.5)
BOX_SIDE = (0.4, 1.0)
# Room kept round each obstacle: a 0.4 m robot gets by on either side with a margin, and
# pedestrian waypoints, spawn areas and other obstacles stay clear.
WALL_GAP = 1.0
SPACING = 3.0
WAYPOINT_GAP = 1.5


Route = tuple[np.ndarray, np.ndarray]  # start and end point of the path an obstacle sits on


def path_obstacles(
    world: World, rng: np.random.Generator, count: int, max_tries: int | None = None
) -> tuple[Obstacle, ...]:
    """`count` random discs and boxes, each placed on the prior-map path between a random pair of
    free points (a few metres from both ends), never where it would close a passage; at most
    `max_tries` (default 100 per obstacle) candidate places are tried."""
    return obstacles_on_routes(world, rng, count, max_tries)[0]


def obstacles_on_routes(
    world: World, rng: np.random.Generator, count: int, max_tries: int | None = None
) -> tuple[tuple[Obstacle, ...], tuple[Route, ...]]:
    """`path_obstacles` and, for each obstacle, the route (start, end) whose prior-map path it
    was placed on: a trial driven along it has to leave the path to pass the obstacle."""
    grid = OccupancyGrid.from_world(world, 0.05)
    free, planner = FreeSpace(world, clearance=0.5), GlobalPlanner(world)
    keep_off = [(w.x, w.y) for w in world.waypoints] + [g.spawn for g in world.groups]
    keep_off.append((world.robot_start.x, world.robot_start.y))
    placed: list[Obstacle] = []
    centres: list[np.ndarray] = []
    routes: list[Route] = []
    for _ in range(100 * count if max_tries is None else max_tries):
        if len(placed) == count:
            break
        a, b = free.sample_pair(rng, 6.0, 20.0)
        points = resample(planner.plan(a, b), 0.25)
        if len(points) < 17:
            continue
        centre = points[rng.integers(8, len(points) - 8)]
        obstacle = _random_obstacle(rng, centre)
        size = reach(obstacle)
        if grid.clearance_at(centre[None])[0] < size + WALL_GAP:
            continue
        if any(np.hypot(*(centre - np.asarray(p))) < WAYPOINT_GAP + size for p in keep_off):
            continue
        if any(np.hypot(*(centre - c)) < SPACING for c in centres):
            continue
        placed.append(obstacle)
        centres.append(centre)
        routes.append((np.asarray(a, float), np.asarray(b, float)))
    if len(placed) < count:
        raise ValueError(f"could place only {len(placed)} of {count} obstacles in {world.name!r}")
    return tuple(placed), tuple(routes)


def with_path_obstacles(
    world: World, rng: np.random.Generator, count: int
) -> tuple[World, tuple[Route, ...]]:
    """`world` whose unmapped obstacles are `count` new ones from `obstacles_on_routes`, and
    their routes."""
    obstacles, routes = obstacles_on_routes(world, rng, count)
    return dataclasses.replace(world, unmapped_obstacles=obstacles), routes


def reach(obstacle: Obstacle) -> float:
    """Radius of the circle round an obstacle's centre that holds it."""
    if isinstance(obstacle, DiscObstacle):
        return obstacle.radius
    return 0.5 * float(np.hypot(*obstacle.size))


def _random_obstacle(rng: np.random.Generator, centre: np.ndarray) -> Obstacle:
    """A random disc or box at `centre`."""
    x, y = float(centre[0]), float(centre[1])
    if rng.random() < 0.5:
        return DiscObstacle((x, y), float(rng.uniform(*DISC_RADIUS)))
    w, h = (float(v) for v in rng.uniform(*BOX_SIDE, size=2))
    return BoxObstacle((x, y), (w, h), float(rng.uniform(-np.pi, np.pi)))
