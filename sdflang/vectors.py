"""Vector values: components and swizzles, GLSL's component-wise math, and the vector functions.

Everything here builds :class:`~sdflang.expr.Expr` values component by component through
:func:`sdflang.expr.apply`, so constants fold, the analysis bounds each component with
the rules it has for the scalar operations, and the GLSL prints the components: a vector
value is never a GLSL vector expression of its own.

* ``v.x``, ``v.y``, ``v.z`` (or ``r``, ``g``, ``b``) read a component; ``p.xz``, ``c.bgr``
  make a vector of 2 or 3 of them, in any order, repeats allowed, letters of one set.
* A math function given vectors works component-wise, as GLSL's do (``abs(v)``,
  ``min(v, 0)``, ``mix(a, b, t)``, ``clamp(v, 0, 1)``); numbers among vectors stand for
  the vector of that number in every component.
* :data:`VECTOR_FUNCTIONS`: ``length``, ``distance``, ``dot``, ``cross``, ``normalize``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Union

from .expr import Expr, Vec, apply

COMPONENT_SETS = ("xyz", "rgb")


def components(letters: str, dim: int) -> Union[tuple[int, ...], str]:
    """The indices a swizzle reads from a vector of ``dim`` components, or the error message."""
    if not 1 <= len(letters) <= 3:
        return f"a swizzle has 1 to 3 components, not {len(letters)} ('{letters}')"
    sets = [s for s in COMPONENT_SETS if all(letter in s for letter in letters)]
    if not sets:
        unknown = next((c for c in letters if not any(c in s for s in COMPONENT_SETS)), None)
        names = ", ".join(COMPONENT_SETS[0][:dim])
        if unknown is not None:
            return f"a vec{dim} has no component '{unknown}' (its components are {names})"
        return f"the swizzle '{letters}' mixes letters of xyz and rgb: use one set"
    letter_set = sets[0]
    indices = tuple(letter_set.index(letter) for letter in letters)
    beyond = next((letters[i] for i, index in enumerate(indices) if index >= dim), None)
    if beyond is not None:
        return f"a vec{dim} has no component '{beyond}' (its components are {', '.join(letter_set[:dim])})"
    return indices


def swizzle(vector: Vec, letters: str) -> Union[Expr, Vec, str]:
    """``vector.letters``: one component (a number) or a vector of them; or the error message."""
    indices = components(letters, vector.dim)
    if isinstance(indices, str):
        return indices
    if len(indices) == 1:
        return vector.items[indices[0]]
    return Vec(tuple(vector.items[i] for i in indices))


def broadcast(values: list) -> Union[list[Vec], str, None]:
    """The arguments of a component-wise call as vectors of one size (numbers repeated), the
    message when their sizes differ, or None when none is a vector (a plain scalar call)."""
    dims = {v.dim for v in values if isinstance(v, Vec)}
    if not dims:
        return None
    if len(dims) > 1:
        return " and ".join(f"a vec{d}" for d in sorted(dims))
    dim = dims.pop()
    return [v if isinstance(v, Vec) else Vec.splat(v, dim) for v in values]


def componentwise(name: str, vectors: list[Vec]) -> Vec:
    """The scalar function or operator ``name`` applied to each component (raises FoldError)."""
    return Vec(tuple(apply(name, *parts) for parts in zip(*(v.items for v in vectors))))


def _cross(a: Vec, b: Vec) -> Vec:
    (ax, ay, az), (bx, by, bz) = a.items, b.items

    def minus(p, q, r, s):
        return apply("-", apply("*", p, q), apply("*", r, s))

    return Vec((minus(ay, bz, az, by), minus(az, bx, ax, bz), minus(ax, by, ay, bx)))


@dataclass(frozen=True)
class VectorFunction:
    """A function of vectors: its arguments (all vectors of one size), what it computes, and
    the sizes it takes (cross only 3)."""

    name: str
    arity: int
    compute: Callable[..., Union[Expr, Vec]]
    doc: str
    sizes: tuple[int, ...] = (2, 3)


VECTOR_FUNCTIONS: dict[str, VectorFunction] = {
    f.name: f
    for f in [
        VectorFunction("length", 1, lambda v: v.length(), "the Euclidean length |v|"),
        VectorFunction("distance", 2, lambda a, b: (a - b).length(), "the distance |a - b|"),
        VectorFunction("dot", 2, lambda a, b: a.dot(b), "the dot product"),
        VectorFunction("cross", 2, _cross, "the cross product of two vec3", sizes=(3,)),
        VectorFunction("normalize", 1, lambda v: v.normalized(),
                       "v / |v| (the zero vector stays zero: its length is taken as at least 1e-18)"),
    ]
}
