"""A culling grid for large unions: a compile-time spatial index as constant data and short loops.

With ``marcher(form: grid)`` the operands of a ``union`` that are a chain of domain operators
down to one primitive, every parameter a constant, and exact outside their solid (the
analysis's class) are written as rows of constant arrays, one array per chain of entries,
and a uniform grid of cells is laid over their boxes (the analysis's, which hold their
solids). Each cell lists the operands whose box comes within ``r`` of the cell, and keeps a
margin ``m_c``: the smallest distance from the cell to the box of an operand it does not list
(at least ``r``). At a point ``p`` of cell ``c`` the scene function evaluates only the cell's
operands and takes the minimum with the margin::

    grid(p) = min(min over the cell's list of f_i(p), max(m_c, distance from p to the grid))

Every operand ``j`` the cell leaves out is exact outside a solid inside its box, so
``f_j(p) >= distance(p, box_j) >= m_c`` (and ``>=`` the distance to the grid's box, which holds
every box). Hence ``grid(p) = min(flat(p), margin)``: the flat field itself wherever the flat
field is below the margin (near every surface, and everywhere inside the solids: an operand
whose solid holds ``p`` has its box over ``p``'s cell, so the cell lists it), and the margin,
a lower bound of the distance, elsewhere. Sphere tracing stays sound (it never steps past a
surface), though the field jumps at cell borders: steps in empty space are at most the
margin. A point outside the grid's box reads the cell of its nearest point in the box: the
distance to a box inside a convex set never shrinks by projecting onto the set, so the
cell's margin still bounds the operands it leaves out. The margin is kept above twice the
marcher's hit tolerance at the far corner of the grid, so that it is never taken for a hit.

Float32: the cell of a point is found with float32 arithmetic and can be off by a rounding
near a border, so each cell's list and margin are computed for the cell grown by a small
``GROW`` share of its size, and margins are rounded down to their float32 literal.

Operands that cannot be grid operands (other shapes, corrected or bound operands, unbounded
ones) are evaluated at every point, in the order written, before the grids. The spatial groups
of grid operands past the shader's data budget :data:`MAX_DATA` are evaluated after the grids,
through a bounding volume hierarchy (:mod:`sdflang.bvh`, median splits down to leaves of
:data:`OVERFLOW_LEAF`): a group only where the distance to its box is below the value so far,
which the grids have already lowered near their surfaces. Those operands are exact outside,
so a skipped group is at least the value so far (its box is, up to the float32 rounding of the
box, which is grown outwards): outside every solid the field is still ``min(flat, margin)`` of
the grids kept, as above; inside one, where the value so far is negative, every group is skipped:
the sign stays and the depth can be smaller than the flat field's (a bound, as in the tree form).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .boxes import Box
from .bvh import Hierarchy, median_split
from .expr import Const, Vec, glsl_float
from .instances import (chain as instance_chain, material_of, not_a_chain, scene_instances,
                        signature as chain_signature)
from .scene import SceneNode, ShapeNode, walk

# A union with fewer grid operands than this is emitted as it is.
MIN_OPERANDS = 16
# Cells per operand: the grid has about this many operands per cell (fewer cells on the axes
# along which the operands barely spread).
OPERANDS_PER_CELL = 2.0
# A cell lists the operands within this share of its smallest side (at least twice the hit
# tolerance): the larger, the longer the lists and the larger the margins.
REACH = 0.25
# Each cell is grown by this share of its size for its list and margin (float32 cell lookups).
GROW = 1e-3
# The most cells a grid has: a union of more operands gets more of them a cell (longer lists)
# rather than ever larger arrays to compile.
MAX_CELLS = 8192
# The most elements of one constant array (of vec4 or ivec4): Mesa's link time grows as the
# square of an array's element count (llvmpipe: 0.35 s for 1,000, 4 s for 4,000 floats; 4,000
# vec4 5.3 s), and NVIDIA's compiler (driver 580) rejected a constructor of 3,333 structs
# ("too much data in type constructor"); longer data is split into several arrays.
MAX_ELEMENTS = 1024
# The largest margin, in sixteenths of the reach (a byte of the cell's packed start): 16 cells
# of reach from an operand; farther from every operand the steps are this long (and outside the
# grid's box, the distance to the box).
MARGIN_STEPS = 255
# The most operands of one grid: a larger union is split into spatial groups, a grid each, each
# tested against its box (as a bounding volume hierarchy's groups are), so that no list of a
# grid needs more than MAX_ELEMENTS elements.
MAX_PART = 1024
# The most elements (vec4 or ivec4: 16 bytes) of all the grids of a shader together, 64,000
# bytes: Mesa keeps a constant array as constant data only while it fits the fragment shader's
# uniform space (llvmpipe: 16,384 components, 64 KiB; nir_lower_const_arrays_to_uniforms); past
# it the arrays stay temporaries that every invocation fills, and the driver's link takes minutes
# (llvmpipe: 3,000 primitives, 3,992 elements, 3.7 s; 4,999, 7,069 elements, past 120 s). Direct3D
# 11 (WebGL through ANGLE) has the same 4,096-vec4 limit for an immediate constant buffer. The
# groups of a union that do not fit are lines of code, through a bounding volume hierarchy.
MAX_DATA = 4000
# Operands per leaf of the hierarchy the groups past the data budget go through, and its binary
# median splits per level (3: up to eight parts a group, a shallower tree). Measured at 4,999
# primitives, 2,500 of them past the budget (llvmpipe, 320x180, scripts/scene_forms.py's scene):
# leaves of 16 in eighths took 17.5 s of driver link + first frame (11 s with those operands as
# flat lines) and 29.4 primitive evaluations per scene evaluation (2,502 flat); leaves of 8, 24 s
# and 21.8; of 32, 17.7 s and 37.8; leaves of 4 in halves (the tree form's) 42 s, and at 10,000
# primitives past 5 minutes and 10 GB of memory.
OVERFLOW_LEAF = 16
OVERFLOW_LEVELS = 3


@dataclass(frozen=True)
class Kind:
    """The grid operands of one chain of entries: their rows, in the order of the grid's
    numbering (``first`` is the number of the first), and the columns of each row."""

    entries: tuple  # the chain's catalogue entries, outermost first, the primitive last
    columns: tuple[tuple[int, str, int], ...]  # (level in the chain, argument, float count)
    members: tuple[int, ...]  # indices into the union's children, one per row
    first: int

    @property
    def label(self) -> str:
        return " ".join(entry.name for entry in self.entries)

    @property
    def width(self) -> int:
        return sum(count for _, _, count in self.columns)


@dataclass(frozen=True)
class CullGrid:
    """One union's grid: the operands evaluated everywhere (``always``), the kinds of grid
    operands, and the cells (``counts`` per axis from ``origin``, each ``cell`` in size; cell
    ``c`` lists the grid numbers ``rows[starts[c]:starts[c + 1]]``, ascending, and has the
    margin ``margins[c]``). ``bounds`` holds every grid operand's box."""

    always: tuple[int, ...]
    kinds: tuple[Kind, ...]
    origin: tuple[float, ...]
    cell: tuple[float, ...]
    counts: tuple[int, ...]
    starts: tuple[int, ...]
    rows: tuple[int, ...]
    margins: tuple[float, ...]
    bounds: Box
    reach: float
    margin_unit: float  # margins[c] = margin_steps[c] * margin_unit, in float32 (as the GLSL computes it)
    margin_steps: tuple[int, ...]

    @property
    def operands(self) -> int:
        return sum(len(kind.members) for kind in self.kinds)

    @property
    def mean_list(self) -> float:
        return len(self.rows) / max(1, len(self.margins))

    def cell_of(self, points: np.ndarray) -> np.ndarray:
        """The cell index of each point (N, dim), as the GLSL finds it (clamped to the grid)."""
        origin, cell, counts = (np.asarray(v, dtype=np.float64) for v in (self.origin, self.cell, self.counts))
        q = np.clip((np.asarray(points, dtype=np.float64) - origin) / cell, 0.0, counts - 0.5).astype(np.int64)
        index = np.zeros(len(q), dtype=np.int64)
        for axis in reversed(range(len(counts))):
            index = index * int(counts[axis]) + q[:, axis]
        return index


