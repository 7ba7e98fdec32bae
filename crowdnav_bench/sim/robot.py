"""The robot: a unicycle with velocity limits and a velocity smoother (docs/architecture.md,
"One control step")."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from crowdnav_bench.sim.config import RobotConfig


class InvalidCommandError(ValueError):
    """A velocity command that is not a pair of finite numbers."""


@dataclass
class RobotState:
    x: float
    y: float
    yaw: float
    v: float = 0.0  # smoothed forward speed actually driven
    omega: float = 0.0  # smoothed turn rate actually driven

    @property
    def pose(self) -> np.ndarray:
        return np.array([self.x, self.y, self.yaw])

    @property
    def world_velocity(self) -> np.ndarray:
        return np.array([self.v * math.cos(self.yaw), self.v * math.sin(self.yaw)])


def clip_command(cmd, cfg: RobotConfig) -> tuple[float, float]:
    """Validate a (v, omega) command and clip it to the robot's limits."""
    if type(cmd) is np.ndarray and cmd.shape == (2,) and cmd.dtype.kind == "f":
        v, omega = float(cmd[0]), float(cmd[1])  # a policy's action: the checks below in short
        if math.isfinite(v) and math.isfinite(omega):
            return min(max(v, cfg.v_min), cfg.v_max), min(max(omega, -cfg.omega_max), cfg.omega_max)
    try:
        raw = np.asarray(cmd)
    except (TypeError, ValueError):
        raw = np.asarray(None)
    # Only numbers: numpy would also turn strings ("0.5") and bools into floats.
    if raw.dtype.kind not in "iuf":
        raise InvalidCommandError(f"command must be two numbers (v, omega), got {cmd!r}")
    arr = raw.astype(float).reshape(-1)
    if arr.shape != (2,):
        raise InvalidCommandError(f"command must be (v, omega), got shape {np.shape(cmd)}")
    if not np.all(np.isfinite(arr)):
        raise InvalidCommandError(f"command must be finite, got (v, omega) = {tuple(arr)}")
    v = min(max(float(arr[0]), cfg.v_min), cfg.v_max)
    omega = min(max(float(arr[1]), -cfg.omega_max), cfg.omega_max)
    return v, omega


def smooth_toward(state: RobotState, target: tuple[float, float], dt: float, cfg: RobotConfig):
    """Move the driven (v, omega) toward the target within the acceleration limits."""
    dv = min(max(target[0] - state.v, -cfg.accel_max * dt), cfg.accel_max * dt)
    dw = min(max(target[1] - state.omega, -cfg.alpha_max * dt), cfg.alpha_max * dt)
    state.v += dv
    state.omega += dw
