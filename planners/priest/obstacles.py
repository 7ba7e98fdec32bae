"""Obstacle preprocessing for PRIEST: scan -> static points, tracks -> extrapolated discs.

The projection needs, for every trajectory point, the offset to each obstacle it penetrates.
Static obstacles go through a nearest-point lookup grid so that a query costs O(samples x steps)
instead of O(samples x steps x points); the few pedestrians are culled exactly with bounding
boxes. The per-query work (grid lookup, ellipse push, pair culling) runs in the numba kernels of
``kernels.py``, one sample at a time, without fastmath: the same inputs give the same bits, and a
sample's result never depends on the rest of the batch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt

from crowdnav_bench import fpmath

from . import kernels

SCAN_FOV = 1.5 * np.pi


def downsample_scan(
    scan: np.ndarray, max_points: int = 100, max_range: float = 6.0, range_min: float = 0.1
) -> np.ndarray:
    """At most ``max_points`` static points (S, 2) in the robot frame.

    The beams are cut into ``max_points`` equal angular sectors and each keeps its closest hit:
    the nearest return is the one that can block the robot, so the reduction stays conservative.
    Readings below ``range_min`` (invalid) or beyond ``max_range`` (unreachable in one horizon)
    are dropped.
    """
    ranges = np.asarray(scan, dtype=np.float64).ravel()
    n = ranges.size
    if n == 0 or max_points == 0:
        return np.zeros((0, 2))
    angles = -0.5 * SCAN_FOV + np.arange(n) * (SCAN_FOV / n)
    valid = np.isfinite(ranges) & (ranges >= range_min) & (ranges < max_range)
    r = np.where(valid, ranges, np.inf)
    sectors = min(max_points, n)
    sector = np.arange(n) * sectors // n  # 10 or 11 beams each for 1080 beams, 100 sectors
    starts = np.searchsorted(sector, np.arange(sectors))
    rmin = np.minimum.reduceat(r, starts)
    candidates = np.flatnonzero(r == rmin[sector])
    _, first = np.unique(sector[candidates], return_index=True)  # first minimum per sector
    idx = candidates[first]
    idx = idx[np.isfinite(r[idx])]
    sin, cos = fpmath.sincos_array(angles[idx])  # not numpy's/libm's CPU-specific sin, cos
    return np.stack([r[idx] * cos, r[idx] * sin], axis=1)


def nearest_pedestrians(
    pedestrians: np.ndarray, mask: np.ndarray | None, max_count: int = 10
) -> np.ndarray:
    """Valid pedestrian rows (K, 4) [x, y, vx, vy], the ``max_count`` nearest."""
    peds = np.asarray(pedestrians, dtype=np.float64).reshape(-1, 4)
    if mask is not None:
        peds = peds[np.asarray(mask).ravel()[: len(peds)] > 0.5]
    peds = peds[np.all(np.isfinite(peds), axis=1)]
    order = np.argsort(np.hypot(peds[:, 0], peds[:, 1]), kind="stable")
    return peds[order[:max_count]]


class StaticGrid:
    """Nearest static point for any query position, looked up on a square grid.

    Every cell stores the coordinates of the static point closest to its centre (a feature
    transform of the rasterised points). A query then costs two gathers; the penetration itself
    is computed exactly against that point, so the only approximation is which point is chosen.
    """

    def __init__(self, points: np.ndarray, extent: float, resolution: float) -> None:
        self.points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        self.extent = extent
        self.inv_res = 1.0 / resolution
        self.size = int(np.ceil(2.0 * extent / resolution))
        self.ox: np.ndarray | None = None
        self.oy: np.ndarray | None = None
        cells = np.floor((self.points + extent) * self.inv_res).astype(np.intp)
        inside = np.all((cells >= 0) & (cells < self.size), axis=1)
        if not inside.any():
            return
        owner = np.full((self.size, self.size), -1, dtype=np.intp)
        owner[cells[inside, 1], cells[inside, 0]] = np.flatnonzero(inside)
        _, (iy, ix) = distance_transform_edt(owner < 0, return_indices=True)
        nearest = owner[iy, ix].ravel()
        self.ox = self.points[nearest, 0]
        self.oy = self.points[nearest, 1]

    @property
    def empty(self) -> bool:
        return self.ox is None

    def lookup(self, px: np.ndarray, py: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Coordinates of the (grid-)nearest static point for each query; positions clip to the
        grid border, where the stored points are still the right neighbours for near misses."""
        top = self.size - 1
        ix = np.clip((px + self.extent) * self.inv_res, 0, top).astype(np.intp)
        iy = np.clip((py + self.extent) * self.inv_res, 0, top).astype(np.intp)
        flat = iy * self.size + ix
        return self.ox[flat], self.oy[flat]


