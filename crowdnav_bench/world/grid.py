"""Occupancy grids of a world's static geometry, and a sampler of free start/goal points.

The grid is indexed ``[row, col]`` with row = y and col = x, cell (0, 0) centred at
``origin + resolution / 2``. Shapes are rasterised by cell centre (skimage.draw), which is exact
enough at 0.05–0.1 m and much faster than evaluating the exact signed distance at every cell.
The distance map is the Euclidean distance transform from free cell centres to the nearest
occupied cell centre, less half a cell (the occupied cell's centre lies up to half a cell inside
the shape); it is accurate to about one cell.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from skimage.draw import disk, polygon

from crowdnav_bench.world.geometry import StaticGeometry, static_geometry
from crowdnav_bench.world.schema import Extent, World

_GRID_PAD = 0.5  # metres of free border around the extent, so walls on it still rasterise


@dataclass(frozen=True)
class OccupancyGrid:
    occupied: np.ndarray  # (H, W) bool
    origin: tuple[float, float]  # world (x, y) of the lower-left corner of cell (0, 0)
    resolution: float  # metres per cell
    distance: np.ndarray  # (H, W) metres from each cell to the nearest occupied cell, 0 inside

    @classmethod
    def from_geometry(
        cls, geometry: StaticGeometry, extent: Extent, resolution: float = 0.05
    ) -> OccupancyGrid:
        if not resolution > 0:
            raise ValueError(f"resolution must be > 0, got {resolution}")
        origin = (extent.xmin - _GRID_PAD, extent.ymin - _GRID_PAD)
        width = int(np.ceil((extent.width + 2 * _GRID_PAD) / resolution))
        height = int(np.ceil((extent.height + 2 * _GRID_PAD) / resolution))
        occ = np.zeros((height, width), dtype=bool)
        # Cell (r, c) has its centre at index coordinate (r, c); shift shapes by half a cell.
        for quad in geometry.polygons:
            cols = (quad[:, 0] - origin[0]) / resolution - 0.5
            rows = (quad[:, 1] - origin[1]) / resolution - 0.5
            occ[polygon(rows, cols, shape=occ.shape)] = True
        for cx, cy, r in geometry.discs:
            centre = ((cy - origin[1]) / resolution - 0.5, (cx - origin[0]) / resolution - 0.5)
            occ[disk(centre, r / resolution, shape=occ.shape)] = True
        if occ.any():
            edt = ndimage.distance_transform_edt(~occ)
            distance = np.maximum(edt * resolution - resolution / 2, 0.0)
        else:
            distance = np.full(occ.shape, np.inf)
        distance[occ] = 0.0
        return cls(occ, origin, float(resolution), distance)

    @classmethod
    def from_world(
        cls, world: World, resolution: float = 0.05, include_unmapped: bool = False
    ) -> OccupancyGrid:
        return cls.from_geometry(static_geometry(world, include_unmapped), world.extent, resolution)

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupied.shape  # type: ignore[return-value]

    def inflated(self, radius: float) -> np.ndarray:
        """Cells a disc of `radius` centred there would overlap: the robot's configuration space."""
        return self.occupied | (self.distance < radius)

    def to_cell(self, points: np.ndarray) -> np.ndarray:
        """(N, 2) world points -> (N, 2) integer (row, col), clipped into the grid."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        cols = np.floor((p[:, 0] - self.origin[0]) / self.resolution).astype(int)
        rows = np.floor((p[:, 1] - self.origin[1]) / self.resolution).astype(int)
        h, w = self.shape
        return np.stack([np.clip(rows, 0, h - 1), np.clip(cols, 0, w - 1)], axis=1)

    def to_world(self, cells: np.ndarray) -> np.ndarray:
        """(N, 2) (row, col) -> (N, 2) world coordinates of the cell centres."""
        c = np.asarray(cells, dtype=float).reshape(-1, 2)
        x = self.origin[0] + (c[:, 1] + 0.5) * self.resolution
        y = self.origin[1] + (c[:, 0] + 0.5) * self.resolution
        return np.stack([x, y], axis=1)

    def clearance_at(self, points: np.ndarray) -> np.ndarray:
        """Grid distance to the nearest obstacle at each world point (N, 2)."""
        rc = self.to_cell(points)
        return self.distance[rc[:, 0], rc[:, 1]]


def component_of(free: np.ndarray, seed: tuple[int, int]) -> np.ndarray:
    """Boolean mask of the 4-connected component of `free` containing `seed` (empty if blocked).

    4-connectivity, so a diagonal gap between two occupied cells does not count as a passage.
    """
    labels, _ = ndimage.label(free)
    lab = labels[seed]
    return labels == lab if lab else np.zeros_like(free)


class FreeSpace:
    """Uniform random points in the world's free regions, clear of walls and reachable.

    A point qualifies when it lies in one of `world.free_regions` (or anywhere, if the world has
    none), its grid clearance is at least `clearance` (>= robot radius), and it is connected to the
    robot start on the grid inflated by the robot radius. Unmapped obstacles are avoided by
    default, so a sampled goal is valid in both the prior and the changed map.
    """

    def __init__(
        self,
        world: World,
        robot_radius: float = 0.2,
        clearance: float = 0.4,
        resolution: float = 0.05,
        include_unmapped: bool = True,
    ) -> None:
        if clearance < robot_radius:
            raise ValueError(f"clearance {clearance} must be >= robot_radius {robot_radius}")
        self.world = world
        self.grid = OccupancyGrid.from_world(world, resolution, include_unmapped)
        g = self.grid
        start = g.to_cell(np.array([[world.robot_start.x, world.robot_start.y]]))[0]
        reachable = component_of(~g.inflated(robot_radius), _nearest_free(g, robot_radius, start))
        # Keep a cell of margin so the sub-cell jitter in `sample` never eats into the clearance.
        mask = reachable & (g.distance >= clearance + resolution)
        if world.free_regions:
            centres = g.to_world(np.indices(g.shape).reshape(2, -1).T)
            in_region = np.zeros(len(centres), dtype=bool)
            for reg in world.free_regions:
                in_region |= (
                    (centres[:, 0] >= reg.xmin)
                    & (centres[:, 0] <= reg.xmax)
                    & (centres[:, 1] >= reg.ymin)
                    & (centres[:, 1] <= reg.ymax)
                )
            mask &= in_region.reshape(g.shape)
        self.mask = mask
        self._cells = np.argwhere(mask)
        if not len(self._cells):
            raise ValueError(f"world {world.name!r} has no free, reachable cell to sample from")

    @property
    def area(self) -> float:
        """Square metres that can be sampled."""
        return len(self._cells) * self.grid.resolution**2

    def sample(self, rng: np.random.Generator, n: int = 1) -> np.ndarray:
        """(n, 2) world points drawn uniformly over the qualifying area."""
        idx = rng.integers(0, len(self._cells), size=n)
        jitter = rng.uniform(-0.5, 0.5, size=(n, 2)) * self.grid.resolution
        return self.grid.to_world(self._cells[idx]) + jitter

    def sample_pair(
        self,
        rng: np.random.Generator,
        min_distance: float = 1.0,
        max_distance: float = np.inf,
        max_tries: int = 1000,
    ) -> tuple[np.ndarray, np.ndarray]:
        """A start and a goal whose straight-line distance lies in [min_distance, max_distance]."""
        for _ in range(max_tries):
            a, b = self.sample(rng, 2)
            if min_distance <= np.hypot(*(b - a)) <= max_distance:
                return a, b
        raise ValueError(
            f"no pair within [{min_distance}, {max_distance}] m after {max_tries} tries "
            f"in world {self.world.name!r}"
        )

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether each world point (N, 2) falls in a sampleable cell."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        rc = self.grid.to_cell(p)
        inside = np.array([self.world.extent.contains(x, y) for x, y in p], dtype=bool)
        return inside & self.mask[rc[:, 0], rc[:, 1]]


def _nearest_free(grid: OccupancyGrid, radius: float, cell: np.ndarray) -> tuple[int, int]:
    """`cell` if the robot fits there, else the closest cell where it does."""
    free = ~grid.inflated(radius)
    if free[tuple(cell)]:
        return int(cell[0]), int(cell[1])
    free_cells = np.argwhere(free)
    if not len(free_cells):
        return int(cell[0]), int(cell[1])
    best = free_cells[np.argmin(((free_cells - cell) ** 2).sum(axis=1))]
    return int(best[0]), int(best[1])
