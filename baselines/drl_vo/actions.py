"""DRL-VO's action mapping: the policy acts in [-1, 1]^2, the robot takes (v, omega)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class ActionScaler:
    """Affine map of [-1, 1]^2 onto [v_min, v_max] x [-omega_max, omega_max] and back."""

    def __init__(self, robot: Mapping[str, Any]):
        self.low = np.array([robot["v_min"], -robot["omega_max"]], np.float64)
        self.high = np.array([robot["v_max"], robot["omega_max"]], np.float64)

    def to_robot(self, action: np.ndarray) -> np.ndarray:
        """Normalised action (clipped to [-1, 1]) -> (v m/s, omega rad/s)."""
        a = np.clip(np.asarray(action, np.float64).reshape(2), -1.0, 1.0)
        return self.low + (a + 1.0) * (self.high - self.low) / 2.0

    def to_policy(self, command: np.ndarray) -> np.ndarray:
        """(v, omega) -> the normalised action that produces it (for behaviour cloning)."""
        c = np.clip(np.asarray(command, np.float64), self.low, self.high)
        return (2.0 * (c - self.low) / (self.high - self.low) - 1.0).astype(np.float32)


class DrlVoAction(gym.ActionWrapper):
    """Gymnasium wrapper exposing the normalised action space Box([-1, -1], [1, 1])."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.scaler = ActionScaler(env.unwrapped.env_info()["robot"])
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)

    def action(self, action):
        return self.scaler.to_robot(action)
