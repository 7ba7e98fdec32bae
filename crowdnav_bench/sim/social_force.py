"""The pedestrians' social-force model (Moussaid-Helbing 2009, as parameterised in PEDSIM).

Each physics substep every pedestrian i gets an acceleration

    a_i = f_desired * (v0_i e_i - v_i) / tau                  (walk toward the waypoint)
        + f_social  * sum_j F_interaction(i, j)               (other pedestrians and the robot)
        + f_obstacle * exp(-(d_i - r_o) / sigma) n_i          (closest static surface only)

(d_i: distance from the centre to that surface; r_o: ``obstacle_radius``, PEDSIM's agent radius
of 0.35 m, which enters only this term) and its velocity becomes v_i + a_i dt, capped at its
desired speed v0_i. pymunk then integrates
the positions and resolves contacts, so no pedestrian ever passes through a wall.

How people treat the robot is the crowd's reaction level (`REACTIONS`, CrowdConfig's
``robot_reaction``; docs/evaluator.md has the measured table that chose the default):

* ``invisible``: the robot is not in the model at all (CrowdNav's invisible-robot setting).
* ``pedsim``: the robot is one more agent in F_interaction, at half its real distance (PEDSIM).
* ``attentive``: ``pedsim``, and nobody walks into the robot: within ``robot_yield_distance`` of
  its disc, the part of a pedestrian's new velocity that points at the robot shrinks in
  proportion to the gap (to zero at contact), and the obstacle term pushes people off its
  surface with the short decay length ``robot_keep_off`` (0.05 m instead of a wall's 0.2 m), so
  that those squeezed against it by others come free. Nobody jumps out of its way, so a parked
  robot is left alone while a robot that drives into people still touches them.
* ``wall``: the robot's disc repels like a wall (the obstacle term, measured from its surface)
  and is no agent: people keep clear even of a robot that drives at them.

The kernel is compiled with numba (no fastmath, so no fused multiply-adds, no parallelism:
results are bit-identical from run to run and process to process) and takes exp and atan2 from
`crowdnav_bench.fpmath`, not libm, whose variants differ per CPU (issue 19). Static edges are
looked up through a uniform grid whose cells list the edges within the obstacle cut-off, so the
cost does not grow with the world size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from crowdnav_bench.fpmath import atan2 as fp_atan2
from crowdnav_bench.fpmath import atan2_into, exp_into
from crowdnav_bench.fpmath import exp as fp_exp
from crowdnav_bench.sim.config import CrowdConfig
from crowdnav_bench.world.geometry import StaticGeometry


@dataclass(frozen=True)
class EdgeGrid:
    """Static edges bucketed in square cells; a cell lists edges within `reach` of it."""

    origin: np.ndarray  # (2,) world coordinates of cell (0, 0)'s corner
    cell_size: float
    shape: tuple[int, int]  # (nx, ny)
    starts: np.ndarray  # (nx*ny + 1,) CSR offsets into `indices`
    indices: np.ndarray  # edge ids
    edges: np.ndarray  # (E, 4)
    discs: np.ndarray  # (D, 3)

    @classmethod
    def build(
        cls, geometry: StaticGeometry, bounds: tuple[float, float, float, float], reach: float
    ) -> EdgeGrid:
        cell = 1.0
        xmin, xmax, ymin, ymax = bounds
        origin = np.array([xmin - reach, ymin - reach])
        nx = int(math.ceil((xmax - xmin + 2 * reach) / cell))
        ny = int(math.ceil((ymax - ymin + 2 * reach) / cell))
        edges = np.ascontiguousarray(geometry.edges, dtype=np.float64)
        ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
        centres = origin + (np.stack([ix.ravel(), iy.ravel()], axis=1) + 0.5) * cell
        near = _point_segment_distance(centres, edges) <= reach + cell * math.sqrt(0.5)
        counts = near.sum(axis=1)
        starts = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        indices = np.nonzero(near)[1].astype(np.int64)  # row-major: grouped by cell
        return cls(
            origin=origin,
            cell_size=cell,
            shape=(nx, ny),
            starts=starts,
            indices=indices,
            edges=edges,
            discs=np.ascontiguousarray(geometry.discs, dtype=np.float64),
        )


def _point_segment_distance(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(N, E) distances, in chunks to keep memory small for large worlds."""
    out = np.empty((len(points), len(edges)))
    a, b = edges[:, :2], edges[:, 2:]
    ab = b - a
    denom = np.maximum((ab * ab).sum(1), 1e-12)
    for s in range(0, len(points), 512):
        p = points[s : s + 512, None, :]
        t = np.clip(((p - a) * ab).sum(-1) / denom, 0.0, 1.0)
        out[s : s + 512] = np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)
    return out


