"""CrowdSurfer's observation preprocessing: one code path for data collection and planning.

`FeatureBuilder` turns successive env observations into the perception network's inputs:

* ``occupancy`` (100, 100) bool: lidar end points within 5 m, 0.1 m cells, robot at the centre,
  rows along robot-frame x, columns along y;
* ``pedestrians`` (T=5, M=10, 5): the 10 nearest pedestrians at each of the last 5 control steps
  (oldest first), [x, y, vx, vy, valid] expressed in the *current* robot frame; past frames are
  moved into it by dead reckoning of the robot's measured (v, ω), which is what the robot itself
  would know;
* ``heading`` (5,): unit vector to the sub-goal 3 m along the global path, the sub-goal distance
  / 3 m, and the robot's (v, ω / 2).

The expert data pipeline stores exactly these arrays, and the planner feeds them to the networks
through the same `FeatureBuilder`, so training and inference cannot drift apart.

Sines and cosines come from PRIEST's `fpmath` (numpy's and libm's pick CPU-specific code that
differs in the last bit) and the frame changes are written out rather than left to BLAS, so
these features are the same bits on every CPU (issue 19).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from crowdnav_bench.fpmath import sincos, sincos_array
from crowdnav_bench.planners.priest.planner import subgoal_and_reference

MAP_RADIUS = 5.0  # m
MAP_CELL = 0.1  # m
MAP_SIZE = int(round(2 * MAP_RADIUS / MAP_CELL))  # 100 cells per side
HISTORY = 5  # past control steps of pedestrian tracks (T)
NEAREST = 10  # pedestrians per step (M)
PED_FEATURES = 5  # x, y, vx, vy, valid
HEADING_FEATURES = 5
SUBGOAL_DISTANCE = 3.0  # m along the global path, as PRIEST's tracking cost
# Lidar geometry of the env's default sensor (crowdnav_bench.sim.config.LidarConfig).
SCAN_FOV = 1.5 * np.pi


@dataclass
class Features:
    occupancy: np.ndarray  # (MAP_SIZE, MAP_SIZE) bool
    pedestrians: np.ndarray  # (HISTORY, NEAREST, PED_FEATURES) float32
    heading: np.ndarray  # (HEADING_FEATURES,) float32


def occupancy_map(scan: np.ndarray, fov: float = SCAN_FOV) -> np.ndarray:
    """Occupancy grid of the scan's end points within `MAP_RADIUS` (beams spread over ``fov``)."""
    scan = np.nan_to_num(np.asarray(scan, dtype=np.float64), nan=np.inf, posinf=np.inf)
    n = scan.size
    angles = -fov / 2 + np.arange(n) * (fov / max(n, 1))  # the env's beam i, as PRIEST's
    sin, cos = sincos_array(angles)
    x, y = scan * cos, scan * sin
    grid = np.zeros((MAP_SIZE, MAP_SIZE), dtype=bool)
    ok = np.isfinite(scan) & (np.abs(x) < MAP_RADIUS) & (np.abs(y) < MAP_RADIUS)
    rows = np.floor((x[ok] + MAP_RADIUS) / MAP_CELL).astype(np.int64)
    cols = np.floor((y[ok] + MAP_RADIUS) / MAP_CELL).astype(np.int64)
    keep = (rows >= 0) & (rows < MAP_SIZE) & (cols >= 0) & (cols < MAP_SIZE)
    grid[rows[keep], cols[keep]] = True
    return grid


def _nearest(obs: Mapping[str, np.ndarray]) -> np.ndarray:
    """(NEAREST, 4) tracks of the nearest valid pedestrians (rows past the count are NaN)."""
    peds = np.asarray(obs.get("pedestrians", np.zeros((0, 4))), dtype=np.float64).reshape(-1, 4)
    mask = obs.get("pedestrians_mask")
    valid = np.ones(len(peds), bool) if mask is None else np.asarray(mask).reshape(-1) > 0.5
    valid &= np.all(np.isfinite(peds), axis=1)
    peds = peds[valid]
    # sqrt is correctly rounded everywhere (np.hypot is libm's and may not be)
    distance = np.sqrt(peds[:, 0] * peds[:, 0] + peds[:, 1] * peds[:, 1])
    order = np.argsort(distance, kind="stable")[:NEAREST]
    out = np.full((NEAREST, 4), np.nan)
    out[: len(order)] = peds[order]
    return out


