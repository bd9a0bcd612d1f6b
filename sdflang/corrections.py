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
        centre = tuple((a + b) / 2 for a, b in zip(self.lo, self.hi))
        half = tuple((b - a) / 2 * (1 + GUARD_RELATIVE_SLACK) + GUARD_ABSOLUTE_SLACK for a, b in zip(self.lo, self.hi))
        return centre, half


Correction = Union[ScaledCorrection, GuardedCorrection]
