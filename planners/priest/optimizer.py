"""Cross-entropy sampling optimizer around the batched projection (the PRIEST outer loop).

Each iteration draws samples (Bernstein coefficients), projects them onto the constraints, scores
them, and refits a Gaussian to the best ("elite") projected samples with smoothing; the next
population is drawn from it, plus a few elites kept as they are. The initial population comes
from a pluggable ``InitialDistribution``: a Gaussian around goal-directed guesses by default,
CrowdSurfer's learned prior later.

Every product, factorisation and exponential on this path is ``linalg``/``fpmath`` code, not
BLAS, LAPACK or numpy's SIMD ``exp``: their results depend on the CPU (issue 19).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from crowdnav_bench import fpmath

from . import linalg
from .bernstein import BernsteinBasis, make_basis
from .config import PriestConfig
from .costs import CostInputs, CostTerm, default_cost_terms, evaluate
from .obstacles import ObstacleField
from .projection import ProjectionResult, Projector

_MIN_STD = 0.02  # floor on the refit spread (m), so the population never collapses entirely
_JITTER = 1e-6


@dataclass
class PlanningProblem:
    """One planning instant, everything in the robot frame at that instant."""

    initial_state: np.ndarray  # (2, 3): per axis [position, velocity, acceleration] at t = 0
    subgoal: np.ndarray  # (2,)
    path: np.ndarray  # (K, 2) reference points of the global path
    obstacles: ObstacleField | None = None
    warm_start: np.ndarray | None = None  # (2, n) previous plan re-expressed in this frame


class InitialDistribution(Protocol):
    """Supplies the first population as Bernstein coefficients (num, 2, degree + 1)."""

    def sample(
        self, problem: PlanningProblem, num: int, rng: np.random.Generator
    ) -> np.ndarray: ...


class GoalDirectedGaussian:
    """Gaussian samples around a fan of straight guesses towards the sub-goal, the global path
    and the previous plan. The noise is correlated along the coefficients (smooth curves)."""

    def __init__(self, basis: BernsteinBasis, config: PriestConfig) -> None:
        self.basis = basis
        self.config = config
        n = basis.num_coeffs
        # Inverse of a second-difference penalty: perturbations that bend rather than zig-zag.
        d2 = np.diff(np.eye(n), 2, axis=0)
        cov = linalg.inv(linalg.matmul(d2.T, d2) + 1e-2 * np.eye(n))
        cov /= cov.diagonal().max()
        self._noise_chol_t = np.ascontiguousarray(linalg.cholesky(cov + _JITTER * np.eye(n)).T)

    def guesses(self, problem: PlanningProblem) -> np.ndarray:
        cfg = self.config
        n = self.basis.num_coeffs
        ramp = np.linspace(0.0, 1.0, n)  # coefficients of a straight constant-speed line
        reach = 0.95 * cfg.v_max * cfg.horizon
        dist = float(np.hypot(*problem.subgoal))
        bearing = fpmath.atan2(problem.subgoal[1], problem.subgoal[0]) if dist > 1e-6 else 0.0
        length = min(max(dist, 0.5), reach)
        half = 0.5 * cfg.guess_angle_span
        angles = bearing + np.linspace(-half, half, cfg.num_guess_angles)
        sin, cos = fpmath.sincos_array(angles)
        ends = [length * np.stack([cos, sin], axis=1)]
        ends.append(0.6 * ends[0])
        if dist < 0.5:  # at the goal: also offer staying put
            ends.append(problem.subgoal[None])
        ends = np.concatenate(ends)
        out = [ends[:, :, None] * ramp[None, None, :]]
        out.append(self._path_guess(problem)[None])
        if problem.warm_start is not None:
            out.append(problem.warm_start[None])
        return np.concatenate(out)

    def _path_guess(self, problem: PlanningProblem) -> np.ndarray:
        """The global path walked at 0.8 v_max, fitted to the basis."""
        pts = np.vstack([np.zeros((1, 2)), problem.path])
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
        s = np.minimum(0.8 * self.config.v_max * self.basis.times, arc[-1])
        walk = np.stack([np.interp(s, arc, pts[:, 0]), np.interp(s, arc, pts[:, 1])], axis=1)
        return self.basis.fit(walk)

    def sample(self, problem: PlanningProblem, num: int, rng: np.random.Generator) -> np.ndarray:
        guesses = self.guesses(problem)
        base = guesses[np.arange(num) % len(guesses)]
        n = base.shape[-1]
        noise = linalg.matmul(rng.standard_normal(base.shape).reshape(-1, n), self._noise_chol_t)
        return base + self.config.sampling_std * noise.reshape(base.shape)


@dataclass
class PlanResult:
    coeffs: np.ndarray  # (2, n) chosen trajectory
    pos: np.ndarray  # (T, 2) chosen positions
    vel: np.ndarray  # (T, 2)
    acc: np.ndarray  # (T, 2)
    cost: float
    violation: float
    samples: np.ndarray  # (N, T, 2) first population, before projection
    projected: np.ndarray  # (N, T, 2) last population, after projection
    costs: np.ndarray  # (N,) costs of the last population
    residual_history: np.ndarray  # (inner, N) projection residuals of the last iteration
    best_cost_history: list[float] = field(default_factory=list)


class PriestOptimizer:
    def __init__(
        self,
        config: PriestConfig | None = None,
        initial: InitialDistribution | None = None,
        cost_terms: list[CostTerm] | None = None,
    ) -> None:
        self.config = config or PriestConfig()
        cfg = self.config
        self.basis = make_basis(cfg.degree, cfg.horizon, cfg.num_steps)
        self.projector = Projector(self.basis, cfg)
        self.initial = initial or GoalDirectedGaussian(self.basis, cfg)
        self.cost_terms = cost_terms if cost_terms is not None else default_cost_terms(cfg)

    def score(self, proj: ProjectionResult, problem: PlanningProblem) -> np.ndarray:
        cfg = self.config
        if problem.obstacles is None:
            clearance = np.full(proj.pos[:, 0].shape, np.inf)
        else:
            clearance = problem.obstacles.clearance(
                proj.pos[:, 0], proj.pos[:, 1], cap=cfg.clearance_distance
            )
        inputs = CostInputs(
            proj.pos, proj.vel, proj.acc, proj.violation, clearance, problem.subgoal, problem.path
        )
        return evaluate(self.cost_terms, inputs)

    def optimize(
        self,
        problem: PlanningProblem,
        rng: np.random.Generator,
        initial_coeffs: np.ndarray | None = None,
        iterations: int | None = None,
    ) -> PlanResult:
        """Run the CEM loop. ``initial_coeffs`` (N, 2, n) replaces the initial distribution."""
        cfg = self.config
        iterations = cfg.iterations if iterations is None else iterations
        if initial_coeffs is None:
            samples = self.initial.sample(problem, cfg.num_samples, rng)
        else:
            samples = np.asarray(initial_coeffs, dtype=np.float64)
        first = samples
        num = samples.shape[0]
        mean = cov = None
        best: tuple[float, int, object] | None = None
        history: list[float] = []
        for it in range(iterations):
            proj = self.projector.project(samples, problem.initial_state, problem.obstacles)
            cost = self.score(proj, problem)
            i = int(np.argmin(cost))
            if best is None or cost[i] < best[0]:
                best = (float(cost[i]), i, proj)
            history.append(best[0])
            if it == iterations - 1:
                break
            samples, mean, cov = self._resample(proj.coeffs, cost, mean, cov, num, rng)
        cost_best, i, bp = best
        P = self.basis.P
        return PlanResult(
            coeffs=bp.coeffs[i],
            pos=bp.pos[i].T,
            vel=bp.vel[i].T,
            acc=bp.acc[i].T,
            cost=cost_best,
            violation=float(bp.violation[i]),
            samples=linalg.matmul(first.reshape(-1, P.shape[1]), P.T)
            .reshape(first.shape[0], 2, -1)
            .transpose(0, 2, 1),
            projected=proj.pos.transpose(0, 2, 1),
            costs=cost,
            residual_history=proj.residual_history,
            best_cost_history=history,
        )

    def _resample(self, coeffs, cost, mean, cov, num, rng):
        """Elites -> weighted mean/covariance, smoothed with the previous fit -> new population."""
        cfg = self.config
        k = min(cfg.num_elites, len(cost))
        elite = np.argsort(cost, kind="stable")[:k]
        c = cost[elite]
        scale = cfg.temperature * (c.mean() - c[0]) + 1e-9
        w = fpmath.exp_array(-(c - c[0]) / scale)
        w /= w.sum()
        flat = coeffs[elite].reshape(k, -1)
        m_new = linalg.matmul(w[None], flat)[0]
        dev = flat - m_new
        cov_new = linalg.matmul(np.ascontiguousarray((dev * w[:, None]).T), dev)
        if mean is None:
            mean, cov = m_new, cov_new
        else:
            s = cfg.smoothing
            mean = (1.0 - s) * mean + s * m_new
            cov = (1.0 - s) * cov + s * cov_new
        dim = flat.shape[1]
        chol_t = linalg.cholesky(cov + (_MIN_STD * _MIN_STD) * np.eye(dim)).T
        keep = min(cfg.keep_elites, k)
        fresh = mean + linalg.matmul(rng.standard_normal((num - keep, dim)), chol_t)
        samples = np.concatenate([flat[:keep], fresh]).reshape(num, *coeffs.shape[1:])
        return samples, mean, cov
