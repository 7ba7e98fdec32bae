"""Where a pedestrian heads: straight at its waypoint when it can see it, around walls otherwise.

PEDSIM steers every agent straight at its current waypoint and lets the obstacle force push it
off walls. In multi-room worlds that leaves people pinned behind walls, so this benchmark adds a
geodesic fallback: for each waypoint, a grid stores whether a pedestrian at the cell can walk
straight to the waypoint without touching a wall and, for cells where it cannot, the descent
direction of the shortest-path distance to it (scikit-image's minimum-cost-path on the world's
grid). In open space the behaviour is exactly PEDSIM's; behind a wall or a corner a pedestrian
walks around it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from skimage.graph import MCP_Geometric

from crowdnav_bench.fpmath import exp as fp_exp
from crowdnav_bench.sim.physics import _point_segment, _segment_distance
from crowdnav_bench.sim.social_force import EdgeGrid, _closest_static


@dataclass(frozen=True)
class NavField:
    origin: np.ndarray  # (2,) corner of cell (0, 0)
    resolution: float
    targets: np.ndarray  # (W, 2) waypoint centres
    visible: np.ndarray  # (W, nx, ny) bool: a pedestrian at the cell centre can walk straight there
    direction: np.ndarray  # (W, nx, ny, 2) unit descent direction; zeros where undefined
    distance: np.ndarray  # (W, nx, ny) cost-weighted path length to the target, metres


@numba.njit(cache=True)
def _clearance(centres, grid_origin, cell_size, nx, ny, starts, indices, edges, discs):
    out = np.empty(centres.shape[0])
    for k in range(centres.shape[0]):
        out[k] = _closest_static(
            centres[k, 0], centres[k, 1], grid_origin, cell_size, nx, ny, starts, indices, edges,
            discs,
        )[2]  # fmt: skip
    return out


@numba.njit(cache=True)
def _line_of_sight(centres, target, edges):
    """For each centre, whether the segment to `target` crosses no static edge."""
    out = np.ones(centres.shape[0], dtype=np.bool_)
    tx, ty = target[0], target[1]
    for k in range(centres.shape[0]):
        px, py = centres[k, 0], centres[k, 1]
        dx, dy = tx - px, ty - py
        lo_x, hi_x = min(px, tx), max(px, tx)
        lo_y, hi_y = min(py, ty), max(py, ty)
        for e in range(edges.shape[0]):
            ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
            if max(ax, bx) < lo_x or min(ax, bx) > hi_x or max(ay, by) < lo_y or min(ay, by) > hi_y:
                continue
            ex, ey = bx - ax, by - ay
            denom = dx * ey - dy * ex
            if abs(denom) < 1e-12:
                continue
            t = ((ax - px) * ey - (ay - py) * ex) / denom
            u = ((ax - px) * dy - (ay - py) * dx) / denom
            if 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0:
                out[k] = False
                break
    return out


@numba.njit(cache=True)
def _clear_walk(centres, target, edges, discs, clearance):
    """For each centre, whether a disc of radius `clearance` can slide straight to `target`:
    the segment keeps `clearance` from every static edge and disc.

    A bare line of sight is not enough: a line that grazes a wall's corner sends the body into
    it, the obstacle force pushes it back, and the pedestrian stays pinned there (found by
    scripts/soak.py in Lobby).
    """
    out = np.ones(centres.shape[0], dtype=np.bool_)
    tx, ty = target[0], target[1]
    for k in range(centres.shape[0]):
        px, py = centres[k, 0], centres[k, 1]
        lo_x, hi_x = min(px, tx) - clearance, max(px, tx) + clearance
        lo_y, hi_y = min(py, ty) - clearance, max(py, ty) + clearance
        for e in range(edges.shape[0]):
            ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
            if max(ax, bx) < lo_x or min(ax, bx) > hi_x or max(ay, by) < lo_y or min(ay, by) > hi_y:
                continue
            if _segment_distance(px, py, tx, ty, ax, ay, bx, by) < clearance:
                out[k] = False
                break
        if out[k]:
            for d in range(discs.shape[0]):
                if (
                    _point_segment(discs[d, 0], discs[d, 1], px, py, tx, ty)
                    < discs[d, 2] + clearance
                ):
                    out[k] = False
                    break
    return out


@numba.njit(cache=True)
def _wall_costs(dist, clearance):
    """1 + 2 exp(-(d - clearance) / 0.3) where d > clearance, inf elsewhere (the CPU-independent
    exp: numpy's float64 exp runs CPU-specific SIMD code, which moved every world's field)."""
    out = np.empty(dist.shape)
    for i in range(dist.shape[0]):
        for j in range(dist.shape[1]):
            d = dist[i, j]
            out[i, j] = 1.0 + 2.0 * fp_exp(-(d - clearance) / 0.3) if d > clearance else np.inf
    return out


def build_navfield(
    grid: EdgeGrid,
    bounds: tuple[float, float, float, float],
    targets: np.ndarray,
    resolution: float,
    clearance: float,
) -> NavField:
    """Line-of-sight flags and geodesic directions toward each target over `bounds`."""
    xmin, xmax, ymin, ymax = bounds
    origin = np.array([xmin, ymin], dtype=float)
    nx = max(1, int(math.ceil((xmax - xmin) / resolution)))
    ny = max(1, int(math.ceil((ymax - ymin) / resolution)))
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    centres = origin + (np.stack([ix.ravel(), iy.ravel()], axis=1) + 0.5) * resolution
    gx, gy = grid.shape
    dist = _clearance(
        centres, grid.origin, grid.cell_size, gx, gy, grid.starts, grid.indices, grid.edges,
        grid.discs,
    ).reshape(nx, ny)  # fmt: skip
    # Free cells cost more near walls so detours keep a body's width off them.
    costs = _wall_costs(dist, clearance)
    targets = np.asarray(targets, dtype=float).reshape(-1, 2)
    visible = np.zeros((len(targets), nx, ny), dtype=bool)
    direction = np.zeros((len(targets), nx, ny, 2))
    distance = np.zeros((len(targets), nx, ny))
    for w, target in enumerate(targets):
        walk = _clear_walk(centres, target, grid.edges, grid.discs, clearance)
        visible[w] = walk.reshape(nx, ny)
        distance[w], direction[w] = _descent(costs, origin, resolution, target)
    return NavField(origin, resolution, targets, visible, direction, distance)


def _descent(costs: np.ndarray, origin: np.ndarray, resolution: float, target):
    """Path distance to `target` (metres) and unit vectors down it, per cell."""
    nx, ny = costs.shape
    cell = np.clip(((np.asarray(target) - origin) / resolution).astype(int), 0, [nx - 1, ny - 1])
    if not np.isfinite(costs[cell[0], cell[1]]):
        # Target hugs a wall: start from the nearest free cell instead.
        free = np.argwhere(np.isfinite(costs))
        if len(free) == 0:
            return np.zeros((nx, ny)), np.zeros((nx, ny, 2))
        cell = free[np.argmin(((free - cell) ** 2).sum(1))]
    cumulative, _ = MCP_Geometric(costs).find_costs([tuple(cell)])
    finite = np.isfinite(cumulative)
    vec = _upwind_descent(cumulative)
    norm = np.linalg.norm(vec, axis=-1, keepdims=True)
    # Walls and unreachable cells: a high plateau of distance, and no direction.
    plateau = (cumulative[finite].max() if finite.any() else 0.0) * 1.5 + 10.0
    filled = np.where(finite, cumulative, plateau)
    return filled * resolution, np.where(norm > 1e-9, vec / np.maximum(norm, 1e-9), 0.0)


def _upwind_descent(cumulative: np.ndarray) -> np.ndarray:
    """Per cell, the negative gradient of the distance field taken toward the lower neighbour
    on each axis, from finite neighbours only (zero on an axis where neither is lower).

    Central differences across a wall mix in the wall's value: beside a wall they point away
    from it rather than along the path, and in a passage two or three cells wide they point
    across it, which left people pinned in gaps (found by scripts/soak.py).
    """
    padded = np.pad(cumulative, 1, constant_values=np.inf)
    centre = padded[1:-1, 1:-1]
    vec = np.zeros((*cumulative.shape, 2))
    for axis, (lower, upper) in enumerate(
        [(padded[:-2, 1:-1], padded[2:, 1:-1]), (padded[1:-1, :-2], padded[1:-1, 2:])]
    ):
        toward_upper = upper < lower
        best = np.where(toward_upper, upper, lower)
        # A tie (a ridge, or walls on both sides) gives this axis no preference.
        downhill = np.isfinite(centre) & (best < centre) & (upper != lower)
        with np.errstate(invalid="ignore"):  # inf - inf in wall cells, masked out
            drop = np.where(downhill, centre - best, 0.0)
        vec[..., axis] = np.where(toward_upper, drop, -drop)
    return vec


@numba.njit(cache=True)
def desired_directions(pos, waypoint_index, targets, origin, resolution, visible, direction):
    """Unit desired direction per pedestrian from its position and current waypoint."""
    n = pos.shape[0]
    nx, ny = visible.shape[1], visible.shape[2]
    out = np.zeros((n, 2))
    for i in range(n):
        w = waypoint_index[i]
        dx, dy = targets[w, 0] - pos[i, 0], targets[w, 1] - pos[i, 1]
        cx = min(max(int((pos[i, 0] - origin[0]) / resolution), 0), nx - 1)
        cy = min(max(int((pos[i, 1] - origin[1]) / resolution), 0), ny - 1)
        dist = math.sqrt(dx * dx + dy * dy)
        fx, fy = direction[w, cx, cy, 0], direction[w, cx, cy, 1]
        if visible[w, cx, cy] or (fx == 0.0 and fy == 0.0):
            if dist > 1e-9:
                out[i, 0], out[i, 1] = dx / dist, dy / dist
        else:
            out[i, 0], out[i, 1] = fx, fy
    return out
