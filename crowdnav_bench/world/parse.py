"""Parse the project's YAML world files (docs/worlds.md) into validated `World`s.

`read_yaml` reads a file with a safe YAML loader (no object construction: a ``!!python/...``
tag is an error) that also rejects duplicate keys, which plain ``yaml.safe_load`` would silently
merge; `parse_world` validates a decoded document. Every problem raises one `WorldFileError`
naming the source, the field path (``walls[3].points[1]``) and the bad value, so a hand-edited
world fails on the line that is wrong instead of deep in the simulator.

Beyond the types, the parser enforces the limits of `errors` (file size, magnitudes, extents),
keeps group spawn points outside every wall and obstacle, and checks that every route goal is
reachable from the robot start. `loader.load_world` is the front door (built-in names, YAML and
PEDSIM files); the PEDSIM importer builds a document and validates it here too.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from crowdnav_bench.world.errors import (
    MAX_EXTENT_SIDE,
    MAX_FILE_BYTES,
    MAX_MAGNITUDE,
    WorldFileError,
)
from crowdnav_bench.world.geometry import signed_distance, static_geometry
from crowdnav_bench.world.reach import ROBOT_RADIUS, reachable
from crowdnav_bench.world.schema import (
    Attraction,
    BoxObstacle,
    DiscObstacle,
    Extent,
    Interaction,
    Obstacle,
    PedestrianGroup,
    Point,
    Pose,
    Region,
    Wall,
    Waypoint,
    World,
)

DEFAULT_WALL_THICKNESS = 0.2
MAX_GROUP_SPEED = 3.0  # m/s, a running person; faster walkers would outrun the crowd's physics
MAX_TRIAL_TIME = 600.0  # s, an interaction scenario's time limit per trial
_MIN_PIECE = 1e-6  # shorter wall pieces have no direction, so geometry cannot build a box


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate mapping keys (two waypoints with one name, say)."""


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode) -> dict:
    seen: set = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue  # `<<: *base` merges another mapping; SafeLoader flattens it below
        key = loader.construct_object(key_node)
        try:
            hash(key)
        except TypeError:  # `? [1, 2]` makes a list key, which `in` below could not look up
            raise yaml.constructor.ConstructorError(
                None, None, f"unhashable key (a {key_node.id})", key_node.start_mark
            ) from None
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        seen.add(key)
    return loader.construct_mapping(node)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


# ----------------------------------------------------------------------------- reading


