"""Dynamic Window Approach (Fox, Burgard, Thrun 1997) on the scan and the pedestrian tracks.

Each step samples (v, omega) pairs from the window the acceleration limits allow within one
control period, rolls each out at constant command over a short horizon, and scores the
admissible ones by heading to a sub-goal on the global path, clearance and speed (plus progress
toward the sub-goal, which keeps the robot on the path in open space). Static obstacles are the
scan hits that are not tracked pedestrians; pedestrians are predicted at constant velocity, so a
pair is judged against where each person will be at each instant of the roll-out.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from crowdnav_bench import fpmath  # CPU-independent exp/sin/cos/atan2

from .common import (
    ClassicalPlanner,
    bearing,
    limit_command,
    path_point,
    remove_pedestrian_hits,
    tracked_pedestrians,
)


@dataclass(frozen=True)
class DWAConfig:
    v_samples: int = 7
    omega_samples: int = 15
    window_periods: float = 2.0  # the window spans this many control periods of acceleration
    horizon: float = 2.0  # s of roll-out
    rollout_dt: float = 0.2  # s between roll-out poses
    subgoal_distance: float = 2.5  # m along the global path
    heading_weight: float = 1.0
    clearance_weight: float = 0.6
    velocity_weight: float = 0.4
    progress_weight: float = 1.0
    static_margin: float = 0.1  # m added to the robot radius against scan points
    pedestrian_margin: float = 0.25  # m added to robot + pedestrian radii
    clearance_cap: float = 1.5  # m; clearance beyond this scores the same
    brake_decel: float = 0.8  # m/s^2: admissible if it can stop before the nearest hit
    scan_bins: int = 360  # static points: nearest hit per angular sector
    scan_range: float = 6.0  # m


class DWAPlanner(ClassicalPlanner):
    """Dynamic Window Approach (planner name ``dwa``)."""

    config_type = DWAConfig
    name = "dwa"

    def reset(self, env_info: Mapping[str, Any]) -> None:
        super().reset(env_info)
        cfg = self.config
        self.times = np.arange(1, round(cfg.horizon / cfg.rollout_dt) + 1) * cfg.rollout_dt

    # ------------------------------------------------------------------ window
    def window(self, velocity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sampled (v, omega) pairs reachable within the window, as two flat arrays."""
        cfg, robot = self.config, self.robot
        span = cfg.window_periods * self.control_period
        v0 = float(np.clip(velocity[0], robot["v_min"], robot["v_max"]))
        w0 = float(np.clip(velocity[1], -robot["omega_max"], robot["omega_max"]))
        vs = np.linspace(
            max(robot["v_min"], v0 - robot["accel_max"] * span),
            min(robot["v_max"], v0 + robot["accel_max"] * span),
            cfg.v_samples,
        )
        ws = np.linspace(
            max(-robot["omega_max"], w0 - robot["alpha_max"] * span),
            min(robot["omega_max"], w0 + robot["alpha_max"] * span),
            cfg.omega_samples,
        )
        v, w = np.meshgrid(vs, ws, indexing="ij")
        return v.ravel(), w.ravel()

    def rollout(self, v: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions (n, T, 2) and headings (n, T) of constant-command arcs (exact unicycle)."""
        t = self.times[None, :]
        v, w = v[:, None], w[:, None]
        theta = w * t
        straight = np.abs(w) < 1e-6
        safe_w = np.where(straight, 1.0, w)
        sin, cos = fpmath.sincos_array(theta)  # numpy's sin/cos are libm's, per CPU
        x = np.where(straight, v * t, v * sin / safe_w)
        y = np.where(straight, 0.0, v * (1.0 - cos) / safe_w)
        return np.stack([x, y], axis=-1), theta

    # ------------------------------------------------------------------ scoring
    def clearances(self, pos: np.ndarray, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        """Smallest gap (m) along each roll-out to static points and predicted pedestrians."""
        cfg = self.config
        peds = tracked_pedestrians(obs)
        near = peds[np.hypot(peds[:, 0], peds[:, 1]) < cfg.scan_range] if len(peds) else peds
        pts = self.lidar.points(obs["scan"], cfg.scan_range, cfg.scan_bins)
        pts = remove_pedestrian_hits(pts, near, self.ped_radius + 0.15)
        n, T, _ = pos.shape
        gap = np.full((n, T), cfg.clearance_cap + 1.0)
        if len(pts):
            d, _ = cKDTree(pts).query(pos.reshape(-1, 2), distance_upper_bound=cfg.clearance_cap)
            r = self.robot["radius"] + cfg.static_margin
            gap = np.minimum(gap, np.minimum(d, cfg.clearance_cap + 1.0).reshape(n, T) - r)
        if len(near):
            future = near[None, :, :2] + self.times[:, None, None] * near[None, :, 2:4]
            d = np.linalg.norm(pos[:, :, None, :] - future[None], axis=-1).min(axis=-1)
            r = self.robot["radius"] + self.ped_radius + cfg.pedestrian_margin
            gap = np.minimum(gap, d - r)
        return gap

    def act(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        cfg = self.config
        velocity = np.asarray(obs["velocity"], dtype=np.float64)
        v, w = self.window(velocity)
        pos, theta = self.rollout(v, w)
        gap = self.clearances(pos, obs)
        first_hit = np.where((gap <= 0).any(axis=1), (gap <= 0).argmax(axis=1), len(self.times))
        travelled = v * np.concatenate([[0.0], self.times])[first_hit]
        # Admissible (Fox et al.): the robot can still stop before the first contact.
        admissible = (gap.min(axis=1) > 0) | (v * v <= 2 * cfg.brake_decel * travelled)
        admissible &= gap[:, 0] > 0
        sub = path_point(obs, cfg.subgoal_distance)
        to_sub = sub[None, :] - pos[:, -1]
        heading_err = np.abs(
            np.remainder(
                fpmath.atan2_array(to_sub[:, 1], to_sub[:, 0]) - theta[:, -1] + math.pi,
                2 * math.pi,
            )
            - math.pi
        )
        progress = np.hypot(*sub) - np.hypot(to_sub[:, 0], to_sub[:, 1])
        clearance = np.clip(gap.min(axis=1), 0.0, cfg.clearance_cap)
        score = (
            cfg.heading_weight * (1.0 - heading_err / math.pi)
            + cfg.clearance_weight * clearance / cfg.clearance_cap
            + cfg.velocity_weight * v / self.robot["v_max"]
            + cfg.progress_weight * progress / max(self.robot["v_max"] * cfg.horizon, 1e-6)
        )
        if admissible.any():
            best = int(np.argmax(np.where(admissible, score, -np.inf)))
            cmd_v, cmd_w = v[best], w[best]
        else:  # boxed in: brake and turn toward the sub-goal, where the scan is freest
            cmd_v, cmd_w = 0.0, 2.0 * bearing(sub)
            best = -1
        self.debug = {"rollouts": pos, "admissible": admissible, "best": best, "subgoal": sub}
        return limit_command(cmd_v, cmd_w, velocity, self.robot, self.control_period)


def make_dwa(**settings: Any) -> DWAPlanner:
    return DWAPlanner(**settings)
