"""Cost terms scoring projected samples; each adds its weighted share to one (N,) array.

Keeping the terms separate lets CrowdSurfer and the ablations reuse, drop or reweight any one of
them without touching the optimizer.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .config import PriestConfig
from .kernels import mean_path_distance


@dataclass
class CostInputs:
    pos: np.ndarray  # (N, 2, T)
    vel: np.ndarray  # (N, 2, T)
    acc: np.ndarray  # (N, 2, T)
    violation: np.ndarray  # (N,) constraint residual left after the projection
    clearance: np.ndarray  # (N, T) signed distance to the nearest obstacle ellipse
    subgoal: np.ndarray  # (2,)
    path: np.ndarray  # (K, 2) reference points of the global path, K >= 1


CostTerm = Callable[[np.ndarray, CostInputs], None]


def residual_cost(weight: float) -> CostTerm:
    """Penalise what the projection could not fix (collisions, speed/acceleration excess)."""

    def add(cost: np.ndarray, x: CostInputs) -> None:
        cost += weight * x.violation

    return add


def smoothness_cost(weight: float) -> CostTerm:
    """Mean squared acceleration: prefers gentle trajectories the unicycle can follow."""

    def add(cost: np.ndarray, x: CostInputs) -> None:
        cost += weight * np.einsum("nat,nat->n", x.acc, x.acc) / x.acc.shape[-1]

    return add


def tracking_cost(weight: float) -> CostTerm:
    """Mean distance to the sub-goal over the horizon: rewards getting there early and staying."""

    def add(cost: np.ndarray, x: CostInputs) -> None:
        d = x.pos - x.subgoal[None, :, None]
        cost += weight * np.sqrt(np.einsum("nat,nat->nt", d, d)).mean(axis=1)

    return add


def path_cost(weight: float) -> CostTerm:
    """Mean distance to the nearest reference point of the global path (cross-track error)."""

    def add(cost: np.ndarray, x: CostInputs) -> None:
        dist = np.empty(cost.shape)
        pos = np.ascontiguousarray(x.pos, dtype=np.float64)
        mean_path_distance(pos, np.ascontiguousarray(x.path, dtype=np.float64), dist)
        cost += weight * dist

    return add


def clearance_cost(weight: float, distance: float) -> CostTerm:
    """Squared shortfall of the clearance below ``distance``: keeps a buffer beyond the margin."""

    def add(cost: np.ndarray, x: CostInputs) -> None:
        short = np.maximum(distance - x.clearance, 0.0)
        cost += weight * np.einsum("nt,nt->n", short, short) / short.shape[1]

    return add


def default_cost_terms(config: PriestConfig) -> list[CostTerm]:
    terms = [
        residual_cost(config.weight_residual),
        smoothness_cost(config.weight_smoothness),
        tracking_cost(config.weight_tracking),
        path_cost(config.weight_path),
        clearance_cost(config.weight_clearance, config.clearance_distance),
    ]
    return terms


def evaluate(terms: list[CostTerm], inputs: CostInputs) -> np.ndarray:
    cost = np.zeros(inputs.pos.shape[0])
    for term in terms:
        term(cost, inputs)
    return cost
