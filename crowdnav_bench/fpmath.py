"""exp, sin, cos and atan2 from + - * / alone, so they give the same bits on every CPU.

numpy's float64 ``exp``, ``arctan2``, ``log``, ``power``, ``arctan`` ... run CPU-specific SIMD
code (AVX-512 vs AVX2 builds differ in the last bit for ~1 input in 1000: issue 19), and glibc's
libm, which ``math.*`` and numba's ``math.*`` call, picks FMA or non-FMA variants of exp, sin,
cos, atan2, log and pow for the CPU (they differ likewise). A planner that samples and ranks
trajectories turns one such bit into a different trial. These versions use IEEE-exact
operations only (numba, no fastmath: no fused multiply-adds, no reassociation), at an error of
about 1 ulp, which is all the planners need.

The series run in Horner form over coefficient tables rounded once here, in Python (IEEE
division, so the same constants everywhere): multiplications, not divisions, in the loops.
Self-contained on purpose: numba's cache (``cache=True``) tracks a kernel's own source file only,
so a kernel that calls these must be recompiled (clear ``__pycache__``) when this file changes.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_LN2_HI = 6.93147180369123816490e-01  # ln 2 with trailing zero bits: n * _LN2_HI is exact
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e00
# pi/2 in three parts of 33 bits each (Cody-Waite): k * part is exact for |k| < 2**20
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050650619224932e-11
_PIO2_3 = 2.02226624879595063154e-21
_INV_PIO2 = 6.36619772367581382433e-01
_PIO2_HI = 1.57079632679489655800e00
_PIO2_LO = 6.12323399573676603587e-17
_PIO4_HI = 7.85398163397448278999e-01
_PIO4_LO = 3.06161699786838301793e-17
_PI_HI = 3.14159265358979311600e00
_PI_LO = 1.22464679914735320717e-16
_TAN_PI8 = 0.41421356237309503  # tan(pi/8)

# Horner coefficients, highest power first: e**r = sum r**k / k! (k <= 14); sin r / r and cos r in
# r**2 (to r**19 and r**20); atan u / u in u**2 (to u**45).
_EXP = tuple(1.0 / math.factorial(k) for k in range(14, -1, -1))
_SIN = tuple((-1.0) ** j / math.factorial(2 * j + 1) for j in range(9, -1, -1))
_COS = tuple((-1.0) ** j / math.factorial(2 * j) for j in range(10, -1, -1))
_ATAN = tuple((-1.0) ** j / (2 * j + 1) for j in range(22, -1, -1))
_EXP_ARRAY = np.array(_EXP)
_ATAN_ARRAY = np.array(_ATAN)
_EXP_FAST = (-708.0, 709.0)  # where exp_into's 2**n is a normal number and no branch is needed


@numba.njit(cache=True)
def exp(x):
    """e**x: x = n ln 2 + r with |r| <= ln2 / 2, Taylor series of e**r to degree 14, times 2**n."""
    if x != x:
        return x
    if x > 709.782712893384:
        return math.inf
    if x < -745.2:
        return 0.0
    n = math.floor(x * _INV_LN2 + 0.5)
    r = (x - n * _LN2_HI) - n * _LN2_LO
    p = 0.0
    for c in _EXP:
        p = p * r + c
    return math.ldexp(p, int(n))


@numba.njit(cache=True)
def _sin_poly(r):
    r2 = r * r
    p = 0.0
    for c in _SIN:
        p = p * r2 + c
    return r * p


@numba.njit(cache=True)
def _cos_poly(r):
    r2 = r * r
    p = 0.0
    for c in _COS:
        p = p * r2 + c
    return p


@numba.njit(cache=True)
def sincos(x):
    """(sin x, cos x) for |x| below about 1e6 (the planners' angles are a few radians)."""
    if not abs(x) < 1e6:
        return math.nan, math.nan
    k = math.floor(x * _INV_PIO2 + 0.5)
    r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_3  # |r| <= pi/4 (+ rounding)
    s = _sin_poly(r)
    c = _cos_poly(r)
    q = int(k) & 3
    if q == 0:
        return s, c
    if q == 1:
        return c, -s
    if q == 2:
        return -s, -c
    return -c, s


@numba.njit(cache=True)
def _atan_unit(t):
    """atan t for 0 <= t <= 1: reduced to |u| <= tan(pi/8) by atan t = pi/4 + atan((t-1)/(t+1))."""
    if t > _TAN_PI8:
        u = (t - 1.0) / (t + 1.0)
        return _PIO4_HI + (_atan_series(u) + _PIO4_LO)
    return _atan_series(t)


@numba.njit(cache=True)
def _atan_series(u):
    u2 = u * u
    p = 0.0
    for c in _ATAN:  # |u| <= tan(pi/8) = 0.4143: 23 terms reach 1e-18
        p = p * u2 + c
    return u * p


@numba.njit(cache=True)
def atan2(y, x):
    """Angle of (x, y) in [-pi, pi], with math.atan2's signs for zeros; NaN in, NaN out."""
    if x != x or y != y:
        return math.nan
    ax = abs(x)
    ay = abs(y)
    if ax == 0.0 and ay == 0.0:
        a = 0.0
    elif ax == math.inf or ay == math.inf:
        if ax == ay:
            a = _PIO4_HI
        elif ay == math.inf:
            a = _PIO2_HI
        else:
            a = 0.0
    elif ax == 0.0:  # straight up or down, whatever the sign of the zero
        return math.copysign(_PIO2_HI, y)
    elif ay <= ax:
        a = _atan_unit(ay / ax)
    else:
        a = _PIO2_HI - (_atan_unit(ax / ay) - _PIO2_LO)
    if math.copysign(1.0, x) < 0.0:
        a = _PI_HI - (a - _PI_LO)
    return math.copysign(a, y)


# The array versions below give the same bits as the scalar functions, element by element, but
# run each step of a series over the whole array before the next step (one loop per Horner
# term). The scalar series is a chain of dependent multiply-adds, slow one element at a time;
# a loop over independent elements is vectorised by LLVM, and + - * / are exact in every SIMD
# lane, so the lanes give the scalar code's bits. Branches become selects between values both
# computed the scalar way; inputs the branch-free path does not cover go through the scalar
# function afterwards. error_model="numpy": no zero-division checks, whose branches would keep
# the loops scalar (no element divides by zero on the paths whose result is kept).


@numba.njit(cache=True, error_model="numpy")
def exp_into(x, out):
    """out[i] = exp(x[i]) for 1-D float64 arrays, bit for bit."""
    k = x.size
    r = np.empty(k)
    n = np.empty(k, dtype=np.int64)
    lo, hi = _EXP_FAST
    for i in range(k):
        xi = min(max(x[i], lo), hi)  # outside: recomputed below
        ni = math.floor(xi * _INV_LN2 + 0.5)
        n[i] = ni
        r[i] = (xi - ni * _LN2_HI) - ni * _LN2_LO
    p = np.zeros(k)
    for c in _EXP_ARRAY:
        for i in range(k):
            p[i] = p[i] * r[i] + c
    scale = ((n + 1023) << 52).view(np.float64)  # 2**n exactly, as ldexp scales
    for i in range(k):
        out[i] = p[i] * scale[i]
    for i in range(k):
        if not lo <= x[i] <= hi:  # NaN too
            out[i] = exp(x[i])


@numba.njit(cache=True, error_model="numpy")
def atan2_into(y, x, out):
    """out[i] = atan2(y[i], x[i]) for 1-D float64 arrays of one size, bit for bit."""
    k = y.size
    u = np.empty(k)
    u2 = np.empty(k)
    swap = np.empty(k, dtype=np.bool_)
    big = np.empty(k, dtype=np.bool_)
    for i in range(k):
        ax, ay = abs(x[i]), abs(y[i])
        sw = ay > ax
        t = (ax / ay) if sw else (ay / ax)
        b = t > _TAN_PI8
        v = ((t - 1.0) / (t + 1.0)) if b else t
        swap[i], big[i], u[i], u2[i] = sw, b, v, v * v
    p = np.zeros(k)
    for c in _ATAN_ARRAY:
        for i in range(k):
            p[i] = p[i] * u2[i] + c
    for i in range(k):
        a = u[i] * p[i]
        a = (_PIO4_HI + (a + _PIO4_LO)) if big[i] else a
        a = (_PIO2_HI - (a - _PIO2_LO)) if swap[i] else a
        a = (_PI_HI - (a - _PI_LO)) if x[i] < 0.0 else a
        out[i] = math.copysign(a, y[i])
    for i in range(k):
        ax, ay = abs(x[i]), abs(y[i])
        if not (0.0 < ax < math.inf and ay < math.inf):  # zeros, infinities, NaN
            out[i] = atan2(y[i], x[i])


@numba.njit(cache=True)
def _exp_flat(x, out):
    exp_into(x, out)


@numba.njit(cache=True)
def _sincos_flat(x, s, c):
    for i in range(x.size):
        s[i], c[i] = sincos(x[i])


@numba.njit(cache=True)
def _atan2_flat(y, x, out):
    atan2_into(y, x, out)


def _flat(x: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64).ravel()


def exp_array(x: np.ndarray) -> np.ndarray:
    """Elementwise ``exp`` of any float array (a new array of the same shape)."""
    x = np.asarray(x, dtype=np.float64)
    out = np.empty(x.size)
    _exp_flat(_flat(x), out)
    return out.reshape(x.shape)


def sincos_array(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Elementwise (sin, cos) of any float array."""
    x = np.asarray(x, dtype=np.float64)
    s = np.empty(x.size)
    c = np.empty(x.size)
    _sincos_flat(_flat(x), s, c)
    return s.reshape(x.shape), c.reshape(x.shape)


def atan2_array(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Elementwise atan2 of two float arrays, broadcast against each other."""
    y, x = np.broadcast_arrays(np.asarray(y, dtype=np.float64), np.asarray(x, dtype=np.float64))
    out = np.empty(y.size)
    _atan2_flat(_flat(y), _flat(x), out)
    return out.reshape(y.shape)
