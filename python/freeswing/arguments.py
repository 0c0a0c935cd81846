"""Checks of integer arguments before they reach the C++ core, whose argument conversion would
otherwise fail with a TypeError (a negative seed) or a silent wrap-around: every bad value is an
InputError naming the argument."""
from __future__ import annotations

import math
import numbers
import operator

from ._core import CAPS, InputError


def check_int(x, name: str, lo: int, hi: float) -> int:
    """``x`` as an int in [lo, hi]; bools, fractions, NaN and strings are refused."""
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, numbers.Real)):
        raise InputError(f"{name}: expected an integer, got {x!r}")
    if isinstance(x, numbers.Real) and not isinstance(x, numbers.Integral):
        if not math.isfinite(x) or x != math.floor(x):
            raise InputError(f"{name}: expected an integer, got {x!r}")
    v = operator.index(x) if isinstance(x, numbers.Integral) else int(float(x))  # exact for big ints
    if v < lo or v > hi:
        raise InputError(f"{name}: {v} is outside [{lo}, {hi:.6g}]")
    return v


def check_seed(seed, name: str = "seed") -> int:
    """A random seed: an integer in [0, 2^64)."""
    return check_int(seed, name, 0, 2**64 - 1)


def check_samples(n, name: str = "samples", cap: str = "map_samples", lo: int = 1) -> int:
    return check_int(n, name, lo, CAPS[cap])
