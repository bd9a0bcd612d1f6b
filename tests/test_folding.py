"""Constant folding on plain floats (sdflang.expr.apply) gives numpy's float64 results bit for bit.

Folding the arithmetic operators, min, max and abs skips numpy for speed; numpy's ufuncs are
the reference here, signs of zeros and overflow (a fold error) included.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sdflang.expr import FUNCTIONS, OPERATORS, Const, FoldError, apply

NUMBERS = st.one_of(st.sampled_from([0.0, -0.0, 1.0, -1.0, 3.4e38, -3.4e38, 1e-45, 1e308]),
                    st.floats(allow_nan=False, allow_infinity=False))
NAMES = ["+", "-", "*", "/", "neg", "min", "max", "abs"]


def _numpy(name: str, values: list[float]):
    function = OPERATORS.get(name) or FUNCTIONS[name]
    problem = function.domain(*values)
    if problem:
        return None
    with np.errstate(all="ignore"):
        result = float(function.numpy(*[np.float64(v) for v in values]))
    return result if math.isfinite(result) else None


@settings(max_examples=500, deadline=None)
@given(name=st.sampled_from(NAMES), a=NUMBERS, b=NUMBERS)
def test_folding_matches_numpy_bit_for_bit(name, a, b):
    values = [a] if name in ("neg", "abs") else [a, b]
    expected = _numpy(name, values)
    try:
        folded = apply(name, *[Const(v) for v in values])
    except FoldError:
        assert expected is None, (name, values, expected)
        return
    assert expected is not None, (name, values, folded)
    assert math.copysign(1.0, folded.value) == math.copysign(1.0, expected) and folded.value == expected, (
        name, values, folded.value, expected)
