"""Pure pursuit: follow the global path, slow down and stop for whatever is ahead.

The robot steers on the circular arc through a look-ahead point on the path (curvature
2 y / L^2). Its speed is the lowest of: the cruise speed, a cap that falls with the heading error
(it turns on the spot when the path is behind it), and the speed from which it can still brake
before the first scan hit inside its swept corridor along that arc.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from crowdnav_bench import fpmath  # CPU-independent exp/sin/cos/atan2

from .common import (
    ClassicalPlanner,
    bearing,
    cos_squared,
    limit_command,
    measured_velocity,
    path_point,
)


@dataclass(frozen=True)
class PurePursuitConfig:
    lookahead_min: float = 0.8  # m, look-ahead at standstill
    lookahead_gain: float = 1.0  # s, look-ahead grows by this times the speed
    cruise_speed: float = 1.0  # m/s (clipped to the robot's v_max)
    turn_in_place: float = 1.0  # rad; heading errors above this stop forward motion
    heading_gain: float = 2.0  # omega per rad of heading error while turning on the spot
    safety_margin: float = 0.15  # m added to the robot radius for the swept corridor
    stop_distance: float = 0.25  # m of free arc kept in front when stopped
    check_distance: float = 3.0  # m of arc checked for obstacles
    brake_decel: float = 0.8  # m/s^2 assumed for braking (below the robot's 1.0 limit)


class PurePursuitPlanner(ClassicalPlanner):
    """Global-path follower that yields to obstacles (planner name ``pure_pursuit``)."""

    config_type = PurePursuitConfig
    name = "pure_pursuit"

    def act(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        cfg, robot = self.config, self.robot
        velocity = measured_velocity(obs, robot)
        lookahead = cfg.lookahead_min + cfg.lookahead_gain * max(float(velocity[0]), 0.0)
        target = path_point(obs, lookahead)
        heading = bearing(target)
        dist = float(np.hypot(*target))
        curvature = 2.0 * float(target[1]) / max(dist * dist, 1e-6)
        v_cap = min(cfg.cruise_speed, robot["v_max"])
        if abs(heading) > cfg.turn_in_place:
            v_cap = 0.0
        else:  # ease in: full speed only when the target is nearly straight ahead
            v_cap *= cos_squared(heading)
        free = self.free_arc(obs["scan"], curvature)
        v_brake = math.sqrt(2.0 * cfg.brake_decel * max(free - cfg.stop_distance, 0.0))
        v = min(v_cap, v_brake)
        w = v * curvature if v > 0.05 else cfg.heading_gain * heading
        self.debug = {"target": target, "free_arc": free, "curvature": curvature}
        return limit_command(v, w, velocity, robot, self.control_period)

    def free_arc(self, scan: np.ndarray, curvature: float) -> float:
        """Arc length along the steering circle before the robot's corridor meets a scan hit."""
        cfg = self.config
        pts = self.lidar.points(scan, cfg.check_distance + 1.0)
        if len(pts) == 0:
            return cfg.check_distance
        half_width = self.robot["radius"] + cfg.safety_margin
        x, y = pts[:, 0], pts[:, 1]
        if abs(curvature) < 1e-3:  # straight corridor
            inside = (np.abs(y) < half_width) & (x > 0.0)
            s = x[inside]
        else:
            r = 1.0 / curvature  # signed turning radius, centre at (0, r)
            lateral = np.abs(np.hypot(x, y - r) - abs(r))
            angle = np.mod(fpmath.atan2_array(x, np.sign(r) * (r - y)), 2 * math.pi)
            s = (angle * abs(r))[lateral < half_width]
        # The robot's disc reaches obstacles half a width before its centre does.
        s = s - half_width
        return float(np.clip(s.min(), 0.0, cfg.check_distance)) if len(s) else cfg.check_distance


def make_pure_pursuit(**settings: Any) -> PurePursuitPlanner:
    return PurePursuitPlanner(**settings)
