"""PRIEST: projection-guided sampling optimisation for crowd navigation.

Public API: ``PriestPlanner`` (the planner registered as ``priest``), ``PriestConfig`` (all
settings), ``PriestOptimizer`` with ``PlanningProblem`` and the ``InitialDistribution`` protocol
(CrowdSurfer plugs its learned prior in here), and ``Projector`` (the batched projection).
"""

from crowdnav_bench.planning import register_planner

from .bernstein import BernsteinBasis, make_basis
from .config import PriestConfig
from .obstacles import ObstacleField, downsample_scan, nearest_pedestrians
from .optimizer import (
    GoalDirectedGaussian,
    InitialDistribution,
    PlanningProblem,
    PlanResult,
    PriestOptimizer,
)
from .planner import PriestPlanner
from .projection import ProjectionResult, Projector


def make_planner(**settings: object) -> PriestPlanner:
    """Factory for the planner registry: keyword settings override ``PriestConfig`` fields
    (e.g. ``iterations=2`` for the paper's ablation)."""
    return PriestPlanner(**settings)


register_planner("priest", make_planner)


__all__ = [
    "BernsteinBasis",
    "GoalDirectedGaussian",
    "InitialDistribution",
    "ObstacleField",
    "PlanResult",
    "PlanningProblem",
    "PriestConfig",
    "PriestOptimizer",
    "PriestPlanner",
    "ProjectionResult",
    "Projector",
    "downsample_scan",
    "make_basis",
    "make_planner",
    "nearest_pedestrians",
]