def row_values(child: SceneNode) -> list[float]:
    """The numbers of one grid operand's row: each chained node's arguments, outermost first."""
    values = []
    for node in instance_chain(child):
        prepared = dict(node.prepared)
        for name in (node.entry.primitive or node.entry.point).args:
            value = prepared[name]
            values.extend(float(item.value) for item in value.items) if isinstance(value, Vec) \
                else values.append(float(value.value))
    return values


def _grid_operand(child: SceneNode, info, corrected: set) -> Optional[list[ShapeNode]]:
    """The chain of a child that can be a grid operand, or None."""
    return None if not_a_grid_operand(child, info, corrected) else instance_chain(child)


def not_a_grid_operand(child: SceneNode, info, corrected: set) -> Optional[str]:
    """Why a union's child (``info``: its analysis) cannot be a grid operand (words for a
    diagnostic), or None where it can."""
    box = info.bbox
    if box.is_empty or not box.is_bounded:
        return "its box is unbounded"
    if info.outside != "exact":
        return ("its distance is only a bound outside its solid, not exact" if info.outside == "bound"
                else "its distance can overestimate outside its solid")
    problem = not_a_chain(child)
    if problem is not None:
        return problem
    if id(child) in corrected or any(id(part) in corrected for part in instance_chain(child)):
        return "the analysis corrects its distance"
    return None


