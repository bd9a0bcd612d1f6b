"""Where a deform's surface can be, and how much its map can stretch there.

``deform(s, g)`` reads s at g(p). The points whose image meets the operand's box are found by
branch and bound over a cube [-E, E]^n, with cells of a grid whose outer layers reach to
infinity to tell whether any lie beyond it. "Nothing found in the cube" never means "absent":
while the cube holds none of them and the outer cells may, the cube grows (E times 8, up to
:data:`LARGEST_EXTENT`); if they are still beyond, the region is unknown and only a bound over
all of space (or none) is given, with a warning.

Work budget. Every cell evaluation of the map costs one unit per operation of the map's
expression (its Jacobian: one per operation and coordinate). A deform's search and Jacobian
bound together draw at most :data:`WORK_BUDGET` units: past it the search stops refining (its
coarser cells still contain the preimage) and the Jacobian is bounded over fewer, larger cells
(a larger but still sound bound), and a warning says so. The budget counts work, not seconds,
so the result does not depend on the machine.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from . import interval as iv
from .boxes import INF, Box
from .expr import Expr, Op

# Half the side of the first cube searched for a deform's surface (scene units; the camera of
# the examples sits within 3), the factor it grows by and the largest it grows to.
DEFORM_EXTENT = 4.0
EXTENT_GROWTH = 8.0
LARGEST_EXTENT = 4.0 * 8.0 ** 6
# Branch-and-bound depth of that search (cells per axis: 2**depth), cells per axis over which
# a deform's Jacobian is bounded, and the depth of the outer grid.
DEFORM_DEPTH = {2: 9, 3: 6}
JACOBIAN_CELLS = {2: 96, 3: 24}
OUTER_DEPTH = {2: 5, 3: 4}
# Units of work (cell evaluations times operations of the map) one deform may use.
WORK_BUDGET = 4_000_000


def expression_size(expr: Expr) -> int:
    """The number of operations in an expression (shared subtrees counted each time they occur)."""
    count, stack = 0, [expr]
    while stack:
        item = stack.pop()
        count += 1
        if isinstance(item, Op):
            stack.extend(item.args)
    return count


@dataclass
class Budget:
    """The work one deform's analysis may still do; ``spent`` becomes true once it ran out."""

    left: float
    exhausted: bool = False

    def take(self, units: float) -> bool:
        if units > self.left:
            self.exhausted = True
            return False
        self.left -= units
        return True


@dataclass(frozen=True)
class DeformRegion:
    """``box``: contains every point whose image meets the target (may be unbounded);
    ``contained``: those points are known to lie in a bounded box; ``searched``: the part found
    within the searched cube (where the Jacobian is bounded when not contained); ``extent``: the
    half side of that cube; ``known``: false when the cube held none of them but the outer cells
    might (the region is then unknown)."""

    box: Box
    contained: bool
    searched: Box
    extent: float
    known: bool = True


def map_size(components) -> int:
    return sum(expression_size(c) for c in components)


def meets(components, lo: np.ndarray, hi: np.ndarray, target: Box) -> np.ndarray:
    """Cells [lo, hi] (rows) whose image under the map may meet the target box."""
    coords = [iv.Interval(lo[:, k].copy(), hi[:, k].copy()) for k in range(lo.shape[1])]
    keep = np.ones(len(lo), dtype=bool)
    for axis, component in enumerate(components):
        value = iv.evaluate(component, coords)
        value_lo = np.broadcast_to(value.lo, keep.shape)
        value_hi = np.broadcast_to(value.hi, keep.shape)
        keep &= (value_hi >= target.lo[axis]) & (value_lo <= target.hi[axis])
    return keep


