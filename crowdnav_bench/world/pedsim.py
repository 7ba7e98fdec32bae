"""Import PEDSIM scenario XML files (pedsim_ros' format) as `World`s.

`pedsim_xml` reads the elements; this module maps them onto the world schema (docs/worlds.md,
"Importing PEDSIM scenarios", has the table):

* ``<obstacle>`` segments become walls (chained into polylines), ``<rectangle>`` / ``<circle>``
  mapped box / disc obstacles;
* ``<waypoint>`` becomes a waypoint; ``b="2"`` (sink) makes it a sink, ``b="1"`` (source) is
  only drawn by pedsim_ros and stays a plain waypoint;
* ``<queue>`` becomes a queueing waypoint of radius `default_radius` serving one person per
  `queue_wait` seconds;
* ``<agent>`` clusters become groups of weight ``n`` (type 2 is the robot); a cluster without
  waypoints, or of a type in `standing_types`, stands; ``<source>`` clusters become source
  groups (members re-enter at the source after their route or at a sink);
* ``<attraction>`` becomes an attraction where passers-by pause `attraction_dwell` seconds, a
  share ``min(1, strength * share_per_strength)`` of them.

What PEDSIM files lack is filled in with documented defaults, each overridable by an argument:

* extent: bounding box of every coordinate in the file, padded by `EXTENT_PAD`;
* free_regions: one rectangle, the bounding box of the wall segments (the grid's free-space
  sampler keeps only cells clear of walls and reachable from the robot start);
* route: the robot agent's own waypoints, then every other waypoint, in file order, keeping those
  clear of walls and obstacles by the robot radius, reachable from the robot start and at least
  `MIN_LEG` from the goal before (at least 2 are needed);
* robot_start: the type-2 agent's position, yaw 0; in a scenario without one (the robot comes
  from Gazebo), the first ``<waypoint>`` in file order that stands `START_CLEARANCE` clear of
  walls and obstacles and from which the route has its 2 goals, yaw 0.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from crowdnav_bench.world.errors import MAX_EXTENT_SIDE, WorldFileError
from crowdnav_bench.world.geometry import (
    StaticGeometry,
    obstacle_geometry,
    signed_distance,
    wall_quads,
)
from crowdnav_bench.world.parse import parse_world
from crowdnav_bench.world.pedsim_xml import Scenario, read_scenario
from crowdnav_bench.world.reach import ROBOT_RADIUS, reachable
from crowdnav_bench.world.schema import BoxObstacle, DiscObstacle, Extent, Point, Wall, World

EXTENT_PAD = 0.5
MIN_LEG = 1.0  # m: a default route goal this close to the previous one (or the start) is dropped
ROBOT_TYPE = 2
QUEUE_WAIT = 1.0  # s per person served: the mean of pedsim_ros' Gamma(2, 0.5 s) service time
ATTRACTION_DWELL = 30.0  # s: pedsim_ros ends shopping at 0.03 per second, a mean of ~33 s
SHARE_PER_STRENGTH = 0.1  # share of passers-by who pause, per unit of attraction strength
# m from a default start (no robot agent in the file) to the nearest wall or obstacle: the
# clearance of the starts and goals the env draws itself (FreeSpace, clearance 0.5)
START_CLEARANCE = 0.5


def import_pedsim(
    path: str | os.PathLike[str],
    *,
    name: str | None = None,
    route: list[Point] | None = None,
    free_regions: list[tuple[float, float, float, float]] | None = None,
    robot_start: tuple[float, float, float] | None = None,
    wall_thickness: float = 0.2,
    default_radius: float = 1.0,
    join_walls: bool = True,
    scale: float | None = None,
    queue_wait: float = QUEUE_WAIT,
    attraction_dwell: float = ATTRACTION_DWELL,
    share_per_strength: float = SHARE_PER_STRENGTH,
    standing_types: tuple[int, ...] = (),
) -> World:
    """Read a PEDSIM scenario; `free_regions` rows are (xmin, xmax, ymin, ymax).

    `scale` multiplies every length in the file (default: the root's ``scale`` attribute, else
    1); `default_radius`, `route`, `free_regions` and `robot_start` are in metres already.
    """
    path = Path(path)
    source = str(path)
    for key, value in (("queue_wait", queue_wait), ("attraction_dwell", attraction_dwell),
                       ("share_per_strength", share_per_strength)):  # fmt: skip
        if not (isinstance(value, int | float) and 0 <= value < float("inf")):
            raise WorldFileError(source, key, "must be a finite number >= 0", value)
    sc = read_scenario(path, scale, default_radius)
    robots = [a for a in sc.agents if a["type"] == ROBOT_TYPE]
    peds = [a for a in sc.agents if a["type"] != ROBOT_TYPE]
    starts = None  # waypoints the default start may be, when neither file nor caller gives one
    if robot_start is None and robots:
        robot_start = (robots[0]["x"], robots[0]["y"], 0.0)
    elif robot_start is None:
        starts = [k for k, w in sc.waypoints.items() if not w["queue"]]
        if not starts:
            raise WorldFileError(
                source,
                "scenario",
                "no robot agent (type 2), no robot_start and no <waypoint> to start from",
            )
        # Provisional: the extent and free regions below hold every waypoint whichever it is.
        first = sc.waypoints[starts[0]]
        robot_start = (first["x"], first["y"], 0.0)
    segs = sc.segments
    walls = _join(segs) if join_walls else [[s[:2], s[2:]] for s in segs]
    doc: dict[str, Any] = {
        "name": name or path.stem,
        "description": f"imported from PEDSIM scenario {path.name}"
        + (f" (scale {sc.scale:g})" if sc.scale != 1 else ""),
        "extent": _extent(sc, robot_start),
        "wall_thickness": wall_thickness,
        "walls": [{"points": [list(p) for p in w]} for w in walls],
        "obstacles": [
            {"box": {"center": [b[0], b[1]], "size": [b[2], b[3]], "yaw": b[4]}} for b in sc.boxes
        ] + [{"disc": {"center": [d[0], d[1]], "radius": d[2]}} for d in sc.discs],
        "waypoints": {k: _waypoint(v, queue_wait) for k, v in sc.waypoints.items()},
        "groups": [_group(a, standing_types) for a in peds],
        "attractions": [_attraction(a, attraction_dwell, share_per_strength)
                        for a in sc.attractions],
        "robot_start": list(robot_start),
    }  # fmt: skip
    # The default route below rasterises the extent, so bound it before parse_world would.
    for axis in ("x", "y"):
        lo, hi = doc["extent"][axis]
        if not hi - lo <= MAX_EXTENT_SIDE:  # also false for NaN from a robot_start argument
            raise WorldFileError(
                source,
                "scenario",
                f"coordinates span more than the {MAX_EXTENT_SIDE:g} m a world may have in {axis}"
                f" (bounding box padded by {EXTENT_PAD} m); pass scale= for files in other units",
                [lo, hi],
            )
    if free_regions is None:
        free_regions = [_bounds(sc, robot_start, shapes_only=True)]
    doc["free_regions"] = [{"x": [r[0], r[1]], "y": [r[2], r[3]]} for r in free_regions]
    order = [w for a in robots for w in a["route"]] + list(sc.waypoints)
    if starts is not None:
        doc["robot_start"], route = _default_start(doc, sc, starts, order, route, source)
    elif route is None:
        route = _default_route(doc, sc, order, source)
    doc["route"] = [list(p) for p in route]
    return parse_world(doc, source=f"{source} (imported)")


def _waypoint(w: dict[str, Any], queue_wait: float) -> dict[str, Any]:
    entry: dict[str, Any] = {"at": [w["x"], w["y"]], "radius": w["r"]}
    if w["b"] == "sink":
        entry["sink"] = True
    if w["queue"]:
        entry |= {"queue": True, "wait": queue_wait}
    return entry


def _group(agent: dict[str, Any], standing_types: tuple[int, ...]) -> dict[str, Any]:
    route = [] if agent["type"] in standing_types else list(agent["route"])
    entry = {
        "spawn": [agent["x"], agent["y"]],
        "spread": [agent["dx"], agent["dy"]],
        "weight": agent["n"],
        "route": route,
    }
    if agent["source"] and route:  # a source of standing people is a standing group
        entry["source"] = True
    return entry


def _attraction(a: dict[str, Any], dwell: float, per_strength: float) -> dict[str, Any]:
    return {
        "name": a["id"],
        "center": [a["x"], a["y"]],
        "size": [a["width"], a["height"]],
        "dwell": dwell,
        "share": min(1.0, a["strength"] * per_strength),
    }


def _join(segments: list[tuple[float, float, float, float]]) -> list[list[Point]]:
    """Chain consecutive segments that share an end point into one polyline."""
    walls: list[list[Point]] = []
    for x1, y1, x2, y2 in segments:
        if walls and math.dist(walls[-1][-1], (x1, y1)) < 1e-9:
            walls[-1].append((x2, y2))
        else:
            walls.append([(x1, y1), (x2, y2)])
    return walls


def _bounds(sc: Scenario, start: tuple, shapes_only: bool = False) -> tuple[float, ...]:
    """(xmin, xmax, ymin, ymax) of the walls and obstacles (`shapes_only`) or of everything."""
    xs = [c for s in sc.segments for c in (s[0], s[2])]
    ys = [c for s in sc.segments for c in (s[1], s[3])]
    for cx, cy, w, h, _ in sc.boxes:  # the box's circumscribed square, whatever its yaw
        half = float(np.hypot(w, h)) / 2
        xs += [cx - half, cx + half]
        ys += [cy - half, cy + half]
    for cx, cy, r in sc.discs:
        xs += [cx - r, cx + r]
        ys += [cy - r, cy + r]
    if not shapes_only or not xs:
        xs += [start[0]] + [v["x"] for v in sc.waypoints.values()] + [a["x"] for a in sc.agents]
        ys += [start[1]] + [v["y"] for v in sc.waypoints.values()] + [a["y"] for a in sc.agents]
    if not shapes_only:
        for a in sc.attractions:
            xs += [a["x"] - a["width"] / 2, a["x"] + a["width"] / 2]
            ys += [a["y"] - a["height"] / 2, a["y"] + a["height"] / 2]
    return min(xs), max(xs), min(ys), max(ys)


def _extent(sc: Scenario, start: tuple) -> dict:
    xmin, xmax, ymin, ymax = _bounds(sc, start)
    return {
        "x": [xmin - EXTENT_PAD, xmax + EXTENT_PAD],
        "y": [ymin - EXTENT_PAD, ymax + EXTENT_PAD],
    }


def _geometry(doc: dict, sc: Scenario) -> StaticGeometry:
    """The walls and mapped obstacles of the world being built."""
    quads = [
        q
        for w in doc["walls"]
        for q in wall_quads(Wall(tuple(tuple(p) for p in w["points"]), doc["wall_thickness"]))
    ]
    shapes = [BoxObstacle((b[0], b[1]), (b[2], b[3]), b[4]) for b in sc.boxes]
    shapes += [DiscObstacle((d[0], d[1]), d[2]) for d in sc.discs]
    return obstacle_geometry(shapes, quads)


def _default_start(
    doc: dict, sc: Scenario, names: list[str], order: list[str], route, source: str
) -> tuple[list[float], list[Point]]:
    """The start of a scenario without a robot: the first waypoint of `names` (file order)
    `START_CLEARANCE` clear of walls and obstacles from which the route works (the given one
    reachable, or a default one of at least 2 goals); returns it with the route."""
    geometry = _geometry(doc, sc)
    points = np.array([[sc.waypoints[n]["x"], sc.waypoints[n]["y"]] for n in names], dtype=float)
    clear = signed_distance(geometry, points.reshape(-1, 2)) >= START_CLEARANCE
    (xmin, xmax), (ymin, ymax) = doc["extent"]["x"], doc["extent"]["y"]
    extent = Extent(xmin, xmax, ymin, ymax)
    for p, ok in zip(points.tolist(), clear, strict=True):
        if not ok:
            continue
        doc["robot_start"] = [p[0], p[1], 0.0]
        if route is not None:
            goals = np.asarray(route, dtype=float).reshape(-1, 2)
            if reachable(geometry, extent, (p[0], p[1]), goals).all():
                return doc["robot_start"], route
            continue
        try:
            return doc["robot_start"], _default_route(doc, sc, order, source, geometry)
        except WorldFileError:
            continue  # e.g. a waypoint in a room of its own: try the next one
    raise WorldFileError(
        source,
        "scenario",
        f"no robot agent (type 2) and no robot_start, and no <waypoint> is {START_CLEARANCE:g} m "
        "clear of walls and obstacles with the route reachable from it; pass robot_start=",
    )


def _default_route(
    doc: dict, sc: Scenario, order: list[str], source: str, geometry: StaticGeometry | None = None
) -> list[Point]:
    """Waypoint positions, in `order`, that a robot could stand on; duplicates dropped."""
    if geometry is None:
        geometry = _geometry(doc, sc)
    names = list(dict.fromkeys(order))
    points = np.array([[sc.waypoints[n]["x"], sc.waypoints[n]["y"]] for n in names], dtype=float)
    points = points.reshape(-1, 2)
    clear = signed_distance(geometry, points) >= ROBOT_RADIUS + 1e-3
    (xmin, xmax), (ymin, ymax) = doc["extent"]["x"], doc["extent"]["y"]
    inside = (
        (points[:, 0] >= xmin)
        & (points[:, 0] <= xmax)
        & (points[:, 1] >= ymin)
        & (points[:, 1] <= ymax)
    )
    extent = Extent(xmin, xmax, ymin, ymax)
    # Waypoints outside the building or in a walled-off room would fail the env's planner.
    reach = reachable(geometry, extent, tuple(doc["robot_start"][:2]), points)
    keep = clear & inside & reach
    route: list[Point] = []
    last = tuple(doc["robot_start"][:2])
    for p, ok in zip(points.tolist(), keep, strict=True):
        if ok and math.dist(p, last) >= MIN_LEG:  # e.g. a "robot_start" waypoint: no leg at all
            route.append((p[0], p[1]))
            last = p
    if len(route) < 2:
        raise WorldFileError(
            source,
            "route",
            "fewer than 2 waypoints are clear of walls and reachable from the robot start;"
            " pass route=[...]",
        )
    return route
