"""Global path planning on the prior map (walls + mapped obstacles), like move_base's global plan.

The robot's configuration space is the occupancy grid inflated by the robot radius. Shortest
paths over the 8-connected grid are searched on a cost map that is 1 in open space and rises to
``1 + clearance_weight`` next to the inflated obstacles, so paths keep some distance from walls
instead of grazing corners, as a costmap's inflation layer does. Two searches give paths of the
same cost: ``search="dijkstra"`` (scikit-image's `MCP_Geometric`, in C; the benchmark's paths
so far) and ``search="astar"`` (`grid_search.cheapest_path`, several times faster: it settles
the cells near the path rather than a disc around the start). Where several paths are equally
cheap they may pick different ones, so switching changes trials: the env defaults to
``dijkstra``, which every stored result used, and ``astar`` serves loops that reset often.
The grid path is then simplified (Ramer–Douglas–Peucker) so it is a short polyline rather than
a staircase of cells.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage
from skimage.graph import MCP_Geometric

from crowdnav_bench.sim.grid_search import cheapest_path
from crowdnav_bench.world.grid import OccupancyGrid
from crowdnav_bench.world.schema import World

SEARCHES = ("dijkstra", "astar")


class NoPathError(RuntimeError):
    """No collision-free path between the requested start and goal on the prior map."""


class GlobalPlanner:
    """Shortest clearance-aware paths on one world's prior map (reused across many plans)."""

    def __init__(
        self,
        world: World,
        robot_radius: float = 0.2,
        resolution: float = 0.1,
        include_unmapped: bool = False,
        clearance: float = 0.5,
        clearance_weight: float = 3.0,
        snap_distance: float = 0.5,
        search: str = "dijkstra",
    ) -> None:
        if search not in SEARCHES:
            raise ValueError(f"global planner search must be one of {SEARCHES}, got {search!r}")
        self.search = search
        self.world = world
        self.robot_radius = robot_radius
        self.snap_distance = snap_distance
        self.grid = OccupancyGrid.from_world(world, resolution, include_unmapped)
        self.free = ~self.grid.inflated(robot_radius)
        # Extra clearance beyond the robot radius, 0 at the inflated boundary, 1 at `clearance`.
        margin = np.clip((self.grid.distance - robot_radius) / max(clearance, 1e-9), 0.0, 1.0)
        self.cost = np.ascontiguousarray(
            np.where(self.free, 1.0 + clearance_weight * (1.0 - margin), np.inf), dtype=np.float64
        )
        self.labels, _ = ndimage.label(self.free)
        # For every cell, the nearest free cell: used to snap starts/goals that sit just inside
        # the inflation (a robot pushed against a wall by a pedestrian, a goal near a corner).
        _, self._nearest = ndimage.distance_transform_edt(~self.free, return_indices=True)

    def _snap(self, point: np.ndarray, what: str) -> tuple[int, int]:
        cell = self.grid.to_cell(point)[0]
        if not self.world.extent.contains(float(point[0]), float(point[1])):
            raise NoPathError(f"{what} {point.tolist()} is outside the extent of {self.world.name}")
        r, c = (int(v) for v in self._nearest[:, cell[0], cell[1]])
        moved = float(np.hypot(*(self.grid.to_world([[r, c]])[0] - point)))
        if not self.free[r, c] or moved > self.snap_distance:
            raise NoPathError(
                f"{what} {point.tolist()} is inside a wall or obstacle of {self.world.name}"
                f" (nearest free spot {moved:.2f} m away)"
            )
        return r, c

    def plan(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """(K, 2) world-frame polyline from `start` to `goal`, both included exactly."""
        start = np.asarray(start, dtype=float).reshape(-1)[:2]
        goal = np.asarray(goal, dtype=float).reshape(-1)[:2]
        s, g = self._snap(start, "start"), self._snap(goal, "goal")
        if self.labels[s] != self.labels[g]:
            raise NoPathError(
                f"goal {goal.tolist()} is not reachable from start {start.tolist()} on the prior"
                f" map of {self.world.name} (robot radius {self.robot_radius} m)"
            )
        if self.search == "astar":
            cells = cheapest_path(self.cost, s, g, min_cost=1.0)  # every free cell costs >= 1
        else:
            mcp = MCP_Geometric(self.cost)
            mcp.find_costs([s], [g], find_all_ends=False)
            cells = np.asarray(mcp.traceback(g))
        points = self.grid.to_world(cells)
        points[0], points[-1] = start, goal
        return simplify(points, tolerance=0.5 * self.grid.resolution)


def straight_line(start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """The "no global plan" path: the segment start -> goal as a (2, 2) polyline."""
    return np.stack([np.asarray(start, float).reshape(-1)[:2], np.asarray(goal, float)[:2]])


def path_length(path: np.ndarray) -> float:
    """Length in metres of a (K, 2) polyline."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0


def resample(path: np.ndarray, spacing: float) -> np.ndarray:
    """Points every `spacing` metres along a polyline (end point kept)."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    if s[-1] == 0.0:
        return p[:1].copy()
    stations = np.append(np.arange(0.0, s[-1], spacing), s[-1])
    return np.stack([np.interp(stations, s, p[:, 0]), np.interp(stations, s, p[:, 1])], axis=1)


def simplify(points: np.ndarray, tolerance: float) -> np.ndarray:
    """Ramer–Douglas–Peucker: drop points within `tolerance` of the chord (iterative)."""
    keep = np.zeros(len(points), dtype=bool)
    keep[[0, -1]] = True
    stack = [(0, len(points) - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        a, b = points[i], points[j]
        ab = b - a
        inner = points[i + 1 : j] - a
        norm = np.hypot(*ab)
        if norm < 1e-12:
            d = np.hypot(inner[:, 0], inner[:, 1])
        else:
            d = np.abs(ab[0] * inner[:, 1] - ab[1] * inner[:, 0]) / norm
        k = int(np.argmax(d))
        if d[k] > tolerance:
            m = i + 1 + k
            keep[m] = True
            stack += [(i, m), (m, j)]
    return points[keep]
