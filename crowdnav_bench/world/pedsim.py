"""Import PEDSIM scenario XML files as `World`s.

A PEDSIM scenario has wall segments (``<obstacle x1 y1 x2 y2/>``), named waypoints
(``<waypoint id x y r/>``), waiting queues (``<queue id x y/>``) and agent clusters
(``<agent x y n dx dy type>`` with ``<addwaypoint id/>`` / ``<addqueue id/>`` children). Type 2
is the robot; every other type is a pedestrian group of weight ``n``.

What PEDSIM files lack is filled in with documented defaults (docs/worlds.md), each of which can be
overridden by an argument:

* extent: bounding box of every coordinate in the file, padded by `EXTENT_PAD`;
* free_regions: one rectangle, the bounding box of the wall segments (the grid's free-space
  sampler keeps only cells clear of walls and reachable from the robot start);
* route: the robot agent's own waypoints, then every other waypoint, in file order, keeping those
  clear of walls by the robot radius and reachable from the robot start (at least 2 are needed);
* robot_start: the type-2 agent's position, yaw 0;
* queues become plain waypoints of radius `default_radius` (nobody waits in them).

The file is parsed with xml.etree after refusing any DOCTYPE or ENTITY declaration, which closes
the entity-expansion and external-entity attacks that plain expat would otherwise allow.
"""

from __future__ import annotations

import math
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from crowdnav_bench.world.geometry import StaticGeometry, signed_distance, wall_quads
from crowdnav_bench.world.loader import (
    MAX_EXTENT_SIDE,
    MAX_MAGNITUDE,
    ROBOT_RADIUS,
    WorldFileError,
    parse_world,
    reachable,
)
from crowdnav_bench.world.schema import Extent, Point, Wall, World

EXTENT_PAD = 0.5
ROBOT_TYPE = 2
_SKIPPED = {"attraction"}  # PEDSIM attraction areas have no counterpart in the world schema
_DANGEROUS = re.compile(rb"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)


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
) -> World:
    """Read a PEDSIM scenario; `free_regions` rows are (xmin, xmax, ymin, ymax)."""
    path = Path(path)
    source = str(path)
    root = _parse_xml(path)
    segments, waypoints, agents = _read_elements(root, source, default_radius)
    robots = [a for a in agents if a["type"] == ROBOT_TYPE]
    peds = [a for a in agents if a["type"] != ROBOT_TYPE]
    if robot_start is None:
        if not robots:
            raise WorldFileError(source, "scenario", "no robot agent (type 2) and no robot_start")
        robot_start = (robots[0]["x"], robots[0]["y"], 0.0)
    walls = _join(segments) if join_walls else [[s[:2], s[2:]] for s in segments]
    doc: dict[str, Any] = {
        "name": name or path.stem,
        "description": f"imported from PEDSIM scenario {path.name}",
        "extent": _extent(segments, waypoints, agents, robot_start),
        "wall_thickness": wall_thickness,
        "walls": [{"points": [list(p) for p in w]} for w in walls],
        "waypoints": {k: {"at": [v[0], v[1]], "radius": v[2]} for k, v in waypoints.items()},
        "groups": [
            {
                "spawn": [a["x"], a["y"]],
                "spread": [a["dx"], a["dy"]],
                "weight": a["n"],
                "route": a["route"],
            }
            for a in peds
        ],  # fmt: skip
        "robot_start": list(robot_start),
    }
    # The default route below rasterises the extent, so bound it before parse_world would.
    for axis in ("x", "y"):
        lo, hi = doc["extent"][axis]
        if not hi - lo <= MAX_EXTENT_SIDE:  # also false for NaN from a robot_start argument
            raise WorldFileError(
                source,
                "scenario",
                f"coordinates span more than the {MAX_EXTENT_SIDE:g} m a world may have in {axis}"
                f" (bounding box padded by {EXTENT_PAD} m)",
                [lo, hi],
            )
    if free_regions is None:
        xs = [c for s in segments for c in (s[0], s[2])] or [robot_start[0]]
        ys = [c for s in segments for c in (s[1], s[3])] or [robot_start[1]]
        free_regions = [(min(xs), max(xs), min(ys), max(ys))]
    doc["free_regions"] = [{"x": [r[0], r[1]], "y": [r[2], r[3]]} for r in free_regions]
    if route is None:
        order = [w for a in robots for w in a["route"]] + list(waypoints)
        route = _default_route(doc, order, waypoints, source)
    doc["route"] = [list(p) for p in route]
    return parse_world(doc, source=f"{source} (imported)")


def _parse_xml(path: Path) -> ET.Element:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise WorldFileError(str(path), "", f"cannot read file: {exc}") from None
    if _DANGEROUS.search(raw):
        raise WorldFileError(str(path), "", "DOCTYPE/ENTITY declarations are not allowed")
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as exc:
        raise WorldFileError(str(path), "", f"not well-formed XML: {exc}") from None
    except LookupError as exc:  # the XML declaration names an encoding Python does not know
        raise WorldFileError(str(path), "", f"cannot decode XML: {exc}") from None
    if root.tag != "scenario":
        raise WorldFileError(str(path), root.tag, "root element must be <scenario>")
    return root