def crowd_params(cfg: CrowdConfig) -> np.ndarray:
    """The model's constants packed for the kernel (order fixed by `_P_*` below)."""
    return np.array(
        [
            cfg.force_desired,
            cfg.force_social,
            cfg.force_obstacle,
            cfg.obstacle_sigma,
            cfg.lambda_importance,
            cfg.gamma,
            cfg.n,
            cfg.n_prime,
            cfg.neighbour_cutoff,
            cfg.relaxation_time,
            cfg.radius,
            cfg.robot_distance_scale,
            cfg.obstacle_cutoff,
            cfg.interaction_threshold,
            cfg.robot_yield_distance,
            cfg.robot_keep_off,
            cfg.obstacle_radius,
        ],
        dtype=np.float64,
    )


@numba.njit(cache=True)
def _interaction(dx, dy, dist, vdx, vdy, lam, gamma, n, n_prime, skip_ratio):
    """Moussaid-Helbing force on an agent from a neighbour at offset (dx, dy) (toward it)."""
    ex, ey = dx / dist, dy / dist
    ix, iy = lam * vdx + ex, lam * vdy + ey
    length = math.sqrt(ix * ix + iy * iy)
    if length < 1e-12:
        return 0.0, 0.0
    b = gamma * length
    if dist > skip_ratio * b:  # exp(-dist / b) below the threshold: no measurable push
        return 0.0, 0.0
    ix, iy = ix / length, iy / length
    theta = fp_atan2(ix * ey - iy * ex, ix * ex + iy * ey)
    sign = 0.0 if theta == 0.0 else (1.0 if theta > 0.0 else -1.0)
    amount_v = -fp_exp(-dist / b - (n_prime * b * theta) ** 2)
    amount_a = -sign * fp_exp(-dist / b - (n * b * theta) ** 2)
    # velocity part along the interaction direction, angular part along its left normal
    return amount_v * ix - amount_a * iy, amount_v * iy + amount_a * ix


@numba.njit(cache=True)
def _pair_forces(pos, vel, cutoff, lam, gamma, n, n_prime, skip_ratio, pair):
    """pair[i, j] (j > i): `_interaction`'s force on i from j, the same operations on the same
    values, in passes: the geometry pass keeps the pairs that interact, then every atan2, then
    every exp, through fpmath's array versions (the scalar functions' bits, vectorised across
    pairs: one pair's atan2 or exp is a long chain of dependent multiply-adds)."""
    count = pos.shape[0]
    m = count * (count - 1) // 2
    rows = np.empty(m, dtype=np.int64)
    cols = np.empty(m, dtype=np.int64)
    unit = np.empty((m, 2))
    dists = np.empty(m)
    bs = np.empty(m)
    sin_arg = np.empty(m)
    cos_arg = np.empty(m)
    k = 0
    for i in range(count):
        px, py, vx, vy = pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1]
        for j in range(i + 1, count):
            pair[i, j, 0], pair[i, j, 1] = 0.0, 0.0
            dx, dy = pos[j, 0] - px, pos[j, 1] - py
            dist = math.sqrt(dx * dx + dy * dy)
            if dist > cutoff or dist < 1e-9:
                continue
            ex, ey = dx / dist, dy / dist
            ix, iy = lam * (vx - vel[j, 0]) + ex, lam * (vy - vel[j, 1]) + ey
            length = math.sqrt(ix * ix + iy * iy)
            if length < 1e-12:
                continue
            b = gamma * length
            if dist > skip_ratio * b:  # exp(-dist / b) below the threshold: no measurable push
                continue
            ix, iy = ix / length, iy / length
            rows[k], cols[k] = i, j
            unit[k, 0], unit[k, 1] = ix, iy
            dists[k], bs[k] = dist, b
            sin_arg[k], cos_arg[k] = ix * ey - iy * ex, ix * ex + iy * ey
            k += 1
    theta = np.empty(k)
    atan2_into(sin_arg[:k], cos_arg[:k], theta)
    along, across = np.empty(k), np.empty(k)  # exponents of the velocity and angular parts
    for q in range(k):
        dist, b, t = dists[q], bs[q], theta[q]
        along[q] = -dist / b - (n_prime * b * t) ** 2
        across[q] = -dist / b - (n * b * t) ** 2
    exp_into(along, along)
    exp_into(across, across)
    for q in range(k):
        t = theta[q]
        sign = 0.0 if t == 0.0 else (1.0 if t > 0.0 else -1.0)
        amount_v = -along[q]
        amount_a = -sign * across[q]
        ix, iy = unit[q, 0], unit[q, 1]
        i, j = rows[q], cols[q]
        pair[i, j, 0] = amount_v * ix - amount_a * iy
        pair[i, j, 1] = amount_v * iy + amount_a * ix


