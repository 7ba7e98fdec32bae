"""The ``crowdsurfer`` planner: learned trajectory prior -> PRIEST refinement -> (v, ω).

Each control step: `FeatureBuilder` turns the observation into the perception net's inputs; the
conditional PixelCNN draws ``num_samples`` code-index sequences autoregressively; the VQ-VAE
decoder maps them to Bernstein coefficients; these replace PRIEST's Gaussian initial population
for ``iterations`` projection + CEM iterations, and PRIEST's command law turns the best
trajectory into (v, ω).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np
import torch

from crowdnav_bench.planners.priest import PriestPlanner

from .features import FeatureBuilder, network_inputs
from .weights import load_models


class CrowdSurferPlanner:
    """CrowdSurfer (planner name ``crowdsurfer``); settings are documented in
    docs/crowdsurfer.md, and any other keyword is a `PriestConfig` override."""

    name = "crowdsurfer"

    def __init__(
        self,
        weights: str | os.PathLike | None = None,
        num_samples: int = 50,
        iterations: int = 2,
        temperature: float = 1.0,
        autoregressive: bool = True,
        warm_start: bool = True,
        threads: int | None = 1,
        seed: int = 0,
        **priest_overrides: Any,
    ) -> None:
        if num_samples < 2:
            raise ValueError(f"crowdsurfer: num_samples must be >= 2, got {num_samples}")
        if not temperature > 0.0:
            raise ValueError(f"crowdsurfer: temperature must be > 0, got {temperature}")
        # One thread by default: the evaluator runs planners in parallel worker processes.
        if threads is not None:
            torch.set_num_threads(int(threads))
        self.vqvae, self.perception, self.prior, self.meta = load_models(weights)
        self.num_samples, self.temperature = int(num_samples), float(temperature)
        self.autoregressive = bool(autoregressive)
        self.use_warm_start = bool(warm_start)
        self.seed = int(seed)
        self.priest = PriestPlanner(
            num_samples=self.num_samples, iterations=iterations, seed=seed, **priest_overrides
        )
        self.control_period = self.priest.control_period
        self.features = FeatureBuilder(self.control_period)
        self.generator = torch.Generator()
        self.debug: dict[str, Any] = {}
        self.reset({})

    def reset(self, env_info: Mapping[str, Any] | None = None) -> None:
        env_info = env_info or {}
        self.priest.reset(env_info)
        self.features.reset()
        self.generator.manual_seed(int(env_info.get("seed", self.seed)))
        self.debug = {}

    # The three stages of the learned prior, separate so benchmarks/bench_crowdsurfer.py can
    # time each one.
    @torch.inference_mode()
    def condition(self, obs: Mapping[str, Any]) -> torch.Tensor:
        """Features of this observation -> the perception net's conditioning vector (1, C)."""
        f = self.features(obs)
        occ, peds, heading = (torch.from_numpy(a) for a in network_inputs(
            f.occupancy, f.pedestrians, f.heading))  # fmt: skip
        return self.perception(occ, peds, heading)

    @torch.inference_mode()
    def sample_indices(self, cond: torch.Tensor) -> torch.Tensor:
        """``num_samples`` code-index sequences (N, L), drawn autoregressively."""
        return self.prior.sample(
            cond, self.num_samples, self.generator, self.temperature, self.autoregressive
        )

    @torch.inference_mode()
    def decode(self, idx: torch.Tensor) -> np.ndarray:
        """Code indices -> (N, 2, 11) Bernstein coefficients, robot frame."""
        return self.vqvae.decode_indices(idx).double().numpy()

    def refine(self, obs: Mapping[str, Any], coeffs: np.ndarray) -> np.ndarray:
        """PRIEST from the decoded prior (plus the warm start) -> (v, ω)."""
        warm = self.priest.warm_start() if self.use_warm_start else None
        if warm is not None:
            # The previous plan replaces one prior sample: it keeps the motion consistent from
            # step to step, as PRIEST's own initialisation does.
            coeffs = coeffs.copy()
            coeffs[-1] = warm
        return self.priest.act(obs, initial_coeffs=coeffs)

    def act(self, obs: Mapping[str, Any]) -> np.ndarray:
        cmd = self.refine(obs, self.decode(self.sample_indices(self.condition(obs))))
        d = self.priest.debug
        self.debug = {
            # (N, 50, 2) decoded prior, robot frame; with the warm start on, its last row
            # is the previous plan instead.
            "prior_samples": d["samples"],
            "refined": d["projected"],  # (N, 50, 2) after the last PRIEST iteration
            "chosen": d["chosen"],  # (50, 2) the trajectory the command follows
            "costs": d["costs"],
            "subgoal": d["subgoal"],
            "static_points": d["static_points"],
        }
        return cmd


def make_crowdsurfer(**settings: Any) -> CrowdSurferPlanner:
    return CrowdSurferPlanner(**settings)
