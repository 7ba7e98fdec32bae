"""Static geometry of a world as arrays: convex polygons and discs.

One representation serves every consumer, so the physics, the lidar, the pedestrians' obstacle
force, the occupancy grid and the renderer all see exactly the same walls:

* every wall piece and box obstacle is a convex quadrilateral (4 corners, counter-clockwise);
* every disc obstacle is (cx, cy, r).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crowdnav_bench.world.schema import BoxObstacle, DiscObstacle, Obstacle, Wall, World


@dataclass(frozen=True)
class StaticGeometry:
    """Arrays describing the static part of a world."""

    polygons: np.ndarray  # (P, 4, 2) convex quads, counter-clockwise
    discs: np.ndarray  # (D, 3) cx, cy, r

    @property
    def edges(self) -> np.ndarray:
        """All polygon edges as (E, 4) rows x1, y1, x2, y2."""
        a = self.polygons
        b = np.roll(self.polygons, -1, axis=1)
        return np.concatenate([a, b], axis=2).reshape(-1, 4)


def wall_quads(wall: Wall) -> list[np.ndarray]:
    """Boxes of one wall polyline, each extended by half the thickness past both ends."""
    quads = []
    half = wall.thickness / 2.0
    pts = np.asarray(wall.points, dtype=float)
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        d = b - a
        length = float(np.hypot(*d))
        u = d / length
        n = np.array([-u[1], u[0]])
        a2, b2 = a - u * half, b + u * half
        quads.append(np.array([a2 - n * half, b2 - n * half, b2 + n * half, a2 + n * half]))
    return quads


def box_quad(box: BoxObstacle) -> np.ndarray:
    c, s = np.cos(box.yaw), np.sin(box.yaw)
    hx, hy = box.size[0] / 2.0, box.size[1] / 2.0
    local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.asarray(box.center, dtype=float)


def static_geometry(world: World, include_unmapped: bool = False) -> StaticGeometry:
    """Walls and obstacles of `world`; unmapped obstacles only when `include_unmapped`."""
    obstacles: list[Obstacle] = list(world.obstacles)
    if include_unmapped:
        obstacles += list(world.unmapped_obstacles)
    quads: list[np.ndarray] = []
    for wall in world.walls:
        quads += wall_quads(wall)
    return obstacle_geometry(obstacles, quads)


def obstacle_geometry(
    obstacles: list[Obstacle] | tuple[Obstacle, ...], quads: list[np.ndarray] | None = None
) -> StaticGeometry:
    """Boxes and discs as geometry arrays, after any `quads` already built (walls)."""
    quads = list(quads or [])
    discs = []
    for ob in obstacles:
        if isinstance(ob, BoxObstacle):
            quads.append(box_quad(ob))
        elif isinstance(ob, DiscObstacle):
            discs.append((ob.center[0], ob.center[1], ob.radius))
        else:  # pragma: no cover - the loader only builds the two kinds
            raise TypeError(f"unknown obstacle {ob!r}")
    polygons = np.asarray(quads, dtype=float).reshape(-1, 4, 2)
    return StaticGeometry(polygons=polygons, discs=np.asarray(discs, dtype=float).reshape(-1, 3))


def signed_distance(geometry: StaticGeometry, points: np.ndarray) -> np.ndarray:
    """Distance from each point (N, 2) to the nearest static surface; negative inside."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    best = np.full(len(points), np.inf)
    if len(geometry.polygons):
        best = np.minimum(best, _polygon_signed_distance(geometry.polygons, points).min(axis=1))
    if len(geometry.discs):
        d = np.hypot(
            points[:, None, 0] - geometry.discs[None, :, 0],
            points[:, None, 1] - geometry.discs[None, :, 1],
        )
        best = np.minimum(best, (d - geometry.discs[None, :, 2]).min(axis=1))
    return best


def _polygon_signed_distance(polygons: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(N, P) signed distance of points to convex counter-clockwise polygons."""
    a = polygons[None, :, :, :]  # 1, P, 4, 2
    b = np.roll(polygons, -1, axis=1)[None]
    p = points[:, None, None, :]  # N, 1, 1, 2
    ab = b - a
    ap = p - a
    t = np.clip((ap * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0.0, 1.0)
    closest = a + t[..., None] * ab
    dist = np.hypot(*(p - closest).transpose(3, 0, 1, 2)).min(axis=2)
    # Inside a CCW convex polygon the point is left of every edge.
    cross = ab[..., 0] * ap[..., 1] - ab[..., 1] * ap[..., 0]
    inside = (cross >= 0).all(axis=2)
    return np.where(inside, -dist, dist)
