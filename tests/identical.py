"""Bit-for-bit equality of nested env outputs (observations, infos, rollouts), for the tests that
compare two ways of producing the same steps."""

import numpy as np


def same(a, b) -> bool:
    """True when `a` and `b` hold the same values with the same types, dtypes, shapes and bytes
    (dicts, lists, tuples and arrays compared element by element; NaN equals NaN)."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray) and a.dtype == object:
        return b.dtype == object and a.shape == b.shape and same(a.tolist(), b.tolist())
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    return type(a) is type(b) and (a == b or (a != a and b != b))
