"""Small dense linear algebra for PRIEST in fixed-order numba loops, instead of BLAS/LAPACK.

numpy hands ``@``, ``np.linalg.*`` and ``einsum(optimize=...)`` to OpenBLAS, which picks its
kernels for the CPU at run time (Haswell FMA, SkylakeX AVX-512, Sandybridge without FMA, ...):
each kernel sums in its own order and fuses multiply-adds or not, so the last bits of a product
depend on the machine, and a sampling planner amplifies them into different trials (issue 19).
Here every output element is one sum in index order, ``s = 0; s += a[i, k] * b[k, j]`` for
k = 0, 1, ..., written as separate multiplies and adds.

Why that gives the same bits on every x86-64 CPU: numba compiles without fastmath, so LLVM may
neither reassociate the sums nor contract a * b + c into a fused multiply-add (numba sets the
``contract`` flag only under fastmath; tests/planners/test_kernel_independence.py checks the
host assembly for vfmadd). LLVM may still vectorise across j (independent elements), which
changes no result. The kernels are compiled per CPU (NUMBA_CPU_NAME), and the tests compare
``generic`` builds against host builds bit for bit.

Self-contained on purpose: numba's cache (``cache=True``) tracks a kernel's own source file only.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def matmul_add_into(a, b, out):
    """out += a @ b, continuing each element's sum from its current value in index order k.

    Rows of b are streamed four at a time: o = (((o + a0 b0) + a1 b1) + a2 b2) + a3 b3 is the
    same sequence of roundings as four single steps, with a quarter of the loads and stores of
    ``out``; the j loop vectorises across independent elements. Fastest when b's rows are long
    (the projection passes its products in whichever orientation makes them so)."""
    m, p = a.shape
    n = b.shape[1]
    k4 = p - p % 4
    for i in range(m):
        for k in range(0, k4, 4):
            a0, a1, a2, a3 = a[i, k], a[i, k + 1], a[i, k + 2], a[i, k + 3]
            for j in range(n):
                out[i, j] = (
                    ((out[i, j] + a0 * b[k, j]) + a1 * b[k + 1, j]) + a2 * b[k + 2, j]
                ) + a3 * b[k + 3, j]
        rest = p - k4  # the last 1-3 rows of b in one pass too, still left to right
        if rest == 3:
            a0, a1, a2 = a[i, k4], a[i, k4 + 1], a[i, k4 + 2]
            for j in range(n):
                out[i, j] = ((out[i, j] + a0 * b[k4, j]) + a1 * b[k4 + 1, j]) + a2 * b[k4 + 2, j]
        elif rest == 2:
            a0, a1 = a[i, k4], a[i, k4 + 1]
            for j in range(n):
                out[i, j] = (out[i, j] + a0 * b[k4, j]) + a1 * b[k4 + 1, j]
        elif rest == 1:
            a0 = a[i, k4]
            for j in range(n):
                out[i, j] = out[i, j] + a0 * b[k4, j]


@numba.njit(cache=True)
def matmul_into(a, b, out):
    """out = a @ b for 2-D float64 arrays, each element summed over k in index order from 0."""
    out[:] = 0.0
    matmul_add_into(a, b, out)


@numba.njit(cache=True)
def cholesky(a):
    """Lower-triangular L with L @ L.T = a (symmetric positive definite), row by row."""
    n = a.shape[0]
    L = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            s = a[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if not s > 0.0:
                    raise ValueError("cholesky: matrix is not positive definite")
                L[i, i] = np.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    return L


@numba.njit(cache=True)
def solve(a, b):
    """x with a @ x = b (b 2-D) by Gaussian elimination with partial pivoting (first largest
    pivot wins ties, so the row order is fixed too)."""
    n = a.shape[0]
    m = b.shape[1]
    A = a.copy()
    X = b.copy()
    for col in range(n):
        piv = col
        big = abs(A[col, col])
        for r in range(col + 1, n):
            if abs(A[r, col]) > big:
                big = abs(A[r, col])
                piv = r
        if big == 0.0:
            raise ValueError("solve: matrix is singular")
        if piv != col:
            for j in range(n):
                A[col, j], A[piv, j] = A[piv, j], A[col, j]
            for j in range(m):
                X[col, j], X[piv, j] = X[piv, j], X[col, j]
        for r in range(col + 1, n):
            f = A[r, col] / A[col, col]
            if f == 0.0:
                continue
            for j in range(col, n):
                A[r, j] -= f * A[col, j]
            for j in range(m):
                X[r, j] -= f * X[col, j]
    for col in range(n - 1, -1, -1):
        for j in range(m):
            s = X[col, j]
            for k in range(col + 1, n):
                s -= A[col, k] * X[k, j]
            X[col, j] = s / A[col, col]
    return X


def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b for 2-D arrays (a 1-D ``b`` is treated as a column and the result flattened)."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    vector = b.ndim == 1
    b = np.ascontiguousarray(b.reshape(-1, 1) if vector else b)
    if a.ndim != 2 or a.shape[1] != b.shape[0]:
        raise ValueError(f"matmul: shapes {a.shape} and {b.shape} do not chain")
    out = np.empty((a.shape[0], b.shape[1]))
    matmul_into(a, b, out)
    return out.ravel() if vector else out


def inv(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.float64)
    return solve(a, np.eye(a.shape[0]))
