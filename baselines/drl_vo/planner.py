"""The ``drl_vo`` planner: the trained DRL-VO policy behind the evaluator's interface.

The policy's mean action is computed by `inference.ExactPolicy` (float64, fixed-order numba
loops) rather than by torch's CPU kernels, whose results depend on the processor (issue 19).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np
import torch

from crowdnav_bench.artifacts import weight_record

from .actions import ActionScaler
from .inference import ExactPolicy
from .preprocess import DrlVoPreprocessor
from .weights import DEFAULT_WEIGHTS, load_policy

CONTROL_PERIOD = 0.05  # s; DRL-VO runs at 20 Hz and its scan history assumes it


class DrlVoPlanner:
    """Deterministic DRL-VO policy (the Gaussian's mean) with its own preprocessing."""

    name = "drl_vo"
    control_period = CONTROL_PERIOD

    def __init__(self, weights: str | os.PathLike | None = None, threads: int | None = 1):
        # One thread by default: the evaluator runs several planners in parallel processes. (The
        # action itself is single-threaded numba; this bounds whatever still uses torch.)
        if threads is not None:
            torch.set_num_threads(int(threads))
        self.policy, self.meta = load_policy(weights)  # torch policy, kept for its users
        self.weight_files = weight_record(weights or DEFAULT_WEIGHTS)  # for run records
        self.exact = ExactPolicy(self.policy)
        # Compile (or load from numba's cache) the kernels now, not in the first act, which
        # runs under the evaluator's step deadline.
        shape = self.policy.observation_space["image"].shape
        self.exact(np.zeros(shape, np.float32), np.zeros(2, np.float32))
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
        action = self.exact(net_obs["image"], net_obs["goal"])
        # policy_mean: the Gaussian's mean in [-1, 1] units before clipping (past 1 = saturated).
        self.debug = {"subgoal": net_obs["goal"] * self._prep.cfg.goal_scale, "policy_mean": action}
        return self._scaler.to_robot(action)


def make_drl_vo(weights: str | os.PathLike | None = None, threads: int | None = 1) -> DrlVoPlanner:
    """Factory for the registry: ``weights`` defaults to the shipped weights/drl_vo.pt."""
    return DrlVoPlanner(weights=weights, threads=threads)
