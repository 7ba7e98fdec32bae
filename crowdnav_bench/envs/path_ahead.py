"""Bookkeeping of the global path: which part of it is still ahead of the robot."""

from __future__ import annotations

import math

import numpy as np

from crowdnav_bench.sim.global_planner import resample


class PathAhead:
    """A global path resampled every `spacing` metres, consumed as the robot moves along it.

    The robot's progress index only moves forward and is searched in a short window ahead of the
    last one, so a path that doubles back near itself is never skipped.
    """

    def __init__(self, path: np.ndarray, spacing: float, num_points: int, window: float = 3.0):
        self.points = resample(path, spacing)
        self.spacing = spacing
        self.num_points = num_points
        self._window = max(2, int(math.ceil(window / spacing)))
        self.index = 0

    def update(self, x: float, y: float) -> None:
        hi = min(len(self.points), self.index + self._window)
        seg = self.points[self.index : hi]
        d = np.hypot(seg[:, 0] - x, seg[:, 1] - y)
        self.index += int(np.argmin(d))

    def ahead_world(self) -> np.ndarray:
        """(num_points, 2) next points in the world frame; the end point repeats past the goal."""
        idx = np.minimum(np.arange(self.index, self.index + self.num_points), len(self.points) - 1)
        return self.points[idx]

    def ahead_robot(self, x: float, y: float, yaw: float) -> np.ndarray:
        c, s = math.cos(yaw), math.sin(yaw)
        rel = self.ahead_world() - (x, y)
        return np.stack([c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1]], axis=1)
