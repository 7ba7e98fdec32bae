"""Batched polar-form projection of Bernstein trajectories onto the constraint set.

For each sample c̄ (both axes, 11 coefficients each) we seek c close to c̄ with A c = b (initial
position/velocity/acceleration and the sample's own end point) and
    pos - obstacle = a d (cos α, sin α), d >= 1      (every obstacle ellipse)
    vel = d_v (cos α_v, sin α_v),          d_v <= v_max
    acc = d_a (cos α_a, sin α_a),          d_a <= a_max.
Alternating minimisation: (1) with (α, d) fixed the problem is an equality-constrained QP whose
KKT matrix is the same for every sample and every iteration, so its inverse is computed once and
the solve is a matmul over a block of samples (fixed-order loops, not BLAS: issue 19); (2)
with c fixed, α and d have closed forms (angle of the offset, clipped length); (3) the
multipliers accumulate the residuals. The multipliers live in
trajectory space (one per constrained row of D c, the scaled-ADMM form), and step (2) projects
the trajectory shifted by them; with coefficient-space multipliers only (11 per axis) the
iteration stalled at large residuals in our scenes (docs/priest.md). With a = b the x and y
problems decouple and share the same matrices.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import linalg
from .bernstein import BernsteinBasis
from .config import PriestConfig
from .kernels import project_batch
from .obstacles import ObstacleField

# Samples per block of kernels.project_batch: a block's arrays (about 100 kB) stay in the cache
# through all iterations. Blocks of 8 to 32 measured alike (docs/priest.md); any size gives
# the same bits, as samples never interact.
BLOCK = 16


@dataclass
class ProjectionResult:
    coeffs: np.ndarray  # (N, 2, n) projected coefficients
    pos: np.ndarray  # (N, 2, T)
    vel: np.ndarray  # (N, 2, T)
    acc: np.ndarray  # (N, 2, T)
    residual_history: np.ndarray  # (inner_iterations, N) |D c - targets| after each iteration
    violation: np.ndarray  # (N,) |D c - Proj(D c)| of the final c: the true constraint residual


class Projector:
    """Precomputes the shared KKT inverse; ``project`` handles any batch size."""

    def __init__(self, basis: BernsteinBasis, config: PriestConfig) -> None:
        self.basis = basis
        self.config = config
        P, Pd, Pdd = basis.P, basis.Pdot, basis.Pddot
        n = basis.num_coeffs
        T = basis.num_steps
        cfg = config
        # Equality rows: position, velocity, acceleration at t = 0 and position at t = T.
        A = np.stack([P[0], Pd[0], Pdd[0], P[-1]])

        def gram(M: np.ndarray) -> np.ndarray:
            return linalg.matmul(M.T, M)

        Q = (
            cfg.sample_weight * np.eye(n)
            + cfg.projection_smoothness * gram(Pdd)
            + cfg.rho_obstacle * gram(P)
            + cfg.rho_velocity * gram(Pd)
            + cfg.rho_acceleration * gram(Pdd)
        )
        kkt = np.block([[Q, A.T], [A, np.zeros((4, 4))]])
        kkt_inv = linalg.inv(kkt)
        m1, m2 = kkt_inv[:n, :n], kkt_inv[:n, n:]
        D = np.vstack([P, Pd, Pdd])  # (3T, n): coefficients -> stacked pos/vel/acc
        rho = np.repeat([cfg.rho_obstacle, cfg.rho_velocity, cfg.rho_acceleration], T)
        # QP solution: c = c_const + (E - u) @ G^T, where E stacks the polar targets and u the
        # scaled multipliers; c_const carries the sample and boundary-value terms.
        self._DT = np.ascontiguousarray(D.T)  # (n, 3T)
        self._G = linalg.matmul(m1, np.ascontiguousarray((rho[:, None] * D).T))  # (n, 3T)
        self._GT = np.ascontiguousarray(self._G.T)  # (3T, n)
        self._sample_map = np.ascontiguousarray((cfg.sample_weight * m1).T)
        self._bc_map = np.ascontiguousarray(m2.T)  # (4, n)
        self.A = A
        self._no_obstacles = ObstacleField.empty(basis.times)

    def boundary_values(self, coeffs: np.ndarray, initial_state: np.ndarray) -> np.ndarray:
        """b (N, 2, 4): initial [pos, vel, acc] per axis (2, 3) and each sample's end point."""
        N = coeffs.shape[0]
        b = np.empty((N, 2, 4))
        b[:, :, :3] = initial_state[None]
        b[:, :, 3] = coeffs[:, :, -1]
        return b

    def project(
        self,
        coeffs: np.ndarray,
        initial_state: np.ndarray,
        obstacles: ObstacleField | None,
        iterations: int | None = None,
    ) -> ProjectionResult:
        """Project samples ``coeffs`` (N, 2, n); ``initial_state`` (2, 3) = [pos, vel, acc] per
        axis. Samples never interact, so a batch equals its samples projected one by one."""
        cfg = self.config
        iterations = cfg.inner_iterations if iterations is None else iterations
        coeffs = np.asarray(coeffs, dtype=np.float64)
        N, _, n = coeffs.shape
        if obstacles is None:
            obstacles = self._no_obstacles
        obstacles.check_steps(self.basis.num_steps)
        args = obstacles.kernel_args
        exact = float(obstacles.dynamic_axis)
        slack = exact + cfg.pair_slack
        cbar = np.ascontiguousarray(coeffs.reshape(2 * N, n))
        b = self.boundary_values(coeffs, np.asarray(initial_state, dtype=np.float64))
        c = np.empty_like(cbar)
        traj = np.empty((2 * N, self._DT.shape[1]))
        hit = obstacles.new_pairs(N)
        res = np.empty(N)
        history = np.empty((iterations, N))
        # One compiled loop nest, samples outside and iterations inside (kernels.project_batch):
        # (1) the QP solve with the shared KKT inverse, c = c_const + (E - u) @ G^T, and
        # traj = c @ D^T; (2) the closed-form α, d of traj + u; (3) u += traj - E. Pedestrian
        # pairs are searched with some slack and reused for a few iterations; the final
        # residual uses a fresh, exact search.
        project_batch(
            cbar, b.reshape(2 * N, 4), self._sample_map, self._bc_map, self._DT, self._G,
            iterations, cfg.pair_refresh, exact, slack, cfg.v_max, cfg.a_max, BLOCK,
            c, traj, hit, history, res, *args,
        )  # fmt: skip
        T = self.basis.num_steps
        t = traj.reshape(N, 2, 3, T)
        return ProjectionResult(
            coeffs=c.reshape(N, 2, n),
            pos=t[:, :, 0],
            vel=t[:, :, 1],
            acc=t[:, :, 2],
            residual_history=history,
            violation=res,
        )
