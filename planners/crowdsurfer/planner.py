"""The ``crowdsurfer`` planner: learned trajectory prior -> PRIEST refinement -> (v, ω).

Each control step: `FeatureBuilder` turns the observation into the perception net's inputs; the
conditional PixelCNN draws ``num_samples`` code-index sequences autoregressively; the VQ-VAE
decoder maps them to Bernstein coefficients; these replace PRIEST's Gaussian initial population
for ``iterations`` projection + CEM iterations, and PRIEST's command law turns the best
trajectory into (v, ω).

The networks run on `inference`'s float64 numba path, not on torch's CPU kernels: those pick
vector code per processor and so give other bits on another machine (issue 19); the code draws
come from numpy's PCG64 stream, seeded per trial, for the same reason.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np
import torch

from crowdnav_bench.artifacts import weight_record
from crowdnav_bench.planners.priest import PriestPlanner

from .features import FeatureBuilder
from .inference import ExactDecoder, ExactPerception, ExactSampler
from .weights import DEFAULT_WEIGHTS, load_models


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
        # One thread by default: the evaluator runs planners in parallel worker processes. (The
        # inference path is single-threaded numba; this bounds whatever still uses torch.)
        if threads is not None:
            torch.set_num_threads(int(threads))
        # The torch networks stay loaded (training code and tests use them); acting uses their
        # kernel-independent copies.
        self.vqvae, self.perception, self.prior, self.meta = load_models(weights)
        self.weight_files = weight_record(weights or DEFAULT_WEIGHTS)  # for run records
        self.exact_perception = ExactPerception(self.perception)
        self.exact_sampler = ExactSampler(self.prior)
        self.exact_decoder = ExactDecoder(self.vqvae)
        self.num_samples, self.temperature = int(num_samples), float(temperature)
        self.autoregressive = bool(autoregressive)
        self.use_warm_start = bool(warm_start)
        self.seed = int(seed)
        self.priest = PriestPlanner(
            num_samples=self.num_samples, iterations=iterations, seed=seed, **priest_overrides
        )
        self.control_period = self.priest.control_period
        self.features = FeatureBuilder(self.control_period)
        self._compile()
        self.debug: dict[str, Any] = {}
        self.reset({})

    def _compile(self) -> None:
        """One pass on empty inputs: numba compiles (or loads from its cache) the kernels here,
        at construction, not inside the first `act`, which runs under the step deadline."""
        f = FeatureBuilder(self.control_period)({})
        cond = self.exact_perception(f.occupancy, f.pedestrians, f.heading)
        self.decode(self.exact_sampler(cond, 2, np.random.default_rng(0)))

    def reset(self, env_info: Mapping[str, Any] | None = None) -> None:
        env_info = env_info or {}
        self.priest.reset(env_info)
        self.features.reset()
        self.rng = np.random.Generator(np.random.PCG64(int(env_info.get("seed", self.seed))))
        self.debug = {}

    # The three stages of the learned prior, separate so benchmarks/bench_crowdsurfer.py can
    # time each one.
    def condition(self, obs: Mapping[str, Any]) -> np.ndarray:
        """Features of this observation -> the perception net's conditioning vector (C,)."""
        f = self.features(obs)
        return self.exact_perception(f.occupancy, f.pedestrians, f.heading)

    def sample_indices(self, cond: np.ndarray) -> np.ndarray:
        """``num_samples`` code-index sequences (N, L), drawn autoregressively."""
        return self.exact_sampler(
            cond, self.num_samples, self.rng, self.temperature, self.autoregressive
        )

    def decode(self, idx: np.ndarray) -> np.ndarray:
        """Code indices -> (N, 2, 11) Bernstein coefficients, robot frame."""
        return self.exact_decoder(idx)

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
