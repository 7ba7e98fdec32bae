"""Pedestrian tracks from the scan alone: perception.mode ``from_scan`` (docs/perception.md).

What a robot running a leg tracker has: the scan the observation holds, its own pose, and its
prior map. No ground truth is read. Per observation:

1. **Points.** Every beam that hit something (range below ``range_max``) becomes a world point
   (beam angles from `crowdnav_bench.fpmath`, the same bits on every CPU).
2. **Map filter.** Points within ``map_margin`` of the prior map's walls and obstacles (an
   occupancy grid's distance, 0.05 m cells, `OccupancyGrid.from_world`) are the map, not people.
   Unmapped obstacles of a changed map stay in: they become false detections, as on a robot.
3. **Clusters.** Consecutive remaining beams whose points lie within ``cluster_distance`` of each
   other form a cluster (leg_tracker's Euclidean clustering); a cluster of at least
   ``min_beams`` points spanning at most ``max_width`` is a detection.
4. **Centre.** A person is a disc of the crowd's radius r: the detection's centre lies r beyond
   the cluster's nearest point, along the bearing of its middle beam.
5. **Tracking.** Tracks are predicted at their velocity to the frame's time and matched to
   detections greedily, nearest pair first, within ``switch_radius`` (leg_detector's
   ``max_track_jump``); an unmatched detection starts a track, a track unmatched for longer than
   ``track_gap`` is dropped. Velocities are fitted to a track's last ``velocity_window``
   centres (`perception.fitted_velocity`). Only tracks matched in this frame are reported.

Deterministic without randomness of its own: the scan's noise, if any (``lidar.noise_std``), is
the env's.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from crowdnav_bench.fpmath import sincos_array
from crowdnav_bench.sim.config import LidarConfig, PerceptionConfig
from crowdnav_bench.sim.perception import fitted_velocity, robot_frame
from crowdnav_bench.world.grid import OccupancyGrid
from crowdnav_bench.world.schema import World


@functools.lru_cache(maxsize=8)
def prior_map(world: World) -> OccupancyGrid:
    """The robot's map: the world's mapped walls and obstacles (never the unmapped ones)."""
    return OccupancyGrid.from_world(world, resolution=0.05, include_unmapped=False)


class ScanTracker:
    """Detections clustered from the scan and a nearest-neighbour tracker over them."""

    def __init__(
        self, cfg: PerceptionConfig, lidar: LidarConfig, world: World, person_radius: float,
        tracking_radius: float, max_tracked: int,
    ):  # fmt: skip
        self.cfg, self.lidar = cfg, lidar
        self.grid = prior_map(world)
        self.person_radius = float(person_radius)
        self.radius, self.max_tracked = float(tracking_radius), int(max_tracked)
        self.angles = lidar.angle_min + np.arange(lidar.num_beams) * lidar.angle_increment
        self.rng = None  # no randomness of its own (the env's reset hands none)
        self.reset()

    def reset(self, rng=None) -> None:
        """Forget every track."""
        self.tracks: dict[int, dict] = {}  # id -> {"past": [(t, x, y)], "seen": t, "vel": (vx, vy)}
        self.next_id = 0
        self.time: float | None = None
        self.ids = np.full(self.max_tracked, -1, dtype=np.int64)
        self.detected = 0
        self._last: tuple[np.ndarray, np.ndarray] | None = None

    def detect(self, robot: tuple[float, float, float], ranges: np.ndarray) -> np.ndarray:
        """(N, 2) world centres of the person-like clusters of one scan, in beam order."""
        cfg, x, y, yaw = self.cfg, *robot
        r = np.asarray(ranges, dtype=np.float64)
        s, c = sincos_array(self.angles + yaw)
        px, py = x + r * c, y + r * s
        hit = r < self.lidar.range_max
        if hit.any():
            off_map = self.grid.clearance_at(np.stack([px, py], axis=1)) > cfg.map_margin
            keep = hit & off_map
        else:
            keep = hit
        centres = []
        start = None
        gap2 = cfg.cluster_distance * cfg.cluster_distance
        for i in range(len(r) + 1):
            joins = i < len(r) and keep[i] and start is not None and keep[i - 1]
            if joins:
                ex, ey = float(px[i] - px[i - 1]), float(py[i] - py[i - 1])
                joins = ex * ex + ey * ey <= gap2
            if joins:
                continue
            if start is not None:  # the cluster start .. i - 1 ends here
                centre = self._centre(start, i - 1, r, px, py, c, s, x, y)
                if centre is not None:
                    centres.append(centre)
            start = i if i < len(r) and keep[i] else None
        return np.array(centres, dtype=np.float64).reshape(-1, 2)

    def _centre(self, i0, i1, r, px, py, c, s, x, y):
        cfg = self.cfg
        if i1 - i0 + 1 < cfg.min_beams:
            return None
        if math.hypot(px[i1] - px[i0], py[i1] - py[i0]) > cfg.max_width:
            return None
        mid = (i0 + i1) // 2
        reach = float(r[i0 : i1 + 1].min()) + self.person_radius
        return (x + reach * float(c[mid]), y + reach * float(s[mid]))

    def observe(self, time: float, robot: tuple[float, float, float], ranges: np.ndarray):
        """Tracks [x, y, vx, vy] in the robot frame and their mask from one scan; `ids` holds
        each row's track id. A second call at the same time returns the same tracks."""
        if self.time is not None and time == self.time and self._last is not None:
            return self._last[0].copy(), self._last[1].copy()
        detections = self.detect(robot, ranges)
        gap = self.cfg.track_gap + 1e-9
        for tid in [t for t, tr in self.tracks.items() if time - tr["seen"] > gap]:
            del self.tracks[tid]  # unseen for longer than the gap: its person gets a new one
        matched = self._associate(detections, time)
        rows = []
        for k, (dx, dy) in enumerate(detections.tolist()):
            tid = matched.get(k)
            if tid is None:
                tid, self.next_id = self.next_id, self.next_id + 1
                self.tracks[tid] = {"past": [], "seen": time, "vel": (0.0, 0.0)}
            track = self.tracks[tid]
            track["past"].append((time, dx, dy))
            del track["past"][: -self.cfg.velocity_window]
            track["seen"], track["vel"] = time, fitted_velocity(track["past"])
            rows.append((tid, dx, dy, *track["vel"]))
        self.time, self.detected = time, len(rows)
        tracks, mask, self.ids = robot_frame(rows, robot[0], robot[1], robot[2], self.radius,
                                             self.max_tracked)  # fmt: skip
        self._last = (tracks.copy(), mask.copy())
        return tracks, mask

    def _associate(self, detections: np.ndarray, time: float) -> dict[int, int]:
        """Detection index -> track id: nearest predicted track first, within the gate."""
        pairs = []
        for tid, tr in self.tracks.items():
            lt, lx, ly = tr["past"][-1]
            qx, qy = lx + tr["vel"][0] * (time - lt), ly + tr["vel"][1] * (time - lt)
            for k, (dx, dy) in enumerate(detections.tolist()):
                d = math.hypot(dx - qx, dy - qy)
                if d <= self.cfg.switch_radius:
                    pairs.append((d, tid, k))
        pairs.sort()
        matched: dict[int, int] = {}
        used: set[int] = set()
        for _, tid, k in pairs:
            if k not in matched and tid not in used:
                matched[k] = tid
                used.add(tid)
        return matched
