"""The ``blind`` reference: a global-path follower that never brakes or yields for anyone.

It steers like pure pursuit (the arc through a look-ahead point on the path) and drives at the
cruise speed whenever the path lies ahead, turning on the spot only when it lies behind. It never
looks at the scan or at the pedestrians. It is the benchmark's lower bound: whatever it achieves
is the avoiding the crowd does for the robot, so a planner is only as good as its margin over
``blind`` (docs/evaluator.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .common import (
    ClassicalPlanner,
    bearing,
    cos_squared,
    limit_command,
    measured_velocity,
    path_point,
)


@dataclass(frozen=True)
class BlindConfig:
    lookahead: float = 1.0  # m along the path
    cruise_speed: float = 1.0  # m/s (clipped to the robot's v_max)
    turn_in_place: float = 1.0  # rad; heading errors above this stop forward motion
    heading_gain: float = 2.0  # omega per rad of heading error while turning on the spot


class BlindPlanner(ClassicalPlanner):
    """Path follower with no obstacle or pedestrian handling (planner name ``blind``)."""

    config_type = BlindConfig
    name = "blind"

    def act(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        cfg, robot = self.config, self.robot
        velocity = measured_velocity(obs, robot)
        target = path_point(obs, cfg.lookahead)
        heading = bearing(target)
        dist = float(np.hypot(*target))
        curvature = 2.0 * float(target[1]) / max(dist * dist, 1e-6)
        v = 0.0 if abs(heading) > cfg.turn_in_place else min(cfg.cruise_speed, robot["v_max"])
        v *= cos_squared(heading)
        w = v * curvature if v > 0.05 else cfg.heading_gain * heading
        self.debug = {"target": target, "curvature": curvature}
        return limit_command(v, w, velocity, robot, self.control_period)


def make_blind(**settings: Any) -> BlindPlanner:
    return BlindPlanner(**settings)