@dataclass
class ObstacleField:
    """Static points (via a grid) and pedestrians extrapolated over the horizon times.

    Pedestrian pairs are culled exactly: time is cut into windows of ``WINDOW`` steps, and a
    (sample, pedestrian, window) triple is evaluated only if the sample's bounding box over the
    window, inflated by the ellipse axis, meets the pedestrian's. A point can only be inside an
    ellipse if both coordinates are within one axis length, so the result equals the dense sum.
    """

    WINDOW = 5

    grid: StaticGrid
    static_axis: float
    dyn_x: np.ndarray  # (M, T) pedestrian x at each trajectory time
    dyn_y: np.ndarray  # (M, T)
    dynamic_axis: float

    def __post_init__(self) -> None:
        self.dyn_x = np.ascontiguousarray(self.dyn_x, dtype=np.float64)
        self.dyn_y = np.ascontiguousarray(self.dyn_y, dtype=np.float64)
        M, T = self.dyn_x.shape
        self.num_windows = -(-T // self.WINDOW)
        starts = np.arange(0, T, self.WINDOW)
        box = np.empty((self.num_windows, 4, M))  # (W, 4, M): the kernels' inner loop is over M
        if M:
            box[:, 0] = np.minimum.reduceat(self.dyn_x, starts, axis=1).T
            box[:, 1] = np.maximum.reduceat(self.dyn_x, starts, axis=1).T
            box[:, 2] = np.minimum.reduceat(self.dyn_y, starts, axis=1).T
            box[:, 3] = np.maximum.reduceat(self.dyn_y, starts, axis=1).T
        g = self.grid
        empty = np.zeros(0)
        # Everything the kernels need, in the order of their trailing parameters (built once:
        # the field is not meant to be changed after construction).
        self.kernel_args = (
            empty if g.empty else g.ox,
            empty if g.empty else g.oy,
            float(g.extent),
            float(g.inv_res),
            0 if g.empty else int(g.size),
            float(self.static_axis),
            self.dyn_x,
            self.dyn_y,
            box,
            float(self.dynamic_axis),
            self.WINDOW,
        )

    @classmethod
    def build(
        cls,
        static_points: np.ndarray,
        pedestrians: np.ndarray,
        times: np.ndarray,
        static_axis: float,
        dynamic_axis: float,
        extent: float = 7.0,
        resolution: float = 0.1,
    ) -> ObstacleField:
        peds = np.asarray(pedestrians, dtype=np.float64).reshape(-1, 4)
        # Constant-velocity extrapolation in the (frozen) robot frame of the planning instant.
        dyn_x = peds[:, :1] + peds[:, 2:3] * times[None, :]
        dyn_y = peds[:, 1:2] + peds[:, 3:4] * times[None, :]
        return cls.from_tracks(
            static_points, dyn_x, dyn_y, static_axis, dynamic_axis, extent, resolution
        )

    @classmethod
    def from_tracks(
        cls,
        static_points: np.ndarray,
        dyn_x: np.ndarray,
        dyn_y: np.ndarray,
        static_axis: float,
        dynamic_axis: float,
        extent: float = 7.0,
        resolution: float = 0.1,
    ) -> ObstacleField:
        """Like `build`, with the pedestrians' predicted positions (M, T) at the trajectory
        times given directly (robot frame of the planning instant) instead of extrapolated."""
        dyn_x = np.asarray(dyn_x, dtype=np.float64)
        dyn_y = np.asarray(dyn_y, dtype=np.float64)
        if dyn_x.ndim != 2 or dyn_x.shape != dyn_y.shape:
            raise ValueError(f"dyn_x {dyn_x.shape} and dyn_y {dyn_y.shape}: expected (M, T) each")
        grid = StaticGrid(static_points, extent, resolution)
        return cls(grid, static_axis, dyn_x, dyn_y, dynamic_axis)

    @classmethod
    def empty(cls, times: np.ndarray) -> ObstacleField:
        """No obstacles at all (the projection then only enforces the speed/acceleration bounds)."""
        none = np.zeros((0, 4))
        return cls.build(np.zeros((0, 2)), none, np.asarray(times, dtype=np.float64), 1.0, 1.0)

    @property
    def num_dynamic(self) -> int:
        return self.dyn_x.shape[0]

    @property
    def num_steps(self) -> int:
        return self.dyn_x.shape[1]

    def check_steps(self, num_steps: int) -> None:
        """The kernels index the pedestrian tracks by time step without bounds checks."""
        if num_steps != self.num_steps:
            raise ValueError(f"{num_steps} time steps, but the field has {self.num_steps}")

    def _points(self, px: np.ndarray, py: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        px = np.ascontiguousarray(np.atleast_2d(px), dtype=np.float64)
        py = np.ascontiguousarray(np.atleast_2d(py), dtype=np.float64)
        if px.shape != py.shape:
            raise ValueError(f"px {px.shape} and py {py.shape} differ")
        self.check_steps(px.shape[1])
        return px, py

    def new_pairs(self, num_samples: int) -> np.ndarray:
        """A candidate array in the kernels' layout (N, W, M), all False, for them to fill."""
        return np.zeros((num_samples, self.num_windows, self.num_dynamic), dtype=np.bool_)

    def dynamic_pairs(self, px: np.ndarray, py: np.ndarray, reach: float) -> np.ndarray:
        """Candidates (N, M, W): can sample n be closer than ``reach`` to pedestrian m in both
        coordinates during time window w? Each sample's candidates depend on that sample alone."""
        px, py = self._points(px, py)
        hit = self.new_pairs(px.shape[0])
        args = self.kernel_args
        kernels.search_pairs(px, py, hit, float(reach), args[8], args[10])
        return np.ascontiguousarray(hit.transpose(0, 2, 1))

    def corrections(
        self, px: np.ndarray, py: np.ndarray, pairs: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Polar-form update for points (N, T): each penetrated ellipse contributes the move
        x_o + a d cos(alpha) - x with alpha = atan2 of the offset and d = max(1, |offset| / a),
        written without trigonometry as offset * (max(a / |offset|, 1) - 1). Obstacles with d > 1
        contribute exactly zero, so they need not be summed. ``pairs`` may pass candidates from
        ``dynamic_pairs`` found earlier with some slack (see Projector.project)."""
        px, py = self._points(px, py)
        cx = np.empty_like(px)
        cy = np.empty_like(py)
        search = pairs is None
        if search:
            hit = self.new_pairs(px.shape[0])
        else:
            expected = (px.shape[0], self.num_dynamic, self.num_windows)
            if np.shape(pairs) != expected:
                raise ValueError(f"pairs has shape {np.shape(pairs)}, expected {expected}")
            hit = np.ascontiguousarray(np.transpose(pairs, (0, 2, 1)), np.bool_)
        reach = float(self.dynamic_axis)
        kernels.corrections(px, py, cx, cy, hit, search, reach, *self.kernel_args)
        return cx, cy

    def clearance(self, px: np.ndarray, py: np.ndarray, cap: float = np.inf) -> np.ndarray:
        """Signed distance (N, T) to the nearest ellipse boundary (< 0 inside), clipped to
        ``cap``: pedestrians farther than that are culled, so a finite cap is much cheaper."""
        px, py = self._points(px, py)
        out = np.empty_like(px)
        hit = self.new_pairs(px.shape[0])
        kernels.clearance(px, py, out, hit, float(cap), *self.kernel_args)
        return out
