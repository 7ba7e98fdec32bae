"""The CPU-independent exp, sin, cos and atan2 against the C library, on the ranges they serve."""

import math

import numpy as np
import pytest

from crowdnav_bench import fpmath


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