def read_yaml(path: Path) -> Any:
    """The decoded YAML document of a world file (size-limited, duplicate keys refused)."""
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise WorldFileError(
                str(path), "", f"file is {size} bytes, more than the {MAX_FILE_BYTES} allowed"
            )
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise WorldFileError(str(path), "", f"cannot read file: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise WorldFileError(str(path), "", f"not UTF-8 text: {exc}") from None
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        raise WorldFileError(str(path), "", f"not valid YAML: {exc}") from None
    except RecursionError:  # PyYAML composes nested collections recursively
        raise WorldFileError(str(path), "", "not valid YAML: nested too deeply") from None


# ----------------------------------------------------------------------------- parsing


class _Reader:
    """Typed accessors that know the source name, so every error can say where it is."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, problem: str, value: Any = None) -> WorldFileError:
        return WorldFileError(self.source, path, problem, value)

    def mapping(self, value: Any, path: str, required: set[str], optional: set[str]) -> dict:
        if not isinstance(value, dict):
            raise self.fail(path, "must be a mapping", value)
        for key in value:
            if key not in required | optional:
                raise self.fail(
                    _join(path, str(key)), f"unknown key; allowed: {sorted(required | optional)}"
                )
        for key in sorted(required):
            if key not in value:
                raise self.fail(_join(path, key), "missing required field")
        return value

    def seq(self, value: Any, path: str, min_len: int = 0) -> list:
        if not isinstance(value, list):
            raise self.fail(path, "must be a list", value)
        if len(value) < min_len:
            raise self.fail(path, f"needs at least {min_len} entries, has {len(value)}")
        return value

    def number(self, value: Any, path: str, low: float | None = None, strict: bool = True) -> float:
        # bool is an int subclass in Python; `true` as a coordinate is a typo, not 1.0.
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(path, "must be a number", value)
        if isinstance(value, float) and not math.isfinite(value):
            raise self.fail(path, "must be finite", value)
        # Compared before any float(): a 400-digit YAML integer would overflow the conversion.
        if abs(value) > MAX_MAGNITUDE:
            raise self.fail(path, f"must be at most {MAX_MAGNITUDE:g} in magnitude", value)
        if low is not None and (value <= low if strict else value < low):
            raise self.fail(path, f"must be {'>' if strict else '>='} {low}", value)
        return float(value)

    def point(self, value: Any, path: str, size: int = 2) -> tuple[float, ...]:
        if not isinstance(value, list) or len(value) != size:
            raise self.fail(path, f"must be a list of {size} numbers", value)
        return tuple(self.number(v, f"{path}[{i}]") for i, v in enumerate(value))

    def flag(self, value: Any, path: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(path, "must be true or false", value)
        return value

    def text(self, value: Any, path: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(path, "must be a non-empty string", value)
        return value

    def span(self, value: Any, path: str) -> tuple[float, float]:
        lo, hi = self.point(value, path)
        if not lo < hi:
            raise self.fail(path, "must be [low, high] with low < high", value)
        return lo, hi


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


_TOP_REQUIRED = {"name", "extent", "walls", "robot_start", "route"}
_TOP_OPTIONAL = {
    "description",
    "wall_thickness",
    "obstacles",
    "unmapped_obstacles",
    "waypoints",
    "groups",
    "free_regions",
    "attractions",
    "interaction",
}


def parse_world(data: Any, source: str = "<memory>") -> World:
    """Validate a decoded world document (a dict as read from YAML) into a `World`."""
    r = _Reader(source)
    doc = r.mapping(data, "", _TOP_REQUIRED, _TOP_OPTIONAL)
    extent = _extent(r, doc["extent"])
    thickness = r.number(doc.get("wall_thickness", DEFAULT_WALL_THICKNESS), "wall_thickness", 0.0)
    walls = tuple(
        _wall(r, w, f"walls[{i}]", thickness) for i, w in enumerate(r.seq(doc["walls"], "walls"))
    )
    obstacles = _obstacles(r, doc.get("obstacles", []), "obstacles")
    unmapped = _obstacles(r, doc.get("unmapped_obstacles", []), "unmapped_obstacles")
    waypoints = _waypoints(r, doc.get("waypoints", {}), extent)
    names = {wp.name for wp in waypoints}
    groups = tuple(
        _group(r, g, f"groups[{i}]", names, extent)
        for i, g in enumerate(r.seq(doc.get("groups", []), "groups"))
    )
    interaction = _interaction(r, doc["interaction"]) if "interaction" in doc else None
    # An interaction scenario's trials all drive to one goal; a route protocol needs two.
    goals = r.seq(doc["route"], "route", 1 if interaction else 2)
    if interaction and len(goals) != 1:
        raise r.fail("route", "an interaction scenario has exactly one goal", doc["route"])
    world = World(
        name=r.text(doc["name"], "name"),
        extent=extent,
        walls=walls,
        obstacles=obstacles,
        unmapped_obstacles=unmapped,
        waypoints=waypoints,
        groups=groups,
        robot_start=_pose(r, doc["robot_start"], "robot_start"),
        route=tuple(r.point(p, f"route[{i}]") for i, p in enumerate(goals)),
        free_regions=tuple(
            _region(r, reg, f"free_regions[{i}]")
            for i, reg in enumerate(r.seq(doc.get("free_regions", []), "free_regions"))
        ),
        description=_description(r, doc.get("description", "")),
        attractions=tuple(
            _attraction(r, a, f"attractions[{i}]", extent)
            for i, a in enumerate(r.seq(doc.get("attractions", []), "attractions"))
        ),
        interaction=interaction,
        source=source,
    )
    _check_placements(r, world)
    return world


def _description(r: _Reader, value: Any) -> str:
    if value is None:
        return ""
    if not isinstance(value, str):
        raise r.fail("description", "must be a string", value)
    return value


def _extent(r: _Reader, value: Any) -> Extent:
    m = r.mapping(value, "extent", {"x", "y"}, set())
    (xmin, xmax), (ymin, ymax) = r.span(m["x"], "extent.x"), r.span(m["y"], "extent.y")
    for axis, (lo, hi) in (("x", (xmin, xmax)), ("y", (ymin, ymax))):
        if hi - lo > MAX_EXTENT_SIDE:
            raise r.fail(f"extent.{axis}", f"side is longer than {MAX_EXTENT_SIDE:g} m", m[axis])
    return Extent(xmin, xmax, ymin, ymax)


def _region(r: _Reader, value: Any, path: str) -> Region:
    m = r.mapping(value, path, {"x", "y"}, set())
    (xmin, xmax), (ymin, ymax) = r.span(m["x"], f"{path}.x"), r.span(m["y"], f"{path}.y")
    return Region(xmin, xmax, ymin, ymax)


def _wall(r: _Reader, value: Any, path: str, default_thickness: float) -> Wall:
    m = r.mapping(value, path, {"points"}, {"thickness"})
    pts = [
        r.point(p, f"{path}.points[{i}]")
        for i, p in enumerate(r.seq(m["points"], f"{path}.points", 2))
    ]
    for i in range(1, len(pts)):
        if math.dist(pts[i - 1], pts[i]) < _MIN_PIECE:
            raise r.fail(
                f"{path}.points[{i}]", "zero-length wall piece (repeats the previous point)", pts[i]
            )
    thickness = r.number(m.get("thickness", default_thickness), f"{path}.thickness", 0.0)
    return Wall(points=tuple(pts), thickness=thickness)  # type: ignore[arg-type]


def _obstacles(r: _Reader, value: Any, path: str) -> tuple[Obstacle, ...]:
    out: list[Obstacle] = []
    for i, item in enumerate(r.seq(value, path)):
        p = f"{path}[{i}]"
        m = r.mapping(item, p, set(), {"box", "disc"})
        if len(m) != 1:
            raise r.fail(p, "must have exactly one of 'box' or 'disc'", item)
        if "box" in m:
            b = r.mapping(m["box"], f"{p}.box", {"center", "size"}, {"yaw"})
            size = r.point(b["size"], f"{p}.box.size")
            for j, s in enumerate(size):
                r.number(s, f"{p}.box.size[{j}]", 0.0)
            out.append(
                BoxObstacle(
                    center=r.point(b["center"], f"{p}.box.center"),  # type: ignore[arg-type]
                    size=size,  # type: ignore[arg-type]
                    yaw=r.number(b.get("yaw", 0.0), f"{p}.box.yaw"),
                )
            )
        else:
            d = r.mapping(m["disc"], f"{p}.disc", {"center", "radius"}, set())
            out.append(
                DiscObstacle(
                    center=r.point(d["center"], f"{p}.disc.center"),  # type: ignore[arg-type]
                    radius=r.number(d["radius"], f"{p}.disc.radius", 0.0),
                )
            )
    return tuple(out)


def _waypoints(r: _Reader, value: Any, extent: Extent) -> tuple[Waypoint, ...]:
    if not isinstance(value, dict):
        raise r.fail("waypoints", "must be a mapping of name -> {at: [x, y], radius: r}", value)
    out = []
    for name, item in value.items():
        p = f"waypoints.{name}"
        if not isinstance(name, str) or not name:
            raise r.fail("waypoints", "waypoint names must be non-empty strings", name)
        m = r.mapping(item, p, {"at", "radius"}, {"wait", "queue", "sink"})
        x, y = r.point(m["at"], f"{p}.at")
        if not extent.contains(x, y):
            raise r.fail(f"{p}.at", "outside the extent", m["at"])
        wp = Waypoint(
            name,
            x,
            y,
            r.number(m["radius"], f"{p}.radius", 0.0),
            wait=r.number(m.get("wait", 0.0), f"{p}.wait", 0.0, strict=False),
            queue=r.flag(m.get("queue", False), f"{p}.queue"),
            sink=r.flag(m.get("sink", False), f"{p}.sink"),
        )
        if wp.sink and (wp.queue or wp.wait):
            raise r.fail(p, "a sink cannot also be a queue or have a wait", item)
        out.append(wp)
    return tuple(out)


def _attraction(r: _Reader, value: Any, path: str, extent: Extent) -> Attraction:
    m = r.mapping(value, path, {"name", "center", "size", "dwell", "share"}, set())
    center = r.point(m["center"], f"{path}.center")
    if not extent.contains(*center):
        raise r.fail(f"{path}.center", "outside the extent", m["center"])
    size = r.point(m["size"], f"{path}.size")
    for j, s in enumerate(size):
        r.number(s, f"{path}.size[{j}]", 0.0)
    share = r.number(m["share"], f"{path}.share", 0.0, strict=False)
    if share > 1.0:
        raise r.fail(f"{path}.share", "must be at most 1", m["share"])
    return Attraction(
        name=r.text(m["name"], f"{path}.name"),
        center=center,  # type: ignore[arg-type]
        size=size,  # type: ignore[arg-type]
        dwell=r.number(m["dwell"], f"{path}.dwell", 0.0),
        share=share,
    )


def _interaction(r: _Reader, value: Any) -> Interaction:
    m = r.mapping(value, "interaction", {"peds", "time_limit"}, set())
    peds = r.seq(m["peds"], "interaction.peds", 1)
    for j, n in enumerate(peds):
        if isinstance(n, bool) or not isinstance(n, int) or not 0 <= n <= 400:
            raise r.fail(f"interaction.peds[{j}]", "must be a whole number 0..400", n)
        if j and n <= peds[j - 1]:
            raise r.fail(f"interaction.peds[{j}]", "densities must ascend", n)
    limit = r.number(m["time_limit"], "interaction.time_limit", 0.0)
    if limit > MAX_TRIAL_TIME:
        raise r.fail("interaction.time_limit", f"must be at most {MAX_TRIAL_TIME:g} s", limit)
    return Interaction(peds=tuple(peds), time_limit=limit)


def _speed(r: _Reader, value: Any, path: str) -> tuple[float, float]:
    low, high = r.point(value, path)
    if not 0.0 < low <= high <= MAX_GROUP_SPEED:
        raise r.fail(path, f"must be [low, high] m/s with 0 < low <= high <= {MAX_GROUP_SPEED:g}",
                     value)  # fmt: skip
    return low, high


def _group(r: _Reader, value: Any, path: str, names: set[str], extent: Extent) -> PedestrianGroup:
    m = r.mapping(value, path, {"spawn", "spread", "weight", "route"}, {"source", "speed"})
    spawn = r.point(m["spawn"], f"{path}.spawn")
    if not extent.contains(*spawn):
        raise r.fail(f"{path}.spawn", "outside the extent", m["spawn"])
    spread = r.point(m["spread"], f"{path}.spread")
    for j, s in enumerate(spread):
        r.number(s, f"{path}.spread[{j}]", 0.0, strict=False)
    route = r.seq(m["route"], f"{path}.route")  # empty: a standing group
    for j, name in enumerate(route):
        if not isinstance(name, str) or name not in names:
            raise r.fail(f"{path}.route[{j}]", f"unknown waypoint; known: {sorted(names)}", name)
    source = r.flag(m.get("source", False), f"{path}.source")
    if source and not route:
        raise r.fail(f"{path}.route", "a source group needs a route to walk")
    return PedestrianGroup(
        spawn=spawn,  # type: ignore[arg-type]
        spread=spread,  # type: ignore[arg-type]
        weight=r.number(m["weight"], f"{path}.weight", 0.0),
        route=tuple(route),
        source=source,
        speed=_speed(r, m["speed"], f"{path}.speed") if "speed" in m else None,
    )


def _pose(r: _Reader, value: Any, path: str) -> Pose:
    if isinstance(value, list) and len(value) == 2:
        value = [*value, 0.0]  # yaw is optional
    x, y, yaw = r.point(value, path, size=3)
    return Pose(x, y, yaw)


def _check_placements(r: _Reader, world: World) -> None:
    """Robot start and route goals must be in the extent, clear of every static shape and
    reachable from the start; group spawn points must be outside every shape.

    Unmapped obstacles count too: a goal inside one could never be reached in the changing-map
    variant, and pedestrians spawn with them in place.
    """
    geometry = static_geometry(world, include_unmapped=True)
    if world.groups:
        spawns = np.array([g.spawn for g in world.groups], dtype=float)
        for i, c in enumerate(signed_distance(geometry, spawns)):
            if c <= 0.0:  # the crowd spawns in line of sight of it: inside a wall there is none
                raise r.fail(
                    f"groups[{i}].spawn", "inside a wall or obstacle", list(world.groups[i].spawn)
                )
    places: list[tuple[str, Point]] = [("robot_start", (world.robot_start.x, world.robot_start.y))]
    places += [(f"route[{i}]", g) for i, g in enumerate(world.route)]
    clearance = signed_distance(geometry, np.array([p for _, p in places]))
    for (path, p), c in zip(places, clearance, strict=True):
        if not world.extent.contains(*p):
            raise r.fail(path, "outside the extent", list(p))
        if c < ROBOT_RADIUS:
            raise r.fail(
                path,
                f"inside or within the robot radius ({ROBOT_RADIUS} m) of a wall or obstacle"
                f" (clearance {c:.3f} m)",
                list(p),
            )
    _check_reachable(r, world, geometry, places)


def _check_reachable(r: _Reader, world: World, geometry, places: list[tuple[str, Point]]) -> None:
    """Every route goal in the robot start's free component, on the global planner's grid.

    Otherwise the env's planner fails at that trial's reset (deep inside a run); here the file
    is named instead. Judged on the prior map plus the unmapped obstacles, like the clearance.
    """
    ok = reachable(geometry, world.extent, places[0][1], np.array([p for _, p in places[1:]]))
    for (path, p), good in zip(places[1:], ok, strict=True):
        if not good:
            raise r.fail(path, "cannot be reached from robot_start (walled off)", list(p))