@numba.njit(cache=True)
def _closest_static(px, py, grid_origin, cell_size, nx, ny, starts, indices, edges, discs):
    """Offset (from the surface to the point) and distance of the nearest static surface."""
    cx = min(max(int((px - grid_origin[0]) / cell_size), 0), nx - 1)
    cy = min(max(int((py - grid_origin[1]) / cell_size), 0), ny - 1)
    cell = cx * ny + cy
    best, bx, by = np.inf, 0.0, 0.0
    for k in range(starts[cell], starts[cell + 1]):
        e = indices[k]
        ax, ay = edges[e, 0], edges[e, 1]
        abx, aby = edges[e, 2] - ax, edges[e, 3] - ay
        denom = abx * abx + aby * aby
        t = 0.0 if denom < 1e-12 else ((px - ax) * abx + (py - ay) * aby) / denom
        t = min(max(t, 0.0), 1.0)
        ox, oy = px - (ax + t * abx), py - (ay + t * aby)
        d = math.sqrt(ox * ox + oy * oy)
        if d < best:
            best, bx, by = d, ox, oy
    for k in range(discs.shape[0]):
        ox, oy = px - discs[k, 0], py - discs[k, 1]
        dc = math.sqrt(ox * ox + oy * oy)
        d = dc - discs[k, 2]
        if d < best and dc > 1e-12:
            best, bx, by = d, ox / dc * d, oy / dc * d
    return bx, by, best


@numba.njit(cache=True)
def social_force_velocities(
    pos, vel, goal_dir, v0, robot_pos, robot_vel, robot_radius, reaction, params, dt,
    grid_origin, cell_size, nx, ny, starts, indices, edges, discs,
):  # fmt: skip
    """New velocities (N, 2) of the pedestrians after one substep of the social-force model;
    ``reaction`` is a code of `REACTIONS`."""
    f_des, f_soc, f_obs, sigma = params[0], params[1], params[2], params[3]
    lam, gamma, n, n_prime = params[4], params[5], params[6], params[7]
    cutoff, tau, radius, robot_scale = params[8], params[9], params[10], params[11]
    obstacle_cutoff = params[12]
    skip = -math.log(params[13])
    yield_distance, keep_off, obstacle_radius = params[14], params[15], params[16]
    as_agent = reaction == 1 or reaction == 2
    count = pos.shape[0]
    out = np.empty_like(vel)
    # pair[i, j] (j > i): the force on i from j, computed once per pair. The force on j from i is
    # its exact negation (every input of `_interaction` flips sign, rounding is symmetric), so row
    # j subtracts it; each person still sums over j = 0, 1, ... in index order, and a pair that
    # does not interact adds an exact zero (sx is never -0.0), so the sums are bit-identical to a
    # full loop.
    pair = np.empty((count, count, 2))
    _pair_forces(pos, vel, cutoff, lam, gamma, n, n_prime, skip, pair)
    for i in range(count):
        px, py, vx, vy = pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1]
        ax = f_des * (v0[i] * goal_dir[i, 0] - vx) / tau
        ay = f_des * (v0[i] * goal_dir[i, 1] - vy) / tau
        sx, sy = 0.0, 0.0
        for j in range(i):
            sx -= pair[j, i, 0]
            sy -= pair[j, i, 1]
        for j in range(i + 1, count):
            sx += pair[i, j, 0]
            sy += pair[i, j, 1]
        rdx, rdy = robot_pos[0] - px, robot_pos[1] - py
        robot_dist = math.sqrt(rdx * rdx + rdy * rdy)
        if as_agent:
            dx, dy, dist = rdx, rdy, robot_dist
            if 1e-9 < dist <= cutoff:
                # The robot counts as a closer agent than it is, so people give it more room.
                fx, fy = _interaction(
                    dx, dy, dist * robot_scale, vx - robot_vel[0], vy - robot_vel[1],
                    lam, gamma, n, n_prime, skip,
                )  # fmt: skip
                sx += fx
                sy += fy
        ax += f_soc * sx
        ay += f_soc * sy
        ox, oy, d = _closest_static(
            px, py, grid_origin, cell_size, nx, ny, starts, indices, edges, discs
        )
        if d < obstacle_cutoff and d > 1e-12:
            amount = f_obs * fp_exp(-(d - obstacle_radius) / sigma) / d
            ax += amount * ox
            ay += amount * oy
        if reaction >= 2 and robot_dist > 1e-9:  # the robot's disc as a wall
            d = robot_dist - robot_radius  # from the pedestrian's centre to the robot's surface
            reach = sigma if reaction == 3 else keep_off  # attentive: a short-range push only
            if d < obstacle_cutoff:
                amount = f_obs * fp_exp(-(d - radius) / reach) / robot_dist
                ax -= amount * rdx
                ay -= amount * rdy
        nvx, nvy = vx + ax * dt, vy + ay * dt
        speed = math.sqrt(nvx * nvx + nvy * nvy)
        if speed > v0[i]:
            nvx, nvy = nvx * v0[i] / speed, nvy * v0[i] / speed
        if reaction == 2 and robot_dist > 1e-9:  # attentive: never step into the robot
            gap = robot_dist - robot_radius - radius
            if gap < yield_distance:
                ex, ey = rdx / robot_dist, rdy / robot_dist
                toward = nvx * ex + nvy * ey
                if toward > 0.0:
                    keep = max(gap, 0.0) / yield_distance
                    nvx -= (1.0 - keep) * toward * ex
                    nvy -= (1.0 - keep) * toward * ey
        out[i, 0], out[i, 1] = nvx, nvy
    return out
