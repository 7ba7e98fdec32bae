"""Observation helpers shared by the classical baselines (robot frame, SI units)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, replace
from typing import Any, ClassVar

import numpy as np

from crowdnav_bench import fpmath  # CPU-independent exp/sin/cos/atan2


class ClassicalPlanner:
    """What the three classical planners share: a settings dataclass with keyword overrides, and
    the robot/lidar metadata and control period read from ``env_info`` at every trial."""

    name: ClassVar[str]
    config_type: ClassVar[type]

    def __init__(self, config: Any = None, **overrides: Any):
        self.config = replace(config or self.config_type(), **overrides)
        self.control_period = 0.1
        self.debug: dict[str, Any] = {}
        self.reset({})

    def reset(self, env_info: Mapping[str, Any]) -> None:
        self.robot, self.lidar = robot_and_lidar(env_info)
        self.control_period = float(env_info.get("control_period", self.control_period))
        self.ped_radius = float(env_info.get("pedestrian_radius", 0.3))
        self.debug = {}

    def settings(self) -> dict[str, Any]:
        return asdict(self.config)


class LidarGeometry:
    """Beam angles of the env's scan, from ``env_info()["lidar"]``."""

    def __init__(self, lidar: Mapping[str, Any]):
        n = int(lidar["num_beams"])
        self.angles = float(lidar["angle_min"]) + float(lidar["angle_increment"]) * np.arange(n)
        self.range_max = float(lidar["range_max"])
        self.sin, self.cos = fpmath.sincos_array(self.angles)

    def points(self, scan: np.ndarray, max_range: float, bins: int | None = None) -> np.ndarray:
        """Scan hits closer than ``max_range`` as (k, 2) points.

        With ``bins``, the beams are pooled into that many angular sectors and only each
        sector's nearest hit is kept: a wall then counts about once per sector instead of once
        per beam, which keeps force sums and distance queries cheap and unbiased by beam density.
        """
        r = np.asarray(scan, dtype=np.float64)
        if bins:
            usable = len(r) - len(r) % bins
            sector = r[:usable].reshape(bins, -1)
            pick = sector.argmin(axis=1) + np.arange(bins) * sector.shape[1]
            r_pick, cos, sin = r[pick], self.cos[pick], self.sin[pick]
        else:
            r_pick, cos, sin = r, self.cos, self.sin
        keep = (r_pick < min(max_range, self.range_max - 1e-6)) & np.isfinite(r_pick)
        return np.stack([r_pick[keep] * cos[keep], r_pick[keep] * sin[keep]], axis=1)


def tracked_pedestrians(obs: Mapping[str, np.ndarray]) -> np.ndarray:
    """Valid pedestrian tracks [x, y, vx, vy] (robot frame), as float64.

    A row flagged valid but holding NaN or inf is a broken track; it is dropped, since one such
    row would turn every force or cost that sums over the pedestrians into NaN.
    """
    peds = np.asarray(obs["pedestrians"], dtype=np.float64)
    mask = (np.asarray(obs["pedestrians_mask"]) > 0.5) & np.isfinite(peds).all(axis=1)
    return peds[mask]


def measured_velocity(obs: Mapping[str, np.ndarray], robot: Mapping[str, Any]) -> np.ndarray:
    """The observed (v, omega) within the robot's limits; a non-finite reading counts as 0."""
    v, w = np.nan_to_num(np.asarray(obs["velocity"], dtype=np.float64)[:2], posinf=0.0, neginf=0.0)
    return np.array(
        [
            np.clip(v, robot["v_min"], robot["v_max"]),
            np.clip(w, -robot["omega_max"], robot["omega_max"]),
        ]
    )


def remove_pedestrian_hits(points: np.ndarray, peds: np.ndarray, radius: float) -> np.ndarray:
    """Scan points that do not belong to a tracked pedestrian's disc.

    The scan sees pedestrians too; planners that predict pedestrians separately drop those hits
    from the static set so a walking person is not also treated as a wall.
    """
    if len(points) == 0 or len(peds) == 0:
        return points
    d = np.linalg.norm(points[:, None, :] - peds[None, :, :2], axis=-1)
    return points[(d > radius).all(axis=1)]


def path_point(obs: Mapping[str, np.ndarray], lookahead: float) -> np.ndarray:
    """The point ``lookahead`` metres of arc along the path ahead (the goal if it is nearer).

    The path starts at the robot (the origin of the robot frame); arc length, not the straight
    distance, decides, so a path that folds back is followed rather than cut.
    """
    goal = np.asarray(obs["goal"], dtype=np.float64)
    path = np.asarray(obs["path"], dtype=np.float64).reshape(-1, 2)
    if len(path) == 0:
        return goal
    pts = np.vstack([np.zeros((1, 2)), path])
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    if arc[-1] < 1e-9:
        return goal
    s = min(lookahead, arc[-1])
    point = np.array([np.interp(s, arc, pts[:, 0]), np.interp(s, arc, pts[:, 1])])
    if np.hypot(*goal) < np.hypot(*point):
        return goal
    return point


def bearing(point: np.ndarray) -> float:
    return fpmath.atan2(float(point[1]), float(point[0]))


def cos_squared(angle: float) -> float:
    """cos(angle)**2 with the CPU-independent cosine (libm's and ``**`` differ per CPU)."""
    c = fpmath.sincos(angle)[1]
    return c * c


def limit_command(
    v: float, w: float, velocity: np.ndarray, robot: Mapping[str, Any], dt: float
) -> np.ndarray:
    """(v, omega) within the robot's range and one control period of its acceleration limits.

    The env's smoother would enforce the rates anyway; limiting here keeps each planner's own
    forward model consistent with what the robot will actually do.
    """
    v0 = float(np.clip(np.nan_to_num(velocity[0]), robot["v_min"], robot["v_max"]))
    w0 = float(np.clip(np.nan_to_num(velocity[1]), -robot["omega_max"], robot["omega_max"]))
    dv, dw = robot["accel_max"] * dt, robot["alpha_max"] * dt
    v = float(np.clip(v, max(robot["v_min"], v0 - dv), min(robot["v_max"], v0 + dv)))
    w = float(np.clip(w, max(-robot["omega_max"], w0 - dw), min(robot["omega_max"], w0 + dw)))
    return np.array([v, w])


DEFAULT_ROBOT = {
    "radius": 0.2,
    "v_min": 0.0,
    "v_max": 1.0,
    "omega_max": 2.0,
    "accel_max": 1.0,
    "alpha_max": 4.0,
}
DEFAULT_LIDAR = {
    "angle_min": -0.75 * math.pi,
    "angle_increment": 1.5 * math.pi / 1080,
    "range_min": 0.1,
    "range_max": 30.0,
    "num_beams": 1080,
}


def robot_and_lidar(env_info: Mapping[str, Any]) -> tuple[dict, LidarGeometry]:
    """Robot limits and lidar geometry from env_info, with the benchmark's defaults."""
    robot = {**DEFAULT_ROBOT, **dict(env_info.get("robot", {}))}
    lidar = LidarGeometry({**DEFAULT_LIDAR, **dict(env_info.get("lidar", {}))})
    return robot, lidar
