"""The ``drl_vo`` planner: the trained DRL-VO policy behind the evaluator's interface."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np
import torch

from .actions import ActionScaler
from .preprocess import DrlVoPreprocessor
from .weights import load_policy

CONTROL_PERIOD = 0.05  # s; DRL-VO runs at 20 Hz and its scan history assumes it


class DrlVoPlanner:
    """Deterministic DRL-VO policy (the Gaussian's mean) with its own preprocessing."""

    name = "drl_vo"
    control_period = CONTROL_PERIOD

    def __init__(self, weights: str | os.PathLike | None = None, threads: int | None = 1):
        # One thread by default: the evaluator runs several planners in parallel processes and
        # the light network needs well under a millisecond per step anyway.
        if threads is not None:
            torch.set_num_threads(int(threads))
        self.policy, self.meta = load_policy(weights)
        self.debug: dict[str, Any] = {}
        self._prep: DrlVoPreprocessor | None = None
        self._scaler: ActionScaler | None = None

    def reset(self, env_info: Mapping[str, Any]) -> None:
        period = float(env_info.get("control_period", CONTROL_PERIOD))
        if abs(period - CONTROL_PERIOD) > 1e-9:
            raise ValueError(
                f"drl_vo needs the env at its {CONTROL_PERIOD} s control period, got {period} s"
            )
        self._prep = DrlVoPreprocessor(env_info)
        self._scaler = ActionScaler(env_info["robot"])
        self.debug = {}

    def act(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        if self._prep is None or self._scaler is None:
            raise RuntimeError("DrlVoPlanner.act called before reset(env_info)")
        net_obs = self._prep(obs)
        with torch.inference_mode():
            batch = {k: torch.as_tensor(v)[None] for k, v in net_obs.items()}
            action = self.policy._predict(batch, deterministic=True)[0].numpy()
        # policy_mean: the Gaussian's mean in [-1, 1] units before clipping (past 1 = saturated).
        self.debug = {"subgoal": net_obs["goal"] * self._prep.cfg.goal_scale, "policy_mean": action}
        return self._scaler.to_robot(action)


def make_drl_vo(weights: str | os.PathLike | None = None, threads: int | None = 1) -> DrlVoPlanner:
    """Factory for the registry: ``weights`` defaults to the shipped weights/drl_vo.pt."""
    return DrlVoPlanner(weights=weights, threads=threads)
