"""The analysis's local Lipschitz corrections as typed data, for the emitters and the reference.

The analysis (:mod:`sdflang.analysis`) decides which nodes' distances are divided by
their Lipschitz bound L; what it decides is one of these frozen values per node. They
hold numbers and expressions (:mod:`sdflang.expr`), never GLSL: the GLSL generator
(:mod:`sdflang.emit_sdf`) writes them, and the float64 evaluator
(:mod:`sdflang.reference`) applies them, each by matching on the type.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Union

from .expr import FLOAT32_MAX, Expr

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
    """(Beyond float32's range, a box of a huge shape, each number is the largest float32 of its
    sign: the box still holds every float32 point it held, and GLSL can write it.)"""
    centre = tuple(_within_float32((a + b) / 2) for a, b in zip(lo, hi))
    half = tuple(_within_float32((b - a) / 2 * (1 + GUARD_RELATIVE_SLACK) + GUARD_ABSOLUTE_SLACK)
                 for a, b in zip(lo, hi))
    return centre, half


def _within_float32(value: float) -> float:
    return max(-FLOAT32_MAX, min(FLOAT32_MAX, value))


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


@dataclass(frozen=True)
class TwistBound:
    """A twist's local Lipschitz bound (its catalogue entry's ``local`` rule): the twist about Y
    at ``rate`` k (radians per unit of height, an expression that may read time), its surface
    within ``radius`` R of the Y axis.

    The untwisting map's Jacobian at a point at distance rho from the axis is a rotation times
    the shear [[I, k w], [0, 1]] with |w| = rho, of largest singular value
    sigma(k rho) = (k rho + sqrt(4 + (k rho)^2)) / 2. Along a unit direction v = (v_h, v_y) it
    stretches by |J v| = |(v_h + w v_y, v_y)|: with s = k rho and c = |v_y|,
    |J v|^2 = 1 + (s c)^2 + 2 v_y (v_h . w) <= 1 + (s c)^2 + 2 s c sqrt(1 - c^2), equal where v_h
    lies along w (so no smaller bound holds for every heading), and never above sigma(s)^2 (its
    largest over c) or (1 + s c)^2. Let D be the distance from p to the twist's surface, reached at
    x (rho(x) <= R). On the segment from p to x, rho <= rho(p) + D and, rho being convex,
    rho <= max(rho(p), R). The operand's field f is a bound (|f(q)| <= its distance to its
    surface), so |d(p)| = |f(T p)| <= |T p - T x| <= sigma(k m(D)) D with
    m(D) = min(rho(p) + D, max(rho(p), R)). If D >= |d| then D >= |d| / sigma(...) as sigma >= 1;
    else m(D) <= m(|d|). Either way D >= |d| / sigma(k m(|d|)): a bound at every point, never
    more than the global 1/L where rho(p) <= R. Along a marched ray the same argument with the
    first crossing of the ray (either way) in place of x and |J v| in place of sigma gives the
    distance along the ray, which is all a sphere tracer's step (and Keinert's overlap test, on
    intervals of the ray) needs.
    """

    rate: Expr
    radius: float


@dataclass(frozen=True)
class TwistCorrection:
    """A twist's distance over its local Lipschitz bound (:class:`TwistBound`) at the point.

    ``factor`` and ``value`` are the global 1/L over the twist's radius (the step limit and the
    hit tolerance read them; the local bound is never larger where the surface can be). With a
    box [lo, hi] (the twist's solid, grown), the value is never below the signed distance to it,
    as :class:`BoxedCorrection`'s. ``ray_axis``: the twist's Y axis in the scene's coordinates
    where the twist's point is the scene's point moved rigidly (a unit vector), so that a march
    may bound the field along its ray alone (the stretch along it, with c = |v . axis|); None: the
    bound in every direction only.
    """

    factor: Expr
    value: float
    bound: TwistBound
    lo: Optional[tuple] = None
    hi: Optional[tuple] = None
    ray_axis: Optional[tuple] = None

    @property
    def dim(self) -> int:
        return 3

    @property
    def boxed(self) -> bool:
        return self.lo is not None

    def centre_half(self) -> tuple[tuple, tuple]:
        """The box as centre and half-sizes, grown as a guard box's are (:meth:`GuardedCorrection.centre_half`)."""
        return _centre_half(self.lo, self.hi)


Correction = Union[ScaledCorrection, GuardedCorrection, BoxedCorrection, TwistCorrection]