def _attr(el: ET.Element, where: str, key: str, source: str, default: float | None = None) -> float:
    raw = el.get(key)
    if raw is None:
        if default is not None:
            return default
        raise WorldFileError(source, f"{where}@{key}", "missing attribute")
    try:
        value = float(raw)
    except ValueError:
        raise WorldFileError(source, f"{where}@{key}", "not a number", raw) from None
    if not math.isfinite(value):
        raise WorldFileError(source, f"{where}@{key}", "must be finite", raw)
    if abs(value) > MAX_MAGNITUDE:
        raise WorldFileError(
            source, f"{where}@{key}", f"must be at most {MAX_MAGNITUDE:g} in magnitude", raw
        )
    return value


def _read_elements(
    root: ET.Element, source: str, default_radius: float
) -> tuple[list[tuple[float, float, float, float]], dict[str, tuple[float, float, float]], list]:
    segments: list[tuple[float, float, float, float]] = []
    waypoints: dict[str, tuple[float, float, float]] = {}
    agents: list[dict[str, Any]] = []
    counts: dict[str, int] = {}
    for el in root:
        if not isinstance(el.tag, str):
            continue  # comments and processing instructions
        counts[el.tag] = counts.get(el.tag, 0) + 1
        where = f"{el.tag}[{counts[el.tag] - 1}]"
        if el.tag == "obstacle":
            seg = tuple(_attr(el, where, k, source) for k in ("x1", "y1", "x2", "y2"))
            if math.dist(seg[:2], seg[2:]) < 1e-6:
                raise WorldFileError(source, where, "zero-length obstacle segment", el.attrib)
            segments.append(seg)  # type: ignore[arg-type]
        elif el.tag in ("waypoint", "queue"):
            wid = el.get("id")
            if not wid:
                raise WorldFileError(source, f"{where}@id", "missing or empty id")
            if wid in waypoints:
                raise WorldFileError(source, f"{where}@id", "duplicate waypoint id", wid)
            radius = _attr(el, where, "r", source, default_radius)
            if radius <= 0:
                raise WorldFileError(source, f"{where}@r", "must be > 0", el.get("r"))
            waypoints[wid] = (_attr(el, where, "x", source), _attr(el, where, "y", source), radius)
        elif el.tag == "agent":
            agents.append(_agent(el, where, source))
        elif el.tag not in _SKIPPED:
            raise WorldFileError(source, where, "unknown element", el.tag)
    for i, agent in enumerate(agents):
        for j, wid in enumerate(agent["route"]):
            if wid not in waypoints:
                raise WorldFileError(
                    source, f"agent[{i}]/waypoint[{j}]@id", "unknown waypoint or queue id", wid
                )
    return segments, waypoints, agents


def _agent(el: ET.Element, where: str, source: str) -> dict[str, Any]:
    agent = {k: _attr(el, where, k, source, 0.0 if k in ("dx", "dy") else None)
             for k in ("x", "y", "n", "dx", "dy")}  # fmt: skip
    agent["type"] = int(_attr(el, where, "type", source, 0.0))
    if agent["type"] != ROBOT_TYPE and agent["n"] <= 0:
        raise WorldFileError(source, f"{where}@n", "a pedestrian cluster needs n > 0", el.get("n"))
    for key in ("dx", "dy"):
        if agent[key] < 0:
            raise WorldFileError(source, f"{where}@{key}", "must be >= 0", el.get(key))
    agent["route"] = []
    for child in el:
        if child.tag in ("addwaypoint", "addqueue"):
            if not child.get("id"):
                raise WorldFileError(source, f"{where}/{child.tag}@id", "missing or empty id")
            agent["route"].append(child.get("id"))
    if agent["type"] != ROBOT_TYPE and not agent["route"]:
        raise WorldFileError(source, where, "a pedestrian cluster needs at least one waypoint")
    return agent


def _join(segments: list[tuple[float, float, float, float]]) -> list[list[Point]]:
    """Chain consecutive segments that share an end point into one polyline."""
    walls: list[list[Point]] = []
    for x1, y1, x2, y2 in segments:
        if walls and math.dist(walls[-1][-1], (x1, y1)) < 1e-9:
            walls[-1].append((x2, y2))
        else:
            walls.append([(x1, y1), (x2, y2)])
    return walls


def _extent(segments: list, waypoints: dict, agents: list, start: tuple) -> dict:
    xs = [start[0]] + [v[0] for v in waypoints.values()] + [a["x"] for a in agents]
    ys = [start[1]] + [v[1] for v in waypoints.values()] + [a["y"] for a in agents]
    for s in segments:
        xs += [s[0], s[2]]
        ys += [s[1], s[3]]
    return {
        "x": [min(xs) - EXTENT_PAD, max(xs) + EXTENT_PAD],
        "y": [min(ys) - EXTENT_PAD, max(ys) + EXTENT_PAD],
    }


def _default_route(doc: dict, order: list[str], waypoints: dict, source: str) -> list[Point]:
    """Waypoint positions, in `order`, that a robot could stand on; duplicates dropped."""
    quads = [
        q
        for w in doc["walls"]
        for q in wall_quads(Wall(tuple(tuple(p) for p in w["points"]), doc["wall_thickness"]))
    ]
    geometry = StaticGeometry(np.array(quads).reshape(-1, 4, 2), np.zeros((0, 3)))
    names = list(dict.fromkeys(order))
    points = np.array([waypoints[n][:2] for n in names], dtype=float).reshape(-1, 2)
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
    route = [tuple(p) for p, ok in zip(points.tolist(), keep, strict=True) if ok]
    if len(route) < 2:
        raise WorldFileError(
            source,
            "route",
            "fewer than 2 waypoints are clear of walls and reachable from the robot start;"
            " pass route=[...]",
        )
    return route  # type: ignore[return-value]