def _layout(lo: np.ndarray, hi: np.ndarray, per_cell: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The grid's origin, cell size and cell counts over the boxes [lo, hi] (N, dim)."""
    count, dim = lo.shape
    g_lo, g_hi = lo.min(axis=0), hi.max(axis=0)
    extent = g_hi - g_lo
    typical = float(np.median(np.max(hi - lo, axis=1)))  # an operand's size
    cells = max(1.0, min(MAX_CELLS, count / per_cell))
    active = extent > max(typical, 1e-9 * (1 + np.abs(g_lo).max()))
    side = (np.prod(extent[active]) / cells) ** (1 / max(1, active.sum())) if active.any() else 1.0
    counts = np.where(active, np.maximum(1, np.round(extent / side)), 1).astype(np.int64)
    while counts.prod() > MAX_CELLS:
        counts = np.maximum(1, counts - (counts == counts.max()))
    # The cells' corners as float32 literals would place them: the origin is rounded down, the
    # size up, so that the float32 grid still covers [g_lo, g_hi].
    origin = np.array([_down(v - 1e-6 * (abs(v) + e + 1e-30)) for v, e in zip(g_lo, extent)])
    cell = np.array([_up((h - o) / n * (1 + 1e-5) + 1e-12) for o, h, n in zip(origin, g_hi, counts)])
    return origin, cell, counts


def _down(value: float) -> float:
    single = np.float32(value)
    return float(single if single <= value else np.nextafter(single, np.float32(-np.inf)))


def _short_down(value: float) -> float:
    """``value`` (> 0) rounded down to 3 significant digits (a short literal; float32 rounds it by
    far less than the 1e-6 the margins are lowered by first)."""
    if not math.isfinite(value):
        return _down(3.0e38)
    unit = 10.0 ** (math.floor(math.log10(value)) - 2)
    return math.floor(value / unit) * unit


def _up(value: float) -> float:
    single = np.float32(value)
    return float(single if single >= value else np.nextafter(single, np.float32(np.inf)))


def _box_gap(cell_lo: np.ndarray, cell_hi: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Euclidean distance between boxes (broadcast over leading axes; the last is the axis)."""
    gap = np.maximum(np.maximum(lo - cell_hi, cell_lo - hi), 0.0)
    return np.sqrt((gap * gap).sum(axis=-1))


def _cells(lo: np.ndarray, hi: np.ndarray, origin, cell, counts, reach: float):
    """Each cell's list (grid numbers within ``reach``) and margin."""
    count, dim = lo.shape
    grow = GROW * cell
    strides = np.cumprod([1] + list(counts[:-1]))
    total = int(counts.prod())
    # The window of an operand: the cells (as ranges per axis) within reach + the margin's
    # search distance of its box, by each axis alone (a superset of the Euclidean ones).
    search = reach + float(cell.min())
    first = np.clip(np.floor((lo - search - origin) / cell).astype(np.int64) - 1, 0, counts - 1)
    last = np.clip(np.floor((hi + search - origin) / cell).astype(np.int64) + 1, 0, counts - 1)
    lists: list[list[int]] = [[] for _ in range(total)]
    margins = np.full(total, np.inf)
    for number in range(count):
        axes = [np.arange(first[number, a], last[number, a] + 1) for a in range(dim)]
        mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
        cell_lo = origin + mesh * cell - grow
        cell_hi = origin + (mesh + 1) * cell + grow
        gap = _box_gap(cell_lo, cell_hi, lo[number], hi[number])
        index = mesh @ strides
        near = gap <= reach
        for cell_index in index[near]:
            lists[cell_index].append(number)
        far = index[~near]
        np.minimum.at(margins, far, gap[~near])
    # An operand that never entered a cell's window is farther than ``search`` from it, and
    # (every cell its box touches lists it) farther than the whole cells between the cell and
    # the nearest cell with a list: k - 1 cells for a cell k cells away along some axis.
    occupied = np.array([bool(items) for items in lists]).reshape(tuple(reversed(counts.tolist())))
    between = (np.maximum(_cells_away(occupied) - 1, 0) * float(cell.min()) - 2 * float(grow.max())).reshape(-1)
    margins = np.minimum(margins, np.maximum(search, between))
    return lists, margins


def _cells_away(occupied: np.ndarray) -> np.ndarray:
    """For each cell, how many cells away (the largest of the per-axis steps) the nearest
    occupied cell is: 0 for an occupied one; large where none is."""
    away = np.where(occupied, 0, np.iinfo(np.int64).max // 4).astype(np.int64)
    reached = occupied.copy()
    steps = 0
    while reached.any() and not reached.all():
        steps += 1
        grown = reached.copy()
        for axis in range(grown.ndim):  # one step along each axis in turn: the diagonals too
            shifted = np.zeros_like(grown)
            whole = [slice(None)] * grown.ndim
            ahead, behind = list(whole), list(whole)
            ahead[axis], behind[axis] = slice(1, None), slice(None, -1)
            shifted[tuple(ahead)] |= grown[tuple(behind)]
            shifted[tuple(behind)] |= grown[tuple(ahead)]
            grown |= shifted
        away[grown & ~reached] = steps
        reached = grown
    return away


@dataclass(frozen=True)
class UnionGrid:
    """One union through grids: the operands evaluated everywhere (``always``), then each part, a
    grid over a spatial group of the other operands (at most :data:`MAX_PART` of them), evaluated
    where the distance to its box is below the value so far, then (``overflow``, None where every
    group fits the data budget) the groups past the budget through a bounding volume hierarchy."""

    always: tuple[int, ...]
    parts: tuple[CullGrid, ...]
    overflow: Optional[Hierarchy] = None

    @property
    def operands(self) -> int:
        return sum(part.operands for part in self.parts)


def build_grid(node: ShapeNode, infos: list, corrected: set, min_margin: float,
               per_cell: float = OPERANDS_PER_CELL, reach_share: float = REACH,
               budget: int = MAX_DATA, min_operands: int = MIN_OPERANDS) -> Optional[UnionGrid]:
    """The grids of one union (``infos``: the analysis of each child, in order; ``corrected``:
    ``id`` of the nodes the analysis corrects), or None where it stays as it is.
    ``min_margin``: the smallest margin allowed (twice the marcher's hit tolerance); ``budget``:
    the most GLSL array elements its grids may take (:data:`MAX_DATA`), the operands of the
    groups past it evaluated through a bounding volume hierarchy; ``min_operands``: the fewest
    grid operands a union needs (:data:`MIN_OPERANDS`; more for ``marcher(form: auto)``)."""
    if node.entry.name != "union" or len(node.children) < min_operands:
        return None
    entries: dict[tuple, list[ShapeNode]] = {}
    signature_of: dict[int, tuple] = {}
    always = []
    for index, (child, info) in enumerate(zip(node.children, infos)):
        nodes = _grid_operand(child, info, corrected)
        if nodes is None:
            always.append(index)
            continue
        signature = chain_signature(nodes)
        signature_of[index] = signature
        entries.setdefault(signature, nodes)
    members = list(signature_of)
    if len(members) < min_operands:
        return None
    lo = np.array([infos[i].bbox.lo for i in members], dtype=np.float64)
    hi = np.array([infos[i].bbox.hi for i in members], dtype=np.float64)
    # The boxes grown by a float32 rounding of their corners: a row's numbers are float32.
    slack = 1e-6 * (np.abs(lo) + np.abs(hi) + (hi - lo)) + 1e-30
    boxes = {i: (lo[k] - slack[k], hi[k] + slack[k]) for k, i in enumerate(members)}
    parts = []
    pending = [members]
    while pending:
        group = pending.pop()
        part = None
        if len(group) <= MAX_PART:
            part = _part(group, boxes, signature_of, entries, min_margin, per_cell, reach_share)
        # A part within the whole budget alone: the first union the grid applies to always keeps
        # one (sdflang.form_warnings says "no union" from the operands alone).
        size = None if part is None else data_elements(part, node)
        if (part is None or len(part.rows) > 4 * MAX_ELEMENTS or size > MAX_DATA) and len(group) > MIN_OPERANDS:
            pending += _halves(group, boxes)
            continue
        parts.append((part, size))
    parts.sort(key=lambda item: item[0].kinds[0].members[0])
    kept, used, past = [], 0, []
    for part, size in parts:
        if used + size <= budget:
            kept.append(part)
            used += size
        else:
            past += [index for kind in part.kinds for index in kind.members]
    if not kept:
        return None
    overflow = None
    if past:
        boxes_of = {i: infos[i].bbox for i in past}
        overflow = Hierarchy((), median_split(sorted(past), boxes_of, True, OVERFLOW_LEAF, OVERFLOW_LEVELS), 0.0)
    return UnionGrid(tuple(sorted(always)), tuple(kept), overflow)


def loop_table(group, node: ShapeNode, pairs: bool, name: str) -> tuple[Kind, "_Table"]:
    """The rows of a ``marcher(form: loop)`` instance group (:class:`sdflang.instances.InstanceGroup`)
    in the grid's layout: as a :class:`Kind` numbered from 0 and its :class:`_Table`."""
    columns = tuple((f.level, f.argument, 1 if f.glsl_type == "float" else int(f.glsl_type[3:])) for f in group.fields)
    kind = Kind(group.entries, columns, group.members, 0)
    return kind, _Table.of(kind, node, pairs, name)


def scene_loops(scene, corrections) -> dict[int, list]:
    """The instance groups of ``marcher(form: loop)`` (:func:`sdflang.instances.scene_instances`)
    whose arrays fit :data:`MAX_DATA` elements together, as the grids' must (the constant space that
    drivers keep constant data in; past it Mesa's link takes minutes): the groups that do not fit
    stay lines of code."""
    grouped = scene_instances(scene, corrections)
    budget = MAX_DATA
    found = {}
    for node in walk(scene.root):
        kept = []
        for group in grouped.get(id(node), ()):
            size = table_elements(loop_table(group, node, True, "")[1])
            if size <= budget:
                kept.append(group)
                budget -= size
        if kept:
            found[id(node)] = kept
    return found


def table_elements(table: "_Table") -> int:
    """The GLSL array elements (vec4) of a table."""
    return -(-len(table.rows) // table.rows_per_element) * table.elements_per_row if table.width else 0


def data_elements(part: "CullGrid", node: ShapeNode) -> int:
    """The GLSL array elements of one grid (as :func:`grid_code` writes them, a material id in
    each row counted where the rows' ids differ)."""
    cells = -(-(len(part.starts)) // 4)
    rows = -(-len(part.rows) // 4)
    return cells + rows + sum(table_elements(_Table.of(kind, node, True, "")) for kind in part.kinds)


def _halves(group: list[int], boxes: dict) -> list[list[int]]:
    """``group`` split at the median of its boxes' centres along the axis they spread most."""
    centres = np.array([(boxes[i][0] + boxes[i][1]) / 2 for i in group])
    axis = int(np.argmax(centres.max(axis=0) - centres.min(axis=0)))
    order = [group[k] for k in np.argsort(centres[:, axis], kind="stable")]
    return [order[:len(order) // 2], order[len(order) // 2:]]


def _part(group: list[int], boxes: dict, signature_of: dict, entries: dict, min_margin: float,
          per_cell: float, reach_share: float) -> CullGrid:
    """The grid over the operands ``group`` (indices into the union's children)."""
    lo = np.array([boxes[i][0] for i in group])
    hi = np.array([boxes[i][1] for i in group])
    origin, cell, counts = _layout(lo, hi, per_cell)
    reach = max(reach_share * float(cell.min()), min_margin)
    # Rows of each kind in cell order (neighbouring rows for neighbouring cells).
    centres = (lo + hi) / 2
    position = {i: k for k, i in enumerate(group)}
    chains: dict[tuple, list[int]] = {}
    for i in group:
        chains.setdefault(signature_of[i], []).append(i)
    kinds, order = [], []
    for signature, members in chains.items():
        columns = tuple((level, name, width) for level, (_, args) in enumerate(signature) for name, width in args)
        home = np.floor((centres[[position[i] for i in members]] - origin) / cell).astype(np.int64)
        ordered = [members[k] for k in np.lexsort((np.arange(len(members)),) + tuple(home[:, a] for a in range(home.shape[1])))]
        kinds.append(Kind(tuple(n.entry for n in entries[signature]), columns, tuple(ordered), len(order)))
        order.extend(ordered)
    numbered = np.array([position[i] for i in order])
    lists, margins = _cells(lo[numbered], hi[numbered], origin, cell, counts, reach)
    starts, rows = [0], []
    for items in lists:
        rows.extend(sorted(items))
        starts.append(len(rows))
    # A margin is written as a whole number of sixteenths of the reach (at least 16, at most
    # MARGIN_STEPS), packed with the cell's start: ``start * 256 + steps``. The unit is a float32
    # and the GLSL's product float(steps) * unit is the one computed here, so ``margins`` is what
    # the shader reads, never above the cell's true margin.
    unit = _down(reach / 16)
    single = np.float32(unit)
    steps = [int(min(MARGIN_STEPS, math.floor(float(m) * (1 - 1e-6) / unit))) for m in margins]
    while any(float(np.float32(k) * single) > float(m) for k, m in zip(steps, margins)):
        steps = [k - 1 if float(np.float32(k) * single) > float(m) else k for k, m in zip(steps, margins)]
    margins = [float(np.float32(k) * single) for k in steps]
    bounds = Box(tuple(lo.min(axis=0)), tuple(hi.max(axis=0)))
    return CullGrid((), tuple(kinds), tuple(float(v) for v in origin), tuple(float(v) for v in cell),
                    tuple(int(n) for n in counts), tuple(starts), tuple(rows), tuple(margins), bounds, reach,
                    unit, tuple(steps))


def min_margin_of(scene, grid_far: float) -> float:
    """Twice the marcher's hit tolerance at ``grid_far`` from the eye (epsilon * max(t, 1))."""
    from .options import value_of

    epsilon = float(value_of(scene.settings.marcher, "epsilon"))
    return 2.0 * epsilon * max(1.0, grid_far)


def scene_grids(scene, analysis, corrections, per_cell: Optional[float] = None,
                reach_share: Optional[float] = None, min_operands: int = MIN_OPERANDS) -> dict[int, UnionGrid]:
    """``id(node)`` -> :class:`UnionGrid` for every union of the scene of at least ``min_operands``
    grid operands (``per_cell`` and ``reach_share``: :data:`OPERANDS_PER_CELL` and :data:`REACH`
    unless given)."""
    per_cell = OPERANDS_PER_CELL if per_cell is None else per_cell
    reach_share = REACH if reach_share is None else reach_share
    corrected = set(corrections)
    found = {}
    budget = MAX_DATA
    for node in walk(scene.root):
        if isinstance(node, ShapeNode) and node.entry.name == "union" and len(node.children) >= min_operands:
            infos = [analysis.node(child) for child in node.children]
            far = _far_from_eye(scene, infos)
            grid = build_grid(node, infos, corrected, min_margin_of(scene, far), per_cell, reach_share, budget,
                              min_operands)
            if grid is not None:
                found[id(node)] = grid
                budget -= sum(data_elements(part, node) for part in grid.parts)
    return found


def _far_from_eye(scene, infos) -> float:
    """How far from the eye the union's bounded operands reach (the marcher's far plane where
    the eye moves)."""
    from .options import value_of

    boxes = [info.bbox for info in infos if info.bbox.is_bounded and not info.bbox.is_empty]
    camera = scene.settings.camera
    eye = value_of(camera, "eye") if scene.dim == 3 else None
    try:
        eye = np.array([float(v.value) if isinstance(v, Const) else float(v) for v in
                        (eye.items if isinstance(eye, Vec) else eye)])
    except (TypeError, AttributeError, ValueError):
        return float(value_of(scene.settings.marcher, "far"))
    corners = np.array([[lo, hi] for box in boxes for lo, hi in [(box.lo, box.hi)]])
    lo, hi = corners[:, 0].min(axis=0), corners[:, 1].max(axis=0)
    return float(np.linalg.norm(np.maximum(np.abs(eye - lo), np.abs(eye - hi))))


# --- GLSL -------------------------------------------------------------------------------------

ENTRIES_PER_LINE = 4  # vec4 / ivec4 elements per line of a list


@dataclass(frozen=True)
class GridCode:
    """The GLSL of one grid: ``globals`` (constants, arrays and their readers, before the scene
    function) and ``body`` (lines of the scene function, indented from its own depth), each line
    as (text, span or None, label)."""

    globals: tuple[tuple, ...]
    body: tuple[tuple, ...]


def _vec(values, dim: int) -> str:
    return f"vec{dim}({', '.join(glsl_float(v) for v in values)})"


@dataclass(frozen=True)
class _Packed:
    """A list of ints as ``ivec4`` elements, four entries each (Mesa's link time goes with the
    elements, not the entries)."""

    name: str
    values: tuple

    def declarations(self, comment: str) -> list[tuple]:
        items = list(self.values) + [0] * (-len(self.values) % 4)
        elements = [f"ivec4({', '.join(str(int(v)) for v in items[k:k + 4])})" for k in range(0, len(items), 4)]
        out = [(f"// {comment}", None, ""), (f"const ivec4 {self.name}[{len(elements)}] = ivec4[](", None, "")]
        for k in range(0, len(elements), ENTRIES_PER_LINE):
            comma = "," if k + ENTRIES_PER_LINE < len(elements) else ""
            out.append(("    " + ", ".join(elements[k:k + ENTRIES_PER_LINE]) + comma, None, ""))
        return out + [(");", None, "")]

    def read(self, index: str) -> str:
        index = index if index.isidentifier() else f"({index})"
        return f"{self.name}[{index} / 4][{index} % 4]"


@dataclass(frozen=True)
class _Table:
    """One kind's rows as GLSL: the values that differ from row to row (``width`` of them) as
    ``vec4`` elements (four rows of one value, two of two, one of three or four, or several
    elements a row), in arrays of at most :data:`MAX_ELEMENTS`; a value that every row shares
    (``shared``, None where the rows differ) is written once, in the loop's call."""

    name: str
    shared: tuple[Optional[float], ...]
    rows: tuple[tuple[float, ...], ...]

    @staticmethod
    def of(kind: Kind, node: ShapeNode, pairs: bool, name: str) -> "_Table":
        rows = []
        for index in kind.members:
            child = node.children[index]
            values = row_values(child)
            if pairs:
                values.append(float(material_of(child)))
            rows.append(tuple(np.float32(v).item() for v in values))
        first = rows[0]
        shared = tuple(value if all(row[k] == value for row in rows) else None for k, value in enumerate(first))
        return _Table(name, shared, tuple(tuple(v for v, s in zip(row, shared) if s is None) for row in rows))

    @property
    def width(self) -> int:
        return sum(1 for value in self.shared if value is None)

    @property
    def rows_per_element(self) -> int:
        return 4 // self.width if 0 < self.width <= 2 else 1

    @property
    def elements_per_row(self) -> int:
        return max(1, -(-self.width // 4))

    @property
    def rows_per_array(self) -> int:
        return MAX_ELEMENTS * self.rows_per_element // self.elements_per_row

    def arrays(self) -> list[tuple[str, int, int]]:
        """(array name, first row, end row) of each array (one, without a number, if it holds all)."""
        per = self.rows_per_array
        starts = list(range(0, len(self.rows), per)) or [0]
        return [(f"{self.name}_{k}" if len(starts) > 1 else self.name, start, min(len(self.rows), start + per))
                for k, start in enumerate(starts)]

    def value(self, k: int, slot: Optional[int] = None) -> str:
        """The GLSL of value ``k`` of the row the loop reads (``v`` as :meth:`reads` declares it),
        or with ``slot``, of row ``slot`` of the element ``e`` (of :attr:`rows_per_element` rows)."""
        if self.shared[k] is not None:
            return glsl_float(self.shared[k])
        column = sum(1 for value in self.shared[:k] if value is None)
        if slot is not None:
            return f"e.{'xyzw'[slot * self.width + column]}"
        if self.width == 1:
            return "v"
        if self.elements_per_row == 1:
            return f"v.{'xyzw'[column]}"
        return f"v{column // 4}.{'xyzw'[column % 4]}"

    def reads(self, array: str, row: str) -> list[str]:
        """Lines that read row ``row`` (from 0 in ``array``) into ``v`` (or v0, v1, ...)."""
        if self.width == 0:
            return []
        if self.width == 1:
            return [f"float v = {array}[{row} / 4][{row} % 4];"]
        if self.width == 2:
            return [f"vec4 e = {array}[{row} / 2];", f"vec2 v = {row} % 2 == 0 ? e.xy : e.zw;"]
        if self.elements_per_row == 1:
            return [f"vec4 v = {array}[{row}];"]
        per = self.elements_per_row
        return [f"vec4 v{j} = {array}[{row} * {per} + {j}];" if j else f"vec4 v0 = {array}[{row} * {per}];"
                for j in range(per)]

    def arguments(self, kind: Kind, level: int, slot: Optional[int] = None) -> list[str]:
        """The GLSL arguments of chain level ``level`` (``slot``: as :meth:`value`'s)."""
        out, k = [], 0
        for at, _, count in kind.columns:
            if at == level:
                reads = [self.value(k + n, slot) for n in range(count)]
                if count == 1:
                    out.append(reads[0])
                elif len(set(reads)) == 1:
                    out.append(f"vec{count}({reads[0]})")
                elif _swizzle(reads) is not None:
                    out.append(_swizzle(reads))
                else:
                    out.append(f"vec{count}({', '.join(reads)})")
            k += count
        return out

    def declarations(self, kind: Kind, node: ShapeNode, pairs: bool) -> list[tuple]:
        last = kind.first + len(kind.members) - 1
        return [(f"// grid numbers {kind.first}-{last}: {kind.label}; {self.row_words(kind, pairs)}", None, "")] \
            + self.array_lines(kind, node)

    def row_words(self, kind: Kind, pairs: bool) -> str:
        """``each row: ...; every row: ...``: the values the rows hold and those they share."""
        labels = [f"{kind.entries[level].name} {argument}" + (f".{axis}" if count > 1 else "")
                  for level, argument, count in kind.columns for axis in "xyzw"[:count]]
        labels += ["id"] if pairs else []
        varying = [label for label, value in zip(labels, self.shared) if value is None]
        fixed = [f"{label} {glsl_float(value)}" for label, value in zip(labels, self.shared) if value is not None]
        return f"each row: {', '.join(varying) or 'nothing'}" + (f"; every row: {', '.join(fixed)}" if fixed else "")

    def array_lines(self, kind: Kind, node: ShapeNode, spans: bool = False, repeat_last: bool = False) -> list[tuple]:
        """The arrays' declarations: an element a line, tagged with the .sdf positions of its rows
        in a comment, or (``spans``) mapped to the first of them (the emitter writes its tag, the
        others follow as the line's label). An array's last element is filled up with zeros, or
        (``repeat_last``) with copies of its last row."""
        out: list[tuple] = []
        if not self.width:
            return out
        per = self.rows_per_element
        for array, start, end in self.arrays():
            elements = []
            for first in range(start, end, per):
                group = list(range(first, min(end, first + per)))
                values = [v for r in group for v in self.rows[r]]
                if repeat_last:
                    values += list(self.rows[group[-1]]) * (per - len(group))
                values += [0.0] * (-len(values) % 4)
                spans_of = [node.children[kind.members[r]].span for r in group]
                tags = [f"{where.line}:{where.column}" for where in spans_of if where is not None]
                for j in range(0, len(values), 4):
                    elements.append((f"vec4({', '.join(glsl_float(v) for v in values[j:j + 4])})",
                                     (tags, spans_of[0]) if j == 0 else ([], None)))
            out.append((f"const vec4 {array}[{len(elements)}] = vec4[](", None, ""))
            for position, (text, (tags, where)) in enumerate(elements):
                comma = "," if position + 1 < len(elements) else ""
                if spans and where is not None:
                    out.append((f"    {text}{comma}", where, " ".join(tags[1:])))
                else:
                    out.append((f"    {text}{comma}" + (f"  // {' '.join(tags)}" if tags else ""), None, ""))
            out.append((");", None, ""))
        return out


def _swizzle(reads: list[str]) -> Optional[str]:
    """``v.y, v.z`` -> ``v.yz`` (``v`` for all of a vec2 or vec4's components), or None."""
    variables = {read.split(".")[0] for read in reads}
    if len(variables) != 1 or not all("." in read for read in reads):
        return None
    components = "".join(read.split(".")[1] for read in reads)
    if components not in "xyzw":
        return None
    variable = variables.pop()
    return variable if components in ("xyzw",) else f"{variable}.{components}"


def grid_code(grid: CullGrid, node: ShapeNode, name: str, point: str, acc: str, pairs: bool,
              add_helper: Callable, count_cost: bool = False) -> GridCode:
    """The GLSL of ``grid`` (of the union ``node``): constants named ``NAME_...``, and the lines
    that lower the accumulator ``acc`` (a float, or a vec2 of distance and id where ``pairs``) by
    the grid's operands at ``point``. ``add_helper(glsl_function, span)`` registers the helpers
    the chains call."""
    dim = node.dim
    span = node.span
    vec, ivec = f"vec{dim}", f"ivec{dim}"
    where = f"{span.line}:{span.column}" if span is not None else "?"
    cells = _Packed(f"{name}_CELL", tuple(start * 256 + steps for start, steps in
                                                  zip(grid.starts, grid.margin_steps + (0,))))
    rows = _Packed(f"{name}_ROW", grid.rows)
    out = [(f"// marcher(form: grid): {grid.operands} operands of the union at {where} in "
            f"{' x '.join(map(str, grid.counts))} cells (sdflang/cull_grid.py). Cell c lists the grid numbers", None, ""),
           (f"// ROW[start(c)] .. ROW[start(c + 1) - 1], the operands whose box is within {glsl_float(grid.reach)} "
            f"of it, and keeps a", None, ""),
           ("// margin, at most the distance from the cell to every operand it leaves out.", None, "")]
    lo, hi = np.array(grid.bounds.lo), np.array(grid.bounds.hi)
    centre = [float(np.float32((a + b) / 2)) for a, b in zip(lo, hi)]
    half = [_up(max(c - a, b - c) * (1 + 1e-6) + 1e-30) for c, a, b in zip(centre, lo, hi)]
    scale = [float(np.float32(1.0 / c)) for c in grid.cell]
    out += [(f"const {vec} {name}_ORIGIN = {_vec(grid.origin, dim)};", None, ""),
            (f"const {vec} {name}_SCALE = {_vec(scale, dim)};  // cells per unit", None, ""),
            (f"const {ivec} {name}_CELLS = {ivec}({', '.join(map(str, grid.counts))});", None, ""),
            (f"const {vec} {name}_CENTRE = {_vec(centre, dim)};  // the box of every grid operand", None, ""),
            (f"const {vec} {name}_HALF = {_vec(half, dim)};", None, "")]
    out += cells.declarations(f"CELL: each cell's start in ROW * 256 + its margin in steps of "
                              f"{glsl_float(grid.margin_unit)} (four cells an element)")
    out += rows.declarations("ROW: the cells' lists of grid numbers, one after the other")
    tables = []
    for kind in grid.kinds:
        table = _Table.of(kind, node, pairs, f"{name}_{kind.label.upper().replace(' ', '_')}")
        tables.append(table)
        out += table.declarations(kind, node, pairs)
        for entry in kind.entries:
            add_helper((entry.primitive or entry.point).glsl, span)
    out.append(("", None, ""))
    so_far = f"{acc}.x" if pairs else acc
    body = [("{", span, f"union (marcher(form: grid): {grid.operands} operands in cells)"),
            (f"    float outside = length(max(abs({point} - {name}_CENTRE) - {name}_HALF, 0.0));", None, ""),
            (f"    if (outside < {so_far}) {{", span, "(no operand of the grid is nearer than its box)"),
            (f"    {ivec} q = {ivec}(clamp(({point} - {name}_ORIGIN) * {name}_SCALE, {vec}(0.0), "
             f"{vec}({name}_CELLS) - 0.5));", span, "(the point's cell)"),
            ("    int cell = " + (f"q.x + {name}_CELLS.x * (q.y + {name}_CELLS.y * q.z);" if dim == 3
                                  else f"q.x + {name}_CELLS.x * q.y;"), None, ""),
            (f"    int record = {cells.read('cell')};", None, ""),
            (f"    float margin = max(float(record % 256) * {glsl_float(grid.margin_unit)}, outside);", span,
             "(no operand left out is nearer)")]
    if pairs:
        body.append((f"    if (margin < {acc}.x) {acc} = vec2(margin, {acc}.y);", None, ""))
    else:
        body.append((f"    {acc} = min({acc}, margin);", None, ""))
    body += [("    int i = record / 256;", None, ""), (f"    int end = {cells.read('cell + 1')} / 256;", None, "")]
    if count_cost:
        body.append(("    sdfCost += end - i;", span, "(the cost view)"))
    loops = [(kind, table, array, kind.first + start, kind.first + stop)
             for kind, table in zip(grid.kinds, tables) for array, start, stop in table.arrays()]
    for number, (kind, table, array, first, bound) in enumerate(loops):
        body.append(("    for (; i < end; i++) {", span, f"{kind.label}: grid numbers {first}-{bound - 1}"))
        last = number + 1 == len(loops)
        body.append((f"        int row = {rows.read('i')}" + (" - " + str(first) if first else "") + ";", None, ""))
        if not last:
            body.append((f"        if (row >= {bound - first}) break;", None, ""))
        body += [(f"        {line}", None, "") for line in table.reads(array, "row")]
        expression = point
        for level, entry in enumerate(kind.entries):
            mapping = entry.primitive or entry.point
            expression = f"{mapping.glsl.name}({', '.join([expression] + table.arguments(kind, level))})"
        if pairs:
            body.append((f"        float d = {expression};", None, ""))
            body.append((f"        if (d < {acc}.x) {acc} = vec2(d, {table.value(len(table.shared) - 1)});", None, ""))
        else:
            body.append((f"        {acc} = min({acc}, {expression});", None, ""))
        body.append(("    }", None, ""))
    body = body[:3] + [("    " + text if text else text, where, label) for text, where, label in body[3:]]
    body += [("    }", None, ""), ("}", None, "")]
    return GridCode(tuple(out), tuple(body))
