"""The CPU-independent exp, sin, cos and atan2 against the C library, on the ranges they serve."""

import math
from pathlib import Path

import numba
import numpy as np
import pytest

from crowdnav_bench import fpmath

ROOT = Path(__file__).resolve().parents[1]  # the repository root: subprocesses start there


def ulps(a: float, b: float) -> float:
    return abs(a - b) / math.ulp(b) if b else abs(a)


def test_exp_within_two_ulps():
    rng = np.random.default_rng(0)
    for x in [*rng.uniform(-40.0, 5.0, 4000), -745.0, -1e-300, 0.0, 1.0, 700.0]:
        assert ulps(fpmath.exp(x), math.exp(x)) <= 2.0, x
    assert fpmath.exp(-800.0) == 0.0 and fpmath.exp(800.0) == math.inf
    assert math.isnan(fpmath.exp(math.nan))


def test_sincos_within_tiny_absolute_error():
    rng = np.random.default_rng(1)
    for x in [*rng.uniform(-50.0, 50.0, 4000), 0.0, math.pi, -math.pi / 2, 1e5]:
        s, c = fpmath.sincos(x)
        assert abs(s - math.sin(x)) < 3e-16 * max(1.0, abs(x) / 10) and abs(c - math.cos(x)) < (
            3e-16 * max(1.0, abs(x) / 10)
        ), x


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
def test_atan2_within_three_ulps_and_with_c_signs(scale):
    rng = np.random.default_rng(2)
    for y, x in rng.normal(0.0, scale, (3000, 2)):
        assert ulps(fpmath.atan2(y, x), math.atan2(y, x)) <= 3.0, (y, x)
    for y, x in [(0.0, 0.0), (-0.0, -1.0), (1.0, -0.0), (math.inf, 1.0), (1.0, -math.inf)]:
        assert fpmath.atan2(y, x) == math.atan2(y, x), (y, x)


def test_array_forms_match_the_scalar_ones():
    x = np.linspace(-7.0, 3.0, 101).reshape(101, 1)
    assert np.array_equal(fpmath.exp_array(x), np.array([[fpmath.exp(v)] for v in x[:, 0]]))
    s, c = fpmath.sincos_array(x)
    assert s.shape == x.shape and s[5, 0] == fpmath.sincos(x[5, 0])[0]
    assert fpmath.atan2_array(x, 1.0)[7, 0] == fpmath.atan2(x[7, 0], 1.0)


_SPECIALS = [0.0, -0.0, math.inf, -math.inf, math.nan, 1.0, -1.0, 1e-310, -1e-310, 1e300, -1e300]


@numba.njit
def _scalar_exp(x, out):
    for i in range(x.size):
        out[i] = fpmath.exp(x[i])


@numba.njit
def _scalar_atan2(y, x, out):
    for i in range(y.size):
        out[i] = fpmath.atan2(y[i], x[i])


def _bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a).view(np.int64).tobytes()


def test_vectorised_exp_gives_the_scalar_bits_everywhere():
    """Across the whole range, at the edges of its branch-free interval and of exp's own
    cut-offs, and at the special values (a loop per element, not per series term)."""
    rng = np.random.default_rng(3)
    edges = [-708.0, 709.0, np.nextafter(-708.0, -1e3), np.nextafter(709.0, 1e3), -745.2, -745.3,
             709.78, 709.79, 5e-324, -5e-324]  # fmt: skip
    x = np.concatenate([rng.uniform(-800.0, 800.0, 20000), rng.normal(0.0, 3.0, 20000),
                        np.array(edges + _SPECIALS)])  # fmt: skip
    fast, slow = np.empty_like(x), np.empty_like(x)
    fpmath.exp_into(x, fast)
    _scalar_exp(x, slow)
    assert _bits(fast) == _bits(slow)


def test_vectorised_atan2_gives_the_scalar_bits_everywhere():
    rng = np.random.default_rng(4)
    grid_y, grid_x = (g.ravel() for g in np.meshgrid(_SPECIALS, _SPECIALS))
    y = np.concatenate([rng.normal(0.0, 1.0, 20000), rng.uniform(-1e-3, 1e-3, 5000), grid_y])
    x = np.concatenate([rng.normal(0.0, 1.0, 20000), rng.uniform(-1e-3, 1e-3, 5000), grid_x])
    fast, slow = np.empty_like(x), np.empty_like(x)
    fpmath.atan2_into(y, x, fast)
    _scalar_atan2(y, x, slow)
    assert _bits(fast) == _bits(slow)


_GENERIC_SCRIPT = """
import hashlib
import numpy as np
from crowdnav_bench import fpmath
rng = np.random.default_rng(5)
x, y = rng.normal(0.0, 20.0, 5000), rng.normal(0.0, 1.0, 5000)
a, b = np.empty(5000), np.empty(5000)
fpmath.exp_into(-np.abs(x), a)
fpmath.atan2_into(y, x, b)
print(hashlib.sha256(a.tobytes() + b.tobytes()).hexdigest())
"""


def test_vectorised_forms_give_the_same_bits_when_compiled_for_a_generic_cpu(tmp_path):
    """SSE2-only code (two lanes, floor by a library call) against this host's widest vectors."""
    import os
    import subprocess
    import sys

    def digest(extra: dict) -> str:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / ("-".join(extra) or "host")), **extra)
        out = subprocess.run([sys.executable, "-c", _GENERIC_SCRIPT], env=env, cwd=ROOT,
                             capture_output=True, text=True)  # fmt: skip
        assert out.returncode == 0, out.stderr
        return out.stdout.strip()

    assert digest({}) == digest({"NUMBA_CPU_NAME": "generic"})
