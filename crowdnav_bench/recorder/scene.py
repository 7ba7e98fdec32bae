"""What the map, the crowd and the robot look like in a recording, as rerun archetypes.

Pure functions from env state to ``(entity path, archetype)`` pairs (the static map, the
trial's path and goal) or to plain arrays (what moves each step, which `columns` batches). The
per-step rows carry only what changes (positions, vectors); radii, class ids and colours that
never change are logged once, statically, so a minute of recording costs what moves and not the
same constants 600 times.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence

import numpy as np
import rerun as rr

from crowdnav_bench.envs.render import pedestrian_colour
from crowdnav_bench.recorder import entities as E
from crowdnav_bench.world.geometry import StaticGeometry, static_geometry
from crowdnav_bench.world.schema import World

Logged = tuple[str, rr.AsComponents]
WALL_LINE = 0.04  # m, half-width of box-obstacle outlines
PATH_LINE = 0.04
ARROW_LINE = 0.03
LIDAR_POINT = 0.04
GOAL_RING_POINTS = 48


def mirror_y() -> rr.Transform3D:
    """World frame -> the 2D view's image-style frame, so the map is drawn y up."""
    return rr.Transform3D(mat3x3=[[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])


def quad_outlines(polygons: np.ndarray) -> np.ndarray:
    """Closed outlines of (P, 4, 2) convex quads, as (P, 5, 2) strips."""
    quads = np.asarray(polygons, dtype=np.float32).reshape(-1, 4, 2)
    return np.concatenate([quads, quads[:, :1]], axis=1)


def _geometry_layers(geometry: StaticGeometry, path: str, colour: E.RGB) -> Iterator[Logged]:
    if len(geometry.polygons):
        strips = quad_outlines(geometry.polygons)
        yield path, rr.LineStrips2D(strips, radii=WALL_LINE, colors=colour)
    if len(geometry.discs):
        discs = np.asarray(geometry.discs, dtype=np.float32)
        yield f"{path}_discs", rr.Points2D(discs[:, :2], radii=discs[:, 2], colors=colour)


def wall_layer(world: World) -> Logged | None:
    """Walls as their centre lines drawn as wide as they are thick: solid, like the renderer's
    filled quads, where outlines of the quads would draw every wall twice."""
    if not world.walls:
        return None
    strips = [np.asarray(w.points, dtype=np.float32) for w in world.walls]
    radii = [w.thickness / 2.0 for w in world.walls]
    return E.WALLS, rr.LineStrips2D(strips, radii=radii, colors=E.WALL_COLOUR)


def obstacle_layers(world: World, unmapped: bool) -> list[Logged]:
    """Box obstacles as outlines and disc obstacles as discs; mapped ones, or only the
    unmapped ones (``unmapped=True``: in the simulation but not on the planner's prior map)."""
    mapped = static_geometry(world)
    walls = sum(len(w.points) - 1 for w in world.walls)  # wall quads come first
    if not unmapped:
        geometry = StaticGeometry(mapped.polygons[walls:], mapped.discs)
        return list(_geometry_layers(geometry, E.OBSTACLES, E.WALL_COLOUR))
    full = static_geometry(world, include_unmapped=True)
    extra = StaticGeometry(full.polygons[len(mapped.polygons) :], full.discs[len(mapped.discs) :])
    return list(_geometry_layers(extra, E.UNMAPPED, E.UNMAPPED_COLOUR))


def static_world(
    world: World, changed_map: bool, num_pedestrians: int, ped_radius: float
) -> list[Logged]:
    """Map, route and the crowd's fixed properties: logged once per recording, statically."""
    out: list[Logged] = [(E.WORLD, mirror_y())]
    walls = wall_layer(world)
    if walls is not None:
        out.append(walls)
    out += obstacle_layers(world, unmapped=False)
    if changed_map and world.unmapped_obstacles:
        out += obstacle_layers(world, unmapped=True)
    out += route_layers(world.route)
    out += crowd_constants(num_pedestrians, ped_radius)
    return out


def route_layers(route: Sequence[Sequence[float]]) -> list[Logged]:
    """The run's goals in order, small and unlabelled until hovered: 20 labels would bury
    the crowd, and the current trial's goal is drawn on its own (`trial_layers`)."""
    pts = np.asarray(route, dtype=np.float32).reshape(-1, 2)
    if not len(pts):
        return []
    labels = [f"goal {i}" for i in range(len(pts))]
    points = rr.Points2D(pts, radii=0.1, colors=E.ROUTE_COLOUR, labels=labels, show_labels=False)
    return [(E.ROUTE, points)]


def crowd_constants(num_pedestrians: int, radius: float) -> list[Logged]:
    """One class per pedestrian (row i of ``sim.ped_pos``), so a person keeps a colour and a
    name for the whole run; the per-step points then carry only positions."""
    ids = np.arange(num_pedestrians, dtype=np.uint16)
    context = rr.AnnotationContext(
        [
            rr.AnnotationInfo(id=int(i), label=f"ped {i}", color=pedestrian_colour(int(i)))
            for i in ids
        ]
    )
    return [
        ("world/crowd", context),
        (E.PEDESTRIANS, rr.Points2D.from_fields(class_ids=ids, radii=radius, show_labels=False)),
        (
            E.PED_VELOCITY,
            rr.Arrows2D.from_fields(class_ids=ids, radii=ARROW_LINE, show_labels=False),
        ),
    ]


def robot_constants(radius: float) -> list[Logged]:
    return [
        (E.ROBOT, rr.Points2D.from_fields(radii=radius, colors=E.ROBOT_COLOUR, draw_order=35.0)),
        (
            E.HEADING,
            rr.Arrows2D.from_fields(radii=ARROW_LINE, colors=E.HEADING_COLOUR, draw_order=36.0),
        ),
        (E.LIDAR, rr.Points2D.from_fields(radii=LIDAR_POINT, colors=E.LIDAR_COLOUR)),
    ]


def heading_vector(yaw: float, radius: float) -> np.ndarray:
    """The robot's heading arrow: two radii long, so it sticks out of the disc."""
    return np.array([[2.0 * radius * math.cos(yaw), 2.0 * radius * math.sin(yaw)]], np.float32)


class LidarHits:
    """Scan ranges -> world points of the beams that hit, every ``stride``-th beam; the beams'
    directions are computed once, not per step."""

    def __init__(self, angles: np.ndarray, range_max: float, stride: int):
        a = np.asarray(angles, dtype=np.float64)[::stride]
        self.stride = stride
        self.directions = np.stack([np.cos(a), np.sin(a)], 1)  # sensor frame
        self.limit = range_max - 1e-6

    def __call__(self, pose: Sequence[float], ranges: np.ndarray) -> np.ndarray:
        x, y, yaw = (float(v) for v in pose)
        r = np.asarray(ranges, dtype=np.float64)[:: self.stride]
        hit = r < self.limit
        local = self.directions[hit] * r[hit, None]
        c, s = math.cos(yaw), math.sin(yaw)
        return (local @ np.array([[c, s], [-s, c]]) + (x, y)).astype(np.float32)


def trial_layers(path: np.ndarray, goal: np.ndarray, tolerance: float) -> list[Logged]:
    """The trial's global path and goal (a point and the success ring around it)."""
    t = np.linspace(0.0, 2.0 * math.pi, GOAL_RING_POINTS + 1)
    ring = np.stack([goal[0] + tolerance * np.cos(t), goal[1] + tolerance * np.sin(t)], 1)
    pts = np.asarray(path, dtype=np.float32).reshape(-1, 2)
    return [
        (E.PATH, rr.LineStrips2D([pts], radii=PATH_LINE, colors=E.PATH_COLOUR)),
        (f"{E.GOAL}/point", rr.Points2D([goal], radii=0.1, colors=E.GOAL_COLOUR)),
        (f"{E.GOAL}/ring", rr.LineStrips2D([ring], radii=0.03, colors=E.GOAL_COLOUR)),
    ]
