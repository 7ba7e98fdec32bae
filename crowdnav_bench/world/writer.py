"""Writing a `World` back as a world file: the inverse of `crowdnav_bench.world.loader`.

`world_to_dict` gives the plain document in the file schema, `world_to_yaml` lays it out one
line per wall, obstacle, waypoint, group and goal, and `save_world` writes it; loading the file
back gives an equal `World`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import yaml

from crowdnav_bench.world.schema import BoxObstacle, Obstacle, PedestrianGroup, Waypoint, World


def _num(v: float) -> float | int:
    """Short, exact-enough numbers in written files (1.0 -> 1, 0.30000000000000004 -> 0.3)."""
    v = round(float(v), 6)
    return int(v) if v.is_integer() else v


def _pt(p: Any) -> list:
    return [_num(v) for v in p]


def _obstacle_dict(ob: Obstacle) -> dict:
    if isinstance(ob, BoxObstacle):
        return {"box": {"center": _pt(ob.center), "size": _pt(ob.size), "yaw": _num(ob.yaw)}}
    return {"disc": {"center": _pt(ob.center), "radius": _num(ob.radius)}}


def _waypoint_dict(wp: Waypoint) -> dict:
    # Behaviours are written only when set, so files without them read as before.
    entry: dict[str, Any] = {"at": [_num(wp.x), _num(wp.y)], "radius": _num(wp.radius)}
    if wp.wait:
        entry["wait"] = _num(wp.wait)
    if wp.queue:
        entry["queue"] = True
    if wp.sink:
        entry["sink"] = True
    return entry


def _group_dict(g: PedestrianGroup) -> dict:
    entry: dict[str, Any] = {
        "spawn": _pt(g.spawn),
        "spread": _pt(g.spread),
        "weight": _num(g.weight),
        "route": list(g.route),
    }
    if g.source:
        entry["source"] = True
    if g.speed is not None:
        entry["speed"] = _pt(g.speed)
    return entry


def world_to_dict(world: World) -> dict:
    """The world as a plain document in the file schema (inverse of `parse_world`)."""
    thicknesses = [w.thickness for w in world.walls]
    default = max(set(thicknesses), key=thicknesses.count) if thicknesses else 0.2
    walls = []
    for w in world.walls:
        entry: dict[str, Any] = {"points": [_pt(p) for p in w.points]}
        if w.thickness != default:
            entry["thickness"] = _num(w.thickness)
        walls.append(entry)
    e = world.extent
    return {
        "name": world.name,
        "description": world.description,
        "extent": {"x": [_num(e.xmin), _num(e.xmax)], "y": [_num(e.ymin), _num(e.ymax)]},
        "wall_thickness": _num(default),
        "walls": walls,
        "obstacles": [_obstacle_dict(o) for o in world.obstacles],
        "unmapped_obstacles": [_obstacle_dict(o) for o in world.unmapped_obstacles],
        "waypoints": {wp.name: _waypoint_dict(wp) for wp in world.waypoints},
        "groups": [_group_dict(g) for g in world.groups],
        "robot_start": _pt((world.robot_start.x, world.robot_start.y, world.robot_start.yaw)),
        "route": [_pt(p) for p in world.route],
        "free_regions": [
            {"x": [_num(g.xmin), _num(g.xmax)], "y": [_num(g.ymin), _num(g.ymax)]}
            for g in world.free_regions
        ],
    } | _optional(world)


def _optional(world: World) -> dict:
    """The optional fields a world uses (written only then, so files without them read as
    before)."""
    return {**_attractions(world), **_interaction(world)}


def _interaction(world: World) -> dict:
    if world.interaction is None:
        return {}
    i = world.interaction
    return {"interaction": {"peds": list(i.peds), "time_limit": _num(i.time_limit)}}


def _attractions(world: World) -> dict:
    if not world.attractions:
        return {}
    return {
        "attractions": [
            {
                "name": a.name,
                "center": _pt(a.center),
                "size": _pt(a.size),
                "dwell": _num(a.dwell),
                "share": _num(a.share),
            }
            for a in world.attractions
        ]
    }


def _flow(value: Any) -> str:
    # Scalars are dumped inside a one-item list: a bare scalar document would end in "...".
    wrap = not isinstance(value, dict | list)
    text = yaml.safe_dump(
        [value] if wrap else value, default_flow_style=True, width=1 << 20, sort_keys=False
    ).strip()
    return text[1:-1] if wrap else text


def world_to_yaml(world: World, header: str = "") -> str:
    """YAML text in the file schema: one line per wall, obstacle, waypoint, group, goal.

    `header` (may span lines) is written as a comment block at the top.
    """
    doc = world_to_dict(world)
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    for key, value in doc.items():
        if isinstance(value, list) and any(isinstance(v, dict | list) for v in value):
            lines.append(f"{key}:" if value else f"{key}: []")
            lines += [f"  - {_flow(item)}" for item in value]
        elif isinstance(value, dict) and key == "waypoints":
            lines.append(f"{key}:" if value else f"{key}: {{}}")
            lines += [f"  {_flow(name)}: {_flow(item)}" for name, item in value.items()]
        else:
            lines.append(f"{key}: {_flow(value)}")
    return "\n".join(lines) + "\n"


def save_world(world: World, path: str | os.PathLike[str], header: str = "") -> Path:
    """Write `world` as a world file; loading it back gives an equal `World`."""
    path = Path(path)
    path.write_text(world_to_yaml(world, header), encoding="utf-8")
    return path
