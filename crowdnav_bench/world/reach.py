"""Which places the robot can drive to from a start, on the global planner's grid: the check
the loader and the PEDSIM importer make so that an unreachable goal is named at load time, not
found deep inside a run."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from crowdnav_bench.world.grid import OccupancyGrid
from crowdnav_bench.world.schema import Extent, Point

ROBOT_RADIUS = 0.2  # m, clearance required around the robot start and every route goal
REACH_RESOLUTION = 0.1  # m, the global planner's grid: a goal it cannot reach is an error here
_SNAP = 0.5  # m, how far the global planner moves a start or goal onto its free grid


def reachable(geometry, extent: Extent, start: Point, points: np.ndarray) -> np.ndarray:
    """Whether the robot can drive from `start` to each point (N, 2) among the static shapes."""
    grid = OccupancyGrid.from_geometry(geometry, extent, REACH_RESOLUTION)
    free = ~grid.inflated(ROBOT_RADIUS)
    labels, _ = ndimage.label(free)
    # The planner snaps a point that the grid's one-cell rounding puts just inside the
    # inflation to the nearest free cell; do the same before comparing components.
    dist, nearest = ndimage.distance_transform_edt(~free, return_indices=True)
    cells = grid.to_cell(np.vstack([np.reshape(start, (1, 2)), np.reshape(points, (-1, 2))]))
    rows, cols = cells[:, 0], cells[:, 1]
    label = labels[nearest[0, rows, cols], nearest[1, rows, cols]]
    label = np.where(dist[rows, cols] * grid.resolution <= _SNAP, label, 0)
    return (label[1:] != 0) & (label[1:] == label[0])
