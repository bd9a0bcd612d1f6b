"""The analysis's local Lipschitz corrections as typed data, for the emitters and the reference.

The analysis (:mod:`sdflang.analysis`) decides which nodes' distances are divided by
their Lipschitz bound L; what it decides is one of these frozen values per node. They
hold numbers and expressions (:mod:`sdflang.expr`), never GLSL: the GLSL generator
(:mod:`sdflang.emit_sdf`) writes them, and the float64 evaluator
(:mod:`sdflang.reference`) applies them, each by matching on the type.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from .expr import Expr

# float32 rounding must never shrink a guard box: its half-sizes, as emitted and as
# evaluated, grow by this relative amount plus an absolute one.
GUARD_RELATIVE_SLACK = 1e-6
GUARD_ABSOLUTE_SLACK = 1e-7


@dataclass(frozen=True)
class ScaledCorrection:
    """The node's distance times ``factor`` (1/L: a constant, or an expression on time).

    ``value`` is the factor's bound over all time, for messages and reports.
    """

    factor: Expr
    value: float


@dataclass(frozen=True)
class GuardedCorrection:
    """A correction with a guard box, for a deform whose Jacobian is bounded only near its
    surface: inside the box [lo, hi] grown by ``margin`` the distance is multiplied by
    ``factor`` (1/L, L bounded over that grown box, where every segment from a point to the
    surface stays); outside it, the distance to [lo, hi] with the field's sign, which never
    exceeds the distance to the surface because the surface lies inside [lo, hi].
    """

    factor: Expr
    value: float
    lo: tuple
    hi: tuple
    margin: float

    @property
    def dim(self) -> int:
        return len(self.lo)

    def centre_half(self) -> tuple[tuple, tuple]:
        """The box as centre and half-sizes, the half-sizes grown so that float32 rounding
        never shrinks it (the GLSL and the reference use these same numbers)."""
        return _centre_half(self.lo, self.hi)


def _centre_half(lo: tuple, hi: tuple) -> tuple[tuple, tuple]:
    centre = tuple((a + b) / 2 for a, b in zip(lo, hi))
    half = tuple((b - a) / 2 * (1 + GUARD_RELATIVE_SLACK) + GUARD_ABSOLUTE_SLACK for a, b in zip(lo, hi))
    return centre, half


@dataclass(frozen=True)
class BoxedCorrection:
    """The node's distance times ``factor`` (1/L, L bounded everywhere), but never less than the
    signed distance to the box [lo, hi] that holds the node's solid: ``max(d * factor,
    box distance)``. Both are bounds (the surface lies inside the box; inside it the box's
    distance is negative), so their maximum is one, with the same surface and sign; far from
    the box it is the box's distance, so the correction stays local and empty space is crossed
    at full speed. Unlike a guard's switch it never reads 0 at the box's faces, where a clipped
    ray starts its march.
    """

    factor: Expr
    value: float
    lo: tuple
    hi: tuple

    @property
    def dim(self) -> int:
        return len(self.lo)

    def centre_half(self) -> tuple[tuple, tuple]:
        """The box as centre and half-sizes, grown as a guard box's are (:meth:`GuardedCorrection.centre_half`)."""
        return _centre_half(self.lo, self.hi)


Correction = Union[ScaledCorrection, GuardedCorrection, BoxedCorrection]