def split(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every cell cut in half along every axis (2**dim children each)."""
    dim = lo.shape[1]
    mid = (lo + hi) / 2.0
    out_lo, out_hi = [], []
    for corner in range(1 << dim):
        cell_lo = lo.copy()
        cell_hi = hi.copy()
        for axis in range(dim):
            if corner >> axis & 1:
                cell_lo[:, axis] = mid[:, axis]
            else:
                cell_hi[:, axis] = mid[:, axis]
        out_lo.append(cell_lo)
        out_hi.append(cell_hi)
    return np.concatenate(out_lo), np.concatenate(out_hi)


def _search_box(components, target: Box, within: Box, budget: Budget) -> Box:
    """The box around the cells of ``within`` (bounded) whose image may meet the target. When the
    budget runs out the cells kept so far are used: coarser, but they contain every such point."""
    dim = within.dim
    size = map_size(components)
    lo = np.array([within.lo], dtype=np.float64)
    hi = np.array([within.hi], dtype=np.float64)
    for level in range(DEFORM_DEPTH[dim] + 1):
        if not budget.take(len(lo) * size):
            break
        keep = meets(components, lo, hi, target)
        lo, hi = lo[keep], hi[keep]
        if len(lo) == 0 or level == DEFORM_DEPTH[dim]:
            break
        lo, hi = split(lo, hi)
    if len(lo) == 0:
        return Box.empty(dim)
    return Box(tuple(lo.min(axis=0)), tuple(hi.max(axis=0)))


def _outer_cells(components, target: Box, dim: int, extent: float, budget: Budget) -> Optional[Box]:
    """The box around the cells outside the cube (reaching to infinity) whose image meets the
    target; None when none does. Always evaluated (soundness needs it); its work is counted."""
    pieces = 2 ** OUTER_DEPTH[dim]
    edges = np.concatenate([[-INF], np.linspace(-extent, extent, pieces + 1), [INF]])
    index = np.stack(np.meshgrid(*[np.arange(len(edges) - 1)] * dim, indexing="ij"), axis=-1).reshape(-1, dim)
    outer = np.any((index == 0) | (index == len(edges) - 2), axis=1)
    index = index[outer]
    cell_lo, cell_hi = edges[index], edges[index + 1]
    budget.left -= len(cell_lo) * map_size(components)
    hits = meets(components, cell_lo, cell_hi, target)
    if not hits.any():
        return None
    return Box(tuple(cell_lo[hits].min(axis=0)), tuple(cell_hi[hits].max(axis=0)))


def search(components, target: Box, dim: int, budget: Budget) -> DeformRegion:
    """Where the points whose image under the map meets ``target`` can be."""
    if target.is_empty:
        return DeformRegion(Box.empty(dim), True, Box.empty(dim), DEFORM_EXTENT)
    extent = DEFORM_EXTENT
    while True:
        found = _search_box(components, target, Box((-extent,) * dim, (extent,) * dim), budget)
        beyond = _outer_cells(components, target, dim, extent, budget)
        if extent > DEFORM_EXTENT and not found.is_empty:
            # Found in a grown cube, whose cells are coarse: search again within what was found.
            found = _search_box(components, target, found, budget)
        if beyond is None:
            return DeformRegion(found, True, found, extent)
        if not found.is_empty:
            return DeformRegion(found.union(beyond), False, found, extent)
        if extent * EXTENT_GROWTH > LARGEST_EXTENT or budget.left <= 0:
            return DeformRegion(beyond, False, found, extent, known=False)
        extent *= EXTENT_GROWTH


def jacobian_bound(components, box: Box, budget: Budget) -> float:
    """sup over the box of ||J||_2, bounded cell by cell (a grid of cells over the box; fewer
    cells when the budget runs short)."""
    dim = box.dim
    cost = map_size(components) * (dim + 1)
    n = JACOBIAN_CELLS[dim]
    affordable = max(int((max(budget.left, 0.0) / cost) ** (1.0 / dim)), 1)
    if affordable < n:
        budget.exhausted = True
        n = affordable
    budget.take(min(n ** dim * cost, budget.left))
    edges = [np.linspace(box.lo[k], box.hi[k], n + 1) for k in range(dim)]
    grids_lo = np.meshgrid(*[e[:-1] for e in edges], indexing="ij")
    grids_hi = np.meshgrid(*[e[1:] for e in edges], indexing="ij")
    # Cells share faces exactly (the same edge values), so they cover the box.
    coords = [iv.Interval(g_lo.ravel(), g_hi.ravel()) for g_lo, g_hi in zip(grids_lo, grids_hi)]
    _, jac = iv.jacobian(components, coords)
    return float(np.max(iv.spectral_bound(jac)))


def global_jacobian_bound(components, dim: int) -> float:
    """sup over all of space of ||J||_2 (one cell of infinite intervals)."""
    _, jac = iv.jacobian(components, [iv.Interval.of(np.array([-INF]), np.array([INF])) for _ in range(dim)])
    return float(iv.spectral_bound(jac)[0])


def budget_words(components) -> str:
    return (f"the analysis reached its work budget ({WORK_BUDGET:.3g} cell operations; its map has "
            f"{map_size(components)} operations) and bounded the map over coarser cells: the bound holds but is looser")
