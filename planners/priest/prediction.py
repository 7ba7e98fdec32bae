"""Where PRIEST thinks the pedestrians will be: the prediction hook of `PriestPlanner`.

PRIEST's pedestrian constraints and clearance cost only see the pedestrians' positions (M, T) at
the trajectory's sample times, in the robot frame of the planning instant (`ObstacleField`).
By default the planner fills them by extrapolating the observed tracks at constant velocity
(`ConstantVelocity`, the same arithmetic as `ObstacleField.build`). A `PedestrianPredictor`
passed as ``PriestPlanner(predictor=...)`` replaces that: it is called once per planning step
with the observation, the sample times and the warm start (the previous plan shifted into the
current frame, or None on a trial's first step) and returns ``(dyn_x, dyn_y)``. If it has a
``reset(env_info)`` method, `PriestPlanner.reset` calls it at every new trial.
``planners/priest/oracle.py`` has the privileged one (the simulator's true future).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

import numpy as np

from .obstacles import nearest_pedestrians


class PedestrianPredictor(Protocol):
    def __call__(
        self, obs: Mapping[str, Any], times: np.ndarray, warm_start: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Predicted pedestrian positions ``(dyn_x, dyn_y)``, each (M, len(times)), robot frame."""
        ...


class ConstantVelocity:
    """The default prediction as a predictor: the ``max_count`` nearest observed tracks,
    extrapolated at constant velocity (bit for bit what `PriestPlanner` does without one)."""

    def __init__(self, max_count: int = 10) -> None:
        self.max_count = max_count

    def __call__(
        self, obs: Mapping[str, Any], times: np.ndarray, warm_start: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        value = obs.get("pedestrians")
        peds = np.zeros((0, 4)) if value is None else np.asarray(value, dtype=np.float64)
        peds = np.nan_to_num(peds, nan=0.0, posinf=0.0, neginf=0.0)
        peds = nearest_pedestrians(peds, obs.get("pedestrians_mask"), self.max_count)
        peds = peds.reshape(-1, 4)
        dyn_x = peds[:, :1] + peds[:, 2:3] * times[None, :]
        dyn_y = peds[:, 1:2] + peds[:, 3:4] * times[None, :]
        return dyn_x, dyn_y