class FeatureBuilder:
    """Keeps the short pedestrian history of one trial; `reset` at every trial start."""

    def __init__(self, control_period: float) -> None:
        self.control_period = float(control_period)
        self.reset()

    def reset(self) -> None:
        # Past frames as (pose of that frame in the odometry frame, tracks in that frame).
        self._frames: deque[tuple[np.ndarray, np.ndarray]] = deque(maxlen=HISTORY)
        self._pose = np.zeros(3)  # dead-reckoned x, y, yaw since the trial began

    def _advance(self, velocity: np.ndarray) -> None:
        v, w = velocity
        dt = self.control_period
        x, y, th = self._pose
        s, c = sincos(th + 0.5 * w * dt)
        self._pose = np.array([x + v * dt * c, y + v * dt * s, th + w * dt])

    def __call__(self, obs: Mapping[str, np.ndarray]) -> Features:
        velocity = np.nan_to_num(np.asarray(obs.get("velocity", np.zeros(2)), np.float64)[:2])
        if self._frames:
            self._advance(velocity)
        self._frames.append((self._pose.copy(), _nearest(obs)))
        peds = np.zeros((HISTORY, NEAREST, PED_FEATURES), dtype=np.float32)
        x0, y0, th0 = self._pose
        offset = HISTORY - len(self._frames)
        s0, c0 = sincos(th0)
        for k, (pose, tracks) in enumerate(self._frames):
            s, c = sincos(pose[2] - th0)
            dx, dy = pose[0] - x0, pose[1] - y0
            shift_x, shift_y = c0 * dx + s0 * dy, -s0 * dx + c0 * dy
            t = tracks[np.isfinite(tracks[:, 0])]
            block = peds[offset + k, : len(t)]  # valid tracks come first (`_nearest`)
            # The rotation by dth written out (a BLAS product may sum in another order).
            block[:, 0] = (t[:, 0] * c - t[:, 1] * s) + shift_x
            block[:, 1] = (t[:, 0] * s + t[:, 1] * c) + shift_y
            block[:, 2] = t[:, 2] * c - t[:, 3] * s
            block[:, 3] = t[:, 2] * s + t[:, 3] * c
            block[:, 4] = 1.0
        goal = np.nan_to_num(np.asarray(obs.get("goal", np.zeros(2)), np.float64)[:2])
        path = np.nan_to_num(np.asarray(obs.get("path", np.zeros((0, 2))), np.float64))
        subgoal, _ = subgoal_and_reference(goal, path, SUBGOAL_DISTANCE, SUBGOAL_DISTANCE)
        dist = float(np.sqrt(subgoal[0] * subgoal[0] + subgoal[1] * subgoal[1]))
        unit = subgoal / dist if dist > 1e-6 else np.array([1.0, 0.0])
        heading = np.array(
            [unit[0], unit[1], min(dist, SUBGOAL_DISTANCE) / SUBGOAL_DISTANCE,
             velocity[0], 0.5 * velocity[1]], dtype=np.float32,
        )  # fmt: skip
        scan = obs.get("scan", np.zeros(0))
        return Features(occupancy_map(scan), peds, heading)


def network_inputs(
    occupancy: np.ndarray, pedestrians: np.ndarray, heading: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Batched float32 arrays as the networks take them: occupancy (B, 1, H, W), pedestrians
    (B, T, M, F), heading (B, 5). Training (from stored shards) and the planner (from a fresh
    `Features`) both pass through here."""
    occ = np.asarray(occupancy, dtype=np.float32).reshape(-1, 1, MAP_SIZE, MAP_SIZE)
    peds = np.asarray(pedestrians, dtype=np.float32).reshape(-1, HISTORY, NEAREST, PED_FEATURES)
    head = np.asarray(heading, dtype=np.float32).reshape(-1, HEADING_FEATURES)
    return np.ascontiguousarray(occ), np.ascontiguousarray(peds), np.ascontiguousarray(head)
