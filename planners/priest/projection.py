"""Batched polar-form projection of Bernstein trajectories onto the constraint set.

For each sample c̄ (both axes, 11 coefficients each) we seek c close to c̄ with A c = b (initial
position/velocity/acceleration and the sample's own end point) and
    pos - obstacle = a d (cos α, sin α), d >= 1      (every obstacle ellipse)
    vel = d_v (cos α_v, sin α_v),          d_v <= v_max
    acc = d_a (cos α_a, sin α_a),          d_a <= a_max.
Alternating minimisation: (1) with (α, d) fixed the problem is an equality-constrained QP whose
KKT matrix is the same for every sample and every iteration, so its inverse is computed once and
the solve is a matmul over the batch; (2) with c fixed, α and d have closed forms (angle of the
offset, clipped length); (3) the multipliers accumulate the residuals. The multipliers live in
trajectory space (one per constrained row of D c, the scaled-ADMM form), and step (2) projects
the trajectory shifted by them; with coefficient-space multipliers only (11 per axis) the
iteration stalled at large residuals in our scenes (docs/priest.md). With a = b the x and y
problems decouple and share the same matrices.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bernstein import BernsteinBasis
from .config import PriestConfig
from .obstacles import ObstacleField

Pairs = tuple[np.ndarray, np.ndarray]


@dataclass
class ProjectionResult:
    coeffs: np.ndarray  # (N, 2, n) projected coefficients
    pos: np.ndarray  # (N, 2, T)
    vel: np.ndarray  # (N, 2, T)
    acc: np.ndarray  # (N, 2, T)
    residual_history: np.ndarray  # (inner_iterations, N) |D c - targets| after each iteration
    violation: np.ndarray  # (N,) |D c - Proj(D c)| of the final c: the true constraint residual


def _clip_norms(v: np.ndarray, limits: np.ndarray, out: np.ndarray) -> None:
    """Polar update for norm bounds on (N, 2, K, T) rows [vx, vy]: α = atan2(vy, vx) and
    d = min(|v|, limit), i.e. v scaled down to the limit; ``limits`` is (K, 1)."""
    scale = v[:, 0] * v[:, 0]
    scale += v[:, 1] * v[:, 1]
    np.sqrt(scale, out=scale)
    np.maximum(scale, limits, out=scale)
    np.divide(limits, scale, out=scale)
    np.multiply(v, scale[:, None], out=out)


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
        Q = (
            cfg.sample_weight * np.eye(n)
            + cfg.projection_smoothness * Pdd.T @ Pdd
            + cfg.rho_obstacle * P.T @ P
            + cfg.rho_velocity * Pd.T @ Pd
            + cfg.rho_acceleration * Pdd.T @ Pdd
        )
        kkt = np.block([[Q, A.T], [A, np.zeros((4, 4))]])
        kkt_inv = np.linalg.inv(kkt)
        m1, m2 = kkt_inv[:n, :n], kkt_inv[:n, n:]
        D = np.vstack([P, Pd, Pdd])  # (3T, n): coefficients -> stacked pos/vel/acc
        rho = np.repeat([cfg.rho_obstacle, cfg.rho_velocity, cfg.rho_acceleration], T)
        # QP solution: c = c_const + (E - u) @ G^T, where E stacks the polar targets and u the
        # scaled multipliers; c_const carries the sample and boundary-value terms.
        self._DT = np.ascontiguousarray(D.T)  # (n, 3T)
        self._GT = np.ascontiguousarray((m1 @ (rho[:, None] * D).T).T)  # (3T, n)
        self._sample_map = np.ascontiguousarray((cfg.sample_weight * m1).T)
        self._bc_map = np.ascontiguousarray(m2.T)  # (4, n)
        self.A = A
        self._limits = np.array([[cfg.v_max], [cfg.a_max]])

    def boundary_values(self, coeffs: np.ndarray, initial_state: np.ndarray) -> np.ndarray:
        """b (N, 2, 4): initial [pos, vel, acc] per axis (2, 3) and each sample's end point."""
        N = coeffs.shape[0]
        b = np.empty((N, 2, 4))
        b[:, :, :3] = initial_state[None]
        b[:, :, 3] = coeffs[:, :, -1]
        return b

    def _targets(
        self, traj: np.ndarray, obstacles: ObstacleField | None, pairs: Pairs | None = None
    ) -> np.ndarray:
        """Closed-form (α, d) step: the constraint-satisfying targets E for each row of D c."""
        T = self.basis.num_steps
        t = traj.reshape(-1, 2, 3, T)
        E = np.empty_like(t)
        px, py = t[:, 0, 0], t[:, 1, 0]
        if obstacles is None:
            E[:, 0, 0], E[:, 1, 0] = px, py
        else:
            cx, cy = obstacles.corrections(px, py, pairs)
            E[:, 0, 0], E[:, 1, 0] = px + cx, py + cy
        _clip_norms(t[:, :, 1:], self._limits, E[:, :, 1:])
        return E.reshape(traj.shape)

    def project(
        self,
        coeffs: np.ndarray,
        initial_state: np.ndarray,
        obstacles: ObstacleField | None,
        iterations: int | None = None,
    ) -> ProjectionResult:
        """Project samples ``coeffs`` (N, 2, n); ``initial_state`` (2, 3) = [pos, vel, acc] per
        axis. Samples never interact, so a batch equals its samples projected one by one."""
        iterations = self.config.inner_iterations if iterations is None else iterations
        coeffs = np.asarray(coeffs, dtype=np.float64)
        N, _, n = coeffs.shape
        cbar = coeffs.reshape(2 * N, n)
        b = self.boundary_values(coeffs, np.asarray(initial_state, dtype=np.float64))
        c_const = cbar @ self._sample_map + b.reshape(2 * N, 4) @ self._bc_map
        traj = cbar @ self._DT
        E = self._targets(traj, obstacles)
        u = np.zeros_like(traj)
        history = np.empty((iterations, N))
        c = cbar
        refresh = self.config.pair_refresh
        pairs = None
        for k in range(iterations):
            c = c_const + (E - u) @ self._GT  # (1) QP solve with the shared KKT inverse
            traj = c @ self._DT
            shifted = traj + u
            if obstacles is not None and obstacles.num_dynamic and k % refresh == 0:
                # Searching pedestrian pairs costs more than using them: search with some slack
                # and reuse for a few iterations. The final violation uses a fresh search.
                t = shifted.reshape(N, 2, 3, -1)
                reach = obstacles.dynamic_axis + self.config.pair_slack
                pairs = obstacles.dynamic_pairs(t[:, 0, 0], t[:, 1, 0], reach)
            E = self._targets(shifted, obstacles, pairs)  # (2) closed-form α, d
            r = traj - E
            u += r  # (3) multiplier update with the residuals
            history[k] = self._norms(r, N)
        violation = self._norms(traj - self._targets(traj, obstacles), N)
        T = self.basis.num_steps
        t = traj.reshape(N, 2, 3, T)
        return ProjectionResult(
            coeffs=c.reshape(N, 2, n),
            pos=t[:, :, 0],
            vel=t[:, :, 1],
            acc=t[:, :, 2],
            residual_history=history,
            violation=violation,
        )

    @staticmethod
    def _norms(r: np.ndarray, N: int) -> np.ndarray:
        """Per-sample Euclidean norm of stacked (2N, 3T) residual rows."""
        return np.sqrt(np.einsum("ij,ij->i", r, r).reshape(N, 2).sum(axis=1))
