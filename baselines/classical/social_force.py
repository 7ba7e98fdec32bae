"""A social-force robot: the robot moves like one more pedestrian of the crowd model.

A desired force pulls its velocity toward a sub-goal on the global path at the cruise speed
(relaxation time tau); pedestrians push it away with Helbing's anisotropic exponential force,
evaluated at their constant-velocity positions a short time ahead; scan points (nearest hit per
sector, pedestrians' own hits removed) push with an exponential wall force. The resulting
planar velocity is turned into a unicycle command: turn toward it, drive at its component along
the heading.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from crowdnav_bench import fpmath  # CPU-independent exp/sin/cos/atan2

from .common import (
    ClassicalPlanner,
    bearing,
    limit_command,
    measured_velocity,
    path_point,
    remove_pedestrian_hits,
    tracked_pedestrians,
)


@dataclass(frozen=True)
class SocialForceConfig:
    subgoal_distance: float = 2.0  # m along the global path
    cruise_speed: float = 1.0  # m/s desired speed
    relaxation_time: float = 0.5  # s (tau)
    pedestrian_strength: float = 2.0  # m/s^2 (A)
    pedestrian_range: float = 0.4  # m (B)
    anisotropy: float = 0.3  # lambda: weight of pedestrians behind the robot
    prediction_time: float = 0.5  # s; pedestrians are pushed from where they will be
    obstacle_strength: float = 3.0  # m/s^2
    obstacle_range: float = 0.2  # m
    obstacle_cutoff: float = 1.5  # m; farther scan points exert no force
    heading_gain: float = 2.5  # omega per rad between heading and desired velocity
    scan_bins: int = 180


class SocialForcePlanner(ClassicalPlanner):
    """Social-force robot (planner name ``social_force``)."""

    config_type = SocialForceConfig
    name = "social_force"

    def forces(self, obs: Mapping[str, np.ndarray], velocity: np.ndarray) -> dict[str, np.ndarray]:
        """Desired, pedestrian and obstacle accelerations (robot frame, m/s^2)."""
        cfg = self.config
        sub = path_point(obs, cfg.subgoal_distance)
        speed = min(cfg.cruise_speed, self.robot["v_max"])
        direction = sub / max(float(np.hypot(*sub)), 1e-6)
        desired = (speed * direction - velocity) / cfg.relaxation_time
        heading = velocity / max(float(np.hypot(*velocity)), 1e-6)
        if not velocity.any():
            heading = direction

        peds = tracked_pedestrians(obs)
        f_ped = np.zeros(2)
        if len(peds):
            future = peds[:, :2] + cfg.prediction_time * (peds[:, 2:4] - velocity)
            for where in (peds[:, :2], future):  # now and soon: react before the person arrives
                d = np.hypot(where[:, 0], where[:, 1])
                n = -where / np.maximum(d, 1e-6)[:, None]  # from the pedestrian to the robot
                gap = d - self.robot["radius"] - self.ped_radius
                # 1 when the pedestrian is straight ahead; written out, not ``n @ heading``
                # (BLAS, whose kernel and so whose rounding depends on the CPU)
                cos_phi = -(n[:, 0] * heading[0] + n[:, 1] * heading[1])
                weight = cfg.anisotropy + (1 - cfg.anisotropy) * (1 + cos_phi) / 2
                mag = cfg.pedestrian_strength * fpmath.exp_array(-gap / cfg.pedestrian_range)
                mag = mag * weight
                f_ped += 0.5 * (mag[:, None] * n).sum(axis=0)

        pts = self.lidar.points(obs["scan"], cfg.obstacle_cutoff, cfg.scan_bins)
        pts = remove_pedestrian_hits(pts, peds, self.ped_radius + 0.15)
        f_obs = np.zeros(2)
        if len(pts):
            d = np.hypot(pts[:, 0], pts[:, 1])
            n = -pts / np.maximum(d, 1e-6)[:, None]
            gap = d - self.robot["radius"]
            push = cfg.obstacle_strength * fpmath.exp_array(-gap / cfg.obstacle_range)
            f_obs = (push[:, None] * n).sum(0)
        return {"desired": desired, "pedestrians": f_ped, "obstacles": f_obs, "subgoal": sub}

    def act(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        cfg = self.config
        v0, w0 = measured_velocity(obs, self.robot)
        velocity = np.array([v0, 0.0])  # robot frame: the robot moves along its heading
        f = self.forces(obs, velocity)
        total = f["desired"] + f["pedestrians"] + f["obstacles"]
        # Integrate over the relaxation time rather than one period: the unicycle needs a
        # target velocity it can turn toward, not a tiny increment of the current one.
        target = velocity + total * cfg.relaxation_time
        speed = float(np.hypot(*target))
        if speed > self.robot["v_max"]:
            target *= self.robot["v_max"] / speed
        angle = bearing(target) if speed > 1e-3 else bearing(f["subgoal"])
        ease = max(fpmath.sincos(angle)[1], 0.0)  # the CPU-independent cosine, squared
        v = float(np.hypot(*target)) * (ease * ease)
        w = cfg.heading_gain * angle
        self.debug = {**f, "target_velocity": target}
        return limit_command(v, w, np.array([v0, w0]), self.robot, self.control_period)


def make_social_force(**settings: Any) -> SocialForcePlanner:
    return SocialForcePlanner(**settings)
