"""A 2D lidar by closed-form ray casting (docs/architecture.md, "One control step").

Instead of testing every beam against every edge, each edge and each disc is turned into the
range of beam indices it can cover (its angular interval seen from the sensor), and only those
beams are intersected with it. The total work is the scene's depth complexity times the beam
count, not beams x edges. Compiled with numba, no fastmath: same inputs, same bits.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from crowdnav_bench.sim.config import LidarConfig

TWO_PI = 2.0 * math.pi


@numba.njit(cache=True)
def _wrap(a):
    return (a + math.pi) % TWO_PI - math.pi


@numba.njit(cache=True)
def _beam_span(a_lo, a_hi, angle_min, inc, num_beams):
    """Beam indices [i0, i1] whose angles lie in [a_lo, a_hi] (sensor frame, unwrapped)."""
    i0 = int(math.ceil((a_lo - angle_min) / inc))
    i1 = int(math.floor((a_hi - angle_min) / inc))
    return max(i0, 0), min(i1, num_beams - 1)


@numba.njit(cache=True)
def _ray_edge(ranges, i0, i1, ox, oy, beams, ax, ay, bx, by):
    ex, ey = bx - ax, by - ay
    for i in range(i0, i1 + 1):
        dx, dy = beams[i, 0], beams[i, 1]
        denom = dx * ey - dy * ex
        if abs(denom) < 1e-12:
            continue
        t = ((ax - ox) * ey - (ay - oy) * ex) / denom
        u = ((ax - ox) * dy - (ay - oy) * dx) / denom
        if t > 0.0 and -1e-9 <= u <= 1.0 + 1e-9 and t < ranges[i]:
            ranges[i] = t


@numba.njit(cache=True)
def _ray_disc(ranges, i0, i1, ox, oy, beams, cx, cy, r):
    fx, fy = ox - cx, oy - cy
    c = fx * fx + fy * fy - r * r
    for i in range(i0, i1 + 1):
        dx, dy = beams[i, 0], beams[i, 1]
        b = fx * dx + fy * dy
        disc = b * b - c
        if disc < 0.0:
            continue
        t = -b - math.sqrt(disc)
        if t > 0.0 and t < ranges[i]:
            ranges[i] = t


@numba.njit(cache=True)
def _cast_edges(ranges, ox, oy, heading, angle_min, inc, range_max, edges, beams):
    n = ranges.shape[0]
    for e in range(edges.shape[0]):
        ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
        # Polygons are counter-clockwise: an edge whose outside faces away from the sensor is a
        # back face, never the first thing a beam meets.
        if (ox - ax) * (by - ay) - (oy - ay) * (bx - ax) < 0.0:
            continue
        # Cull edges entirely out of range (closest point farther than range_max).
        abx, aby = bx - ax, by - ay
        denom = abx * abx + aby * aby
        t = 0.0 if denom < 1e-12 else ((ox - ax) * abx + (oy - ay) * aby) / denom
        t = min(max(t, 0.0), 1.0)
        qx, qy = ax + t * abx - ox, ay + t * aby - oy
        if qx * qx + qy * qy > range_max * range_max:
            continue
        a1 = _wrap(math.atan2(ay - oy, ax - ox) - heading)
        a2 = _wrap(math.atan2(by - oy, bx - ox) - heading)
        lo, hi = min(a1, a2), max(a1, a2)
        if hi - lo <= math.pi:
            i0, i1 = _beam_span(lo, hi, angle_min, inc, n)
            _ray_edge(ranges, i0, i1, ox, oy, beams, ax, ay, bx, by)
        else:  # the edge spans the back of the sensor: two pieces, [-pi, lo] and [hi, pi]
            i0, i1 = _beam_span(-math.pi, lo, angle_min, inc, n)
            _ray_edge(ranges, i0, i1, ox, oy, beams, ax, ay, bx, by)
            i0, i1 = _beam_span(hi, math.pi, angle_min, inc, n)
            _ray_edge(ranges, i0, i1, ox, oy, beams, ax, ay, bx, by)


@numba.njit(cache=True)
def _cast_discs(ranges, ox, oy, heading, angle_min, inc, range_max, discs, beams):
    n = ranges.shape[0]
    for k in range(discs.shape[0]):
        cx, cy, r = discs[k, 0], discs[k, 1], discs[k, 2]
        dx, dy = cx - ox, cy - oy
        dc = math.sqrt(dx * dx + dy * dy)
        if dc - r > range_max:
            continue
        if dc <= r:  # sensor inside the disc: every beam is blocked at once
            for i in range(n):
                ranges[i] = 0.0
            continue
        mid = _wrap(math.atan2(dy, dx) - heading)
        half = math.asin(r / dc)
        lo, hi = mid - half, mid + half
        for shift in (-TWO_PI, 0.0, TWO_PI):  # intervals may straddle +-pi
            i0, i1 = _beam_span(lo + shift, hi + shift, angle_min, inc, n)
            _ray_disc(ranges, i0, i1, ox, oy, beams, cx, cy, r)


@numba.njit(cache=True)
def cast_scan(pose, edges, discs, agents, agent_radius, sensor_dirs, angle_min, inc, r_min, r_max):
    """Ranges of one scan from `pose` (x, y, yaw) against edges, static discs and agents.

    `sensor_dirs` (num_beams, 2) holds the beams' unit directions in the sensor frame.
    """
    num_beams = sensor_dirs.shape[0]
    ranges = np.full(num_beams, np.inf)
    ox, oy, heading = pose[0], pose[1], pose[2]
    ch, sh = math.cos(heading), math.sin(heading)
    beams = np.empty((num_beams, 2))
    for i in range(num_beams):
        beams[i, 0] = sensor_dirs[i, 0] * ch - sensor_dirs[i, 1] * sh
        beams[i, 1] = sensor_dirs[i, 0] * sh + sensor_dirs[i, 1] * ch
    _cast_edges(ranges, ox, oy, heading, angle_min, inc, r_max, edges, beams)
    _cast_discs(ranges, ox, oy, heading, angle_min, inc, r_max, discs, beams)
    if agents.shape[0]:
        circles = np.empty((agents.shape[0], 3))
        circles[:, 0] = agents[:, 0]
        circles[:, 1] = agents[:, 1]
        circles[:, 2] = agent_radius
        _cast_discs(ranges, ox, oy, heading, angle_min, inc, r_max, circles, beams)
    for i in range(num_beams):
        if ranges[i] > r_max:
            ranges[i] = r_max
        elif ranges[i] < r_min:
            ranges[i] = r_min
    return ranges


@numba.njit(cache=True)
def _ray_disc_hits(ranges, hits, i0, i1, ox, oy, beams, cx, cy, r, k):
    """`_ray_disc`, also writing ``k`` into ``hits`` wherever this disc is the nearest so far."""
    fx, fy = ox - cx, oy - cy
    c = fx * fx + fy * fy - r * r
    for i in range(i0, i1 + 1):
        dx, dy = beams[i, 0], beams[i, 1]
        b = fx * dx + fy * dy
        disc = b * b - c
        if disc < 0.0:
            continue
        t = -b - math.sqrt(disc)
        if t > 0.0 and t < ranges[i]:
            ranges[i] = t
            hits[i] = k


@numba.njit(cache=True)
def cast_scan_hits(
    pose, edges, discs, agents, agent_radius, sensor_dirs, angle_min, inc, r_min, r_max
):  # fmt: skip
    """`cast_scan`, and which agent each beam hit first: (ranges, hits), hits[i] the agent's row
    or -1 (a wall, an obstacle, nothing). The ranges are `cast_scan`'s, operation for operation
    (the same passes in the same order), so they are the same bits."""
    num_beams = sensor_dirs.shape[0]
    ranges = np.full(num_beams, np.inf)
    hits = np.full(num_beams, -1, dtype=np.int64)
    ox, oy, heading = pose[0], pose[1], pose[2]
    ch, sh = math.cos(heading), math.sin(heading)
    beams = np.empty((num_beams, 2))
    for i in range(num_beams):
        beams[i, 0] = sensor_dirs[i, 0] * ch - sensor_dirs[i, 1] * sh
        beams[i, 1] = sensor_dirs[i, 0] * sh + sensor_dirs[i, 1] * ch
    _cast_edges(ranges, ox, oy, heading, angle_min, inc, r_max, edges, beams)
    _cast_discs(ranges, ox, oy, heading, angle_min, inc, r_max, discs, beams)
    n = num_beams
    for k in range(agents.shape[0]):  # `_cast_discs` over the agents, keeping who was hit
        cx, cy, r = agents[k, 0], agents[k, 1], agent_radius
        dx, dy = cx - ox, cy - oy
        dc = math.sqrt(dx * dx + dy * dy)
        if dc - r > r_max:
            continue
        if dc <= r:  # sensor inside the disc: every beam is blocked at once
            for i in range(n):
                ranges[i] = 0.0
                hits[i] = k
            continue
        mid = _wrap(math.atan2(dy, dx) - heading)
        half = math.asin(r / dc)
        lo, hi = mid - half, mid + half
        for shift in (-TWO_PI, 0.0, TWO_PI):
            i0, i1 = _beam_span(lo + shift, hi + shift, angle_min, inc, n)
            _ray_disc_hits(ranges, hits, i0, i1, ox, oy, beams, cx, cy, r, k)
    for i in range(num_beams):
        if ranges[i] > r_max:
            ranges[i] = r_max
            hits[i] = -1
        elif ranges[i] < r_min:
            ranges[i] = r_min
    return ranges, hits


class Lidar:
    """The robot's scanner: `scan(pose, pedestrians)` -> float32 ranges (LaserScan order)."""

    def __init__(self, cfg: LidarConfig, edges: np.ndarray, discs: np.ndarray, agent_radius):
        if cfg.num_beams < 1 or not 0 < cfg.fov <= TWO_PI or not 0 <= cfg.range_min < cfg.range_max:
            raise ValueError(f"invalid lidar settings: {cfg}")
        self.cfg = cfg
        self.edges = np.ascontiguousarray(edges, dtype=np.float64).reshape(-1, 4)
        self.discs = np.ascontiguousarray(discs, dtype=np.float64).reshape(-1, 3)
        self.agent_radius = float(agent_radius)
        self._sensor_dirs = np.stack([np.cos(self.angles), np.sin(self.angles)], axis=1)

    @property
    def angles(self) -> np.ndarray:
        """Beam angles in the sensor frame."""
        return self.cfg.angle_min + np.arange(self.cfg.num_beams) * self.cfg.angle_increment

    def scan(self, pose, agents: np.ndarray, rng: np.random.Generator | None = None):
        cfg = self.cfg
        ranges = cast_scan(
            np.asarray(pose, dtype=np.float64), self.edges, self.discs,
            np.ascontiguousarray(agents, dtype=np.float64).reshape(-1, 2), self.agent_radius,
            self._sensor_dirs, cfg.angle_min, cfg.angle_increment, cfg.range_min, cfg.range_max,
        )  # fmt: skip
        return self._noisy(ranges, rng)

    def scan_hits(self, pose, agents: np.ndarray, rng: np.random.Generator | None = None):
        """`scan`'s ranges (the same values, the same draws from ``rng``) and, per beam, the
        row of the agent it hit first, -1 for anything else (`cast_scan_hits`)."""
        cfg = self.cfg
        ranges, hits = cast_scan_hits(
            np.asarray(pose, dtype=np.float64), self.edges, self.discs,
            np.ascontiguousarray(agents, dtype=np.float64).reshape(-1, 2), self.agent_radius,
            self._sensor_dirs, cfg.angle_min, cfg.angle_increment, cfg.range_min, cfg.range_max,
        )  # fmt: skip
        return self._noisy(ranges, rng), hits

    def _noisy(self, ranges: np.ndarray, rng: np.random.Generator | None) -> np.ndarray:
        cfg = self.cfg
        if cfg.noise_std > 0 and rng is not None:
            hit = ranges < cfg.range_max
            noisy = ranges + rng.normal(0.0, cfg.noise_std, size=ranges.shape)
            ranges = np.where(hit, np.clip(noisy, cfg.range_min, cfg.range_max), ranges)
        return ranges.astype(np.float32)
