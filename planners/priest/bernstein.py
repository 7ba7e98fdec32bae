"""Bernstein polynomial basis matrices for the PRIEST trajectory parametrisation.

A trajectory axis is x(t) = sum_i c_i B_i(t / T), so positions, velocities and accelerations at
the sample times are the matrix products P c, Pdot c and Pddot c. All three matrices are fixed for
a given degree, horizon and step count, which is what lets the projection share one KKT inverse
across every sample.

Powers are repeated multiplications and the solves are ``linalg``'s numba loops: numpy's float64
``power`` and LAPACK pick CPU-specific kernels whose last bits differ between machines (issue 19).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import comb

import numpy as np

from . import linalg


def bernstein_matrix(degree: int, tau: np.ndarray) -> np.ndarray:
    """Rows B_0..B_degree of the Bernstein basis at normalised times ``tau`` (any real values)."""
    tau = np.asarray(tau, dtype=np.float64).ravel()
    up = np.ones((degree + 1, tau.size))  # up[k] = tau**k, down[k] = (1 - tau)**k
    down = np.ones((degree + 1, tau.size))
    for k in range(1, degree + 1):
        up[k] = up[k - 1] * tau
        down[k] = down[k - 1] * (1.0 - tau)
    binom = np.array([comb(degree, k) for k in range(degree + 1)], dtype=np.float64)
    return (binom[:, None] * up * down[::-1]).T


def _derivative(degree: int, tau: np.ndarray, order: int) -> np.ndarray:
    """d^order/dtau^order of the basis via B'_i^n = n (B_{i-1}^{n-1} - B_i^{n-1})."""
    if order == 0:
        return bernstein_matrix(degree, tau)
    if degree == 0:
        return np.zeros((np.size(tau), 1))
    lower = _derivative(degree - 1, tau, order - 1)  # (len, degree)
    padded = np.pad(lower, ((0, 0), (1, 1)))
    return degree * (padded[:, :-1] - padded[:, 1:])


@dataclass(frozen=True)
class BernsteinBasis:
    """Basis matrices over ``num_steps`` times spread evenly over [0, horizon]."""

    degree: int
    horizon: float
    times: np.ndarray  # (T,)
    P: np.ndarray  # (T, n) positions
    Pdot: np.ndarray  # (T, n) velocities (per second, not per unit tau)
    Pddot: np.ndarray  # (T, n) accelerations
    _fit_map: np.ndarray | None = field(default=None, repr=False, compare=False)  # (n, T)

    @property
    def num_coeffs(self) -> int:
        return self.degree + 1

    @property
    def num_steps(self) -> int:
        return self.times.size

    def rows_at(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(P, Pdot, Pddot) rows at arbitrary times in seconds (used for command extraction)."""
        tau = np.atleast_1d(np.asarray(t, dtype=np.float64)) / self.horizon
        h = self.horizon
        return (
            _derivative(self.degree, tau, 0),
            _derivative(self.degree, tau, 1) / h,
            _derivative(self.degree, tau, 2) / (h * h),
        )

    def fit(self, points: np.ndarray) -> np.ndarray:
        """Least-squares coefficients (2, n) of a (T, 2) point sequence sampled at ``times``
        (normal equations: P has full column rank and P^T P is well conditioned for n = 11)."""
        if self._fit_map is None:
            object.__setattr__(
                self, "_fit_map", linalg.solve(linalg.matmul(self.P.T, self.P), self.P.T)
            )
        return linalg.matmul(self._fit_map, np.asarray(points, dtype=np.float64)).T

    def time_shift(self, dt: float) -> np.ndarray:
        """Matrix S (n, n) with c_shifted = S @ c, i.e. x_shifted(t) = x(t + dt) exactly.

        A shifted degree-n polynomial is again degree n, so interpolating it at n + 1 distinct
        times recovers its coefficients without error.
        """
        n = self.num_coeffs
        tau = np.linspace(0.0, 1.0, n)
        base = bernstein_matrix(self.degree, tau)
        shifted = bernstein_matrix(self.degree, tau + dt / self.horizon)
        return linalg.solve(base, shifted)


def make_basis(degree: int = 10, horizon: float = 5.0, num_steps: int = 50) -> BernsteinBasis:
    """Basis for ``num_steps`` samples from t = 0 to t = horizon inclusive."""
    times = np.linspace(0.0, horizon, num_steps)
    tau = times / horizon
    return BernsteinBasis(
        degree=degree,
        horizon=horizon,
        times=times,
        P=_derivative(degree, tau, 0),
        Pdot=_derivative(degree, tau, 1) / horizon,
        Pddot=_derivative(degree, tau, 2) / (horizon * horizon),
    )
