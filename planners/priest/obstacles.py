"""Obstacle preprocessing for PRIEST: scan -> static points, tracks -> extrapolated discs.

The projection needs, for every trajectory point, the offset to each obstacle it penetrates.
Static obstacles go through a nearest-point lookup grid so that a query costs O(samples x steps)
instead of O(samples x steps x points); the few pedestrians are handled densely.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt

SCAN_FOV = 1.5 * np.pi
_EPS = 1e-9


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
    return np.stack([r[idx] * np.cos(angles[idx]), r[idx] * np.sin(angles[idx])], axis=1)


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


def _norm(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """sqrt(dx^2 + dy^2); several times faster than np.hypot, which guards against overflow."""
    out = dx * dx
    out += dy * dy
    return np.sqrt(out, out=out)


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
        T = self.dyn_x.shape[1]
        self._starts = np.arange(0, T, self.WINDOW)
        self._box = self._window_boxes(self.dyn_x, self.dyn_y)  # 4 x (M, W)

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
        grid = StaticGrid(static_points, extent, resolution)
        return cls(grid, static_axis, dyn_x, dyn_y, dynamic_axis)

    @property
    def num_dynamic(self) -> int:
        return self.dyn_x.shape[0]

    def _window_boxes(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
        s = self._starts
        return (
            np.minimum.reduceat(x, s, axis=1),
            np.maximum.reduceat(x, s, axis=1),
            np.minimum.reduceat(y, s, axis=1),
            np.maximum.reduceat(y, s, axis=1),
        )

    def dynamic_pairs(
        self, px: np.ndarray, py: np.ndarray, reach: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Flat indices into (N, T) and (M, T) of the point/pedestrian pairs that can be closer
        than ``reach`` in both coordinates. Each sample's pairs depend on that sample alone."""
        x0, x1, y0, y1 = self._window_boxes(px, py)
        m0, m1, n0, n1 = self._box
        hit = (x0[:, None] < m1[None] + reach) & (x1[:, None] > m0[None] - reach)
        hit &= (y0[:, None] < n1[None] + reach) & (y1[:, None] > n0[None] - reach)
        n, m, w = np.nonzero(hit)
        T = px.shape[1]
        t = self._starts[w][:, None] + np.arange(self.WINDOW)[None]
        valid = t < T
        t_flat = t[valid]
        rep = valid.sum(axis=1)
        return np.repeat(n * T, rep) + t_flat, np.repeat(m * T, rep) + t_flat

    def corrections(
        self,
        px: np.ndarray,
        py: np.ndarray,
        pairs: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Polar-form update for points (N, T): each penetrated ellipse contributes the move
        x_o + a d cos(alpha) - x with alpha = atan2 of the offset and d = max(1, |offset| / a),
        written without trigonometry as offset * (max(a / |offset|, 1) - 1). Obstacles with d > 1
        contribute exactly zero, so they need not be summed. ``pairs`` may pass candidate
        pedestrian pairs found earlier with some slack (see Projector.project)."""
        cx = np.zeros_like(px)
        cy = np.zeros_like(py)
        if not self.grid.empty:
            ox, oy = self.grid.lookup(px, py)
            dx, dy = px - ox, py - oy
            f = self.static_axis / np.maximum(_norm(dx, dy), _EPS) - 1.0
            np.maximum(f, 0.0, out=f)
            cx += dx * f
            cy += dy * f
        if self.num_dynamic:
            ip, io = self.dynamic_pairs(px, py, self.dynamic_axis) if pairs is None else pairs
            if ip.size:
                dx = px.ravel()[ip] - self.dyn_x.ravel()[io]
                dy = py.ravel()[ip] - self.dyn_y.ravel()[io]
                f = self.dynamic_axis / np.maximum(_norm(dx, dy), _EPS) - 1.0
                np.maximum(f, 0.0, out=f)
                size = px.size
                cx += np.bincount(ip, dx * f, minlength=size).reshape(px.shape)
                cy += np.bincount(ip, dy * f, minlength=size).reshape(px.shape)
        return cx, cy

    def clearance(self, px: np.ndarray, py: np.ndarray, cap: float = np.inf) -> np.ndarray:
        """Signed distance (N, T) to the nearest ellipse boundary (< 0 inside), clipped to
        ``cap``: pedestrians farther than that are culled, so a finite cap is much cheaper."""
        out = np.full(px.shape, cap)
        if not self.grid.empty:
            ox, oy = self.grid.lookup(px, py)
            np.minimum(out, _norm(px - ox, py - oy) - self.static_axis, out=out)
        if self.num_dynamic:
            ip, io = self.dynamic_pairs(px, py, self.dynamic_axis + cap)
            if ip.size:
                dx = px.ravel()[ip] - self.dyn_x.ravel()[io]
                dy = py.ravel()[ip] - self.dyn_y.ravel()[io]
                flat = out.ravel()
                np.minimum.at(flat, ip, _norm(dx, dy) - self.dynamic_axis)
        return out
