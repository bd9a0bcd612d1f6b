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

Operands outside the grid (other shapes, corrected or bound operands, unbounded ones) are
evaluated at every point, in the order written, before the grid's loops.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .boxes import Box
from .expr import Const, Vec, glsl_float
from .instances import chain as instance_chain
from .scene import Material, SceneNode, ShapeNode, walk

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
# The most cells a grid has (NVIDIA's GLSL compiler rejects very large constant arrays).
MAX_CELLS = 4095
# The most values of one constant array: NVIDIA's compiler (driver 580) rejected a constructor
# of 3,333 structs of up to 6 floats ("too much data in type constructor") and took 1,000 of 4
# and 333 of 6; longer data is split into several arrays.
MAX_ARRAY_VALUES = 4096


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


def _signature(nodes: list[ShapeNode]) -> tuple:
    parts = []
    for node in nodes:
        prepared = dict(node.prepared)
        mapping = node.entry.primitive or node.entry.point
        parts.append((id(node.entry), tuple((name, prepared[name].dim if isinstance(prepared[name], Vec) else 1)
                                            for name in mapping.args)))
    return tuple(parts)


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
    box = info.bbox
    if box.is_empty or not box.is_bounded or info.outside != "exact":
        return None
    nodes = instance_chain(child)
    if nodes is None or any(id(part) in corrected for part in nodes) or id(child) in corrected:
        return None
    return nodes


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


def build_grid(node: ShapeNode, infos: list, corrected: set, min_margin: float,
               per_cell: float = OPERANDS_PER_CELL, reach_share: float = REACH) -> Optional[CullGrid]:
    """The grid of one union (``infos``: the analysis of each child, in order; ``corrected``:
    ``id`` of the nodes the analysis corrects), or None where it stays as it is.
    ``min_margin``: the smallest margin allowed (twice the marcher's hit tolerance)."""
    if node.entry.name != "union" or len(node.children) < MIN_OPERANDS:
        return None
    chains: dict[tuple, list[int]] = {}
    entries: dict[tuple, list[ShapeNode]] = {}
    always = []
    for index, (child, info) in enumerate(zip(node.children, infos)):
        nodes = _grid_operand(child, info, corrected)
        if nodes is None:
            always.append(index)
            continue
        signature = _signature(nodes)
        chains.setdefault(signature, []).append(index)
        entries.setdefault(signature, nodes)
    members = [i for group in chains.values() for i in group]
    if len(members) < MIN_OPERANDS:
        return None
    boxes = {i: infos[i].bbox for i in members}
    lo = np.array([boxes[i].lo for i in members], dtype=np.float64)
    hi = np.array([boxes[i].hi for i in members], dtype=np.float64)
    # The boxes grown by a float32 rounding of their corners: a row's numbers are float32.
    slack = 1e-6 * (np.abs(lo) + np.abs(hi) + (hi - lo)) + 1e-30
    lo, hi = lo - slack, hi + slack
    origin, cell, counts = _layout(lo, hi, per_cell)
    reach = max(reach_share * float(cell.min()), min_margin)
    # Rows of each kind in cell order (neighbouring rows for neighbouring cells), kinds split
    # into arrays of at most MAX_ARRAY_VALUES numbers.
    centres = (lo + hi) / 2
    position = {i: k for k, i in enumerate(members)}
    kinds, order = [], []
    for signature, group in chains.items():
        nodes = entries[signature]
        columns = tuple((level, name, width) for level, (_, args) in enumerate(signature) for name, width in args)
        width = sum(w for _, _, w in columns)
        home = np.floor((centres[[position[i] for i in group]] - origin) / cell).astype(np.int64)
        ordered = [group[k] for k in np.lexsort((np.arange(len(group)),) + tuple(home[:, a] for a in range(home.shape[1])))]
        size = max(1, MAX_ARRAY_VALUES // width)
        for start in range(0, len(ordered), size):
            part = tuple(ordered[start:start + size])
            kinds.append(Kind(tuple(n.entry for n in nodes), columns, part, len(order)))
            order.extend(part)
    numbered = np.array([position[i] for i in order])
    lists, margins = _cells(lo[numbered], hi[numbered], origin, cell, counts, reach)
    starts, rows = [0], []
    for items in lists:
        rows.extend(sorted(items))
        starts.append(len(rows))
    margins = [_short_down(float(m) * (1 - 1e-6)) for m in margins]
    bounds = Box(tuple(lo.min(axis=0)), tuple(hi.max(axis=0)))
    return CullGrid(tuple(always), tuple(kinds), tuple(float(v) for v in origin), tuple(float(v) for v in cell),
                    tuple(int(n) for n in counts), tuple(starts), tuple(rows), tuple(margins), bounds, reach)


def min_margin_of(scene, grid_far: float) -> float:
    """Twice the marcher's hit tolerance at ``grid_far`` from the eye (epsilon * max(t, 1))."""
    from .options import value_of

    epsilon = float(value_of(scene.settings.marcher, "epsilon"))
    return 2.0 * epsilon * max(1.0, grid_far)


def scene_grids(scene, analysis, corrections, per_cell: float = OPERANDS_PER_CELL,
                reach_share: float = REACH) -> dict[int, CullGrid]:
    """``id(node)`` -> :class:`CullGrid` for every large union of the scene."""
    corrected = set(corrections)
    found = {}
    for node in walk(scene.root):
        if isinstance(node, ShapeNode) and node.entry.name == "union" and len(node.children) >= MIN_OPERANDS:
            infos = [analysis.node(child) for child in node.children]
            far = _far_from_eye(scene, infos)
            grid = build_grid(node, infos, corrected, min_margin_of(scene, far), per_cell, reach_share)
            if grid is not None:
                found[id(node)] = grid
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

VALUES_PER_LINE = 16


@dataclass(frozen=True)
class GridCode:
    """The GLSL of one grid: ``globals`` (constants and arrays, before the scene function) and
    ``body`` (lines of the scene function, indented from its own depth), each line as
    (text, span or None, label)."""

    globals: tuple[tuple, ...]
    body: tuple[tuple, ...]


def _vec(values, dim: int) -> str:
    return f"vec{dim}({', '.join(glsl_float(v) for v in values)})"


def _int_lines(values) -> list[str]:
    items = [str(v) for v in values]
    return ["    " + ", ".join(items[k:k + VALUES_PER_LINE]) + ("," if k + VALUES_PER_LINE < len(items) else "")
            for k in range(0, len(items), VALUES_PER_LINE)]


def _float_lines(values) -> list[str]:
    items = [glsl_float(v) for v in values]
    return ["    " + ", ".join(items[k:k + VALUES_PER_LINE]) + ("," if k + VALUES_PER_LINE < len(items) else "")
            for k in range(0, len(items), VALUES_PER_LINE)]


def _array(kind: str, name: str, lines: list[str], count: int) -> list[tuple]:
    return [(f"const {kind} {name}[{count}] = {kind}[](", None, "")] + [(line, None, "") for line in lines] + \
        [(");", None, "")]


def _chunks(count: int) -> list[tuple[int, int]]:
    return [(start, min(count, start + MAX_ARRAY_VALUES)) for start in range(0, max(count, 1), MAX_ARRAY_VALUES)]


@dataclass(frozen=True)
class _Table:
    """One kind's rows as GLSL: the values that differ from row to row, ``width`` a row, in
    ``array``; a value that every row shares (``shared``, None where the rows differ) is written
    once, in the loop's call."""

    array: str
    shared: tuple[Optional[float], ...]
    rows: tuple[tuple[float, ...], ...]

    @staticmethod
    def of(kind: Kind, node: ShapeNode, pairs: bool, array: str) -> "_Table":
        rows = []
        for index in kind.members:
            child = node.children[index]
            values = row_values(child)
            if pairs:
                values.append(float(child.material_id) if isinstance(child, Material) else 0.0)
            rows.append(tuple(np.float32(v).item() for v in values))
        first = rows[0]
        shared = tuple(value if all(row[k] == value for row in rows) else None for k, value in enumerate(first))
        return _Table(array, shared, tuple(tuple(v for v, s in zip(row, shared) if s is None) for row in rows))

    @property
    def width(self) -> int:
        return sum(1 for value in self.shared if value is None)

    def value(self, k: int) -> str:
        """The GLSL of value ``k`` of the row ``r``."""
        if self.shared[k] is not None:
            return glsl_float(self.shared[k])
        column = sum(1 for value in self.shared[:k] if value is None)
        return f"{self.array}[r + {column}]" if column else f"{self.array}[r]"

    def arguments(self, kind: Kind, level: int) -> list[str]:
        """The GLSL arguments of chain level ``level``."""
        out, k = [], 0
        for at, _, count in kind.columns:
            if at == level:
                reads = [self.value(k + n) for n in range(count)]
                if count == 1:
                    out.append(reads[0])
                elif len(set(reads)) == 1:
                    out.append(f"vec{count}({reads[0]})")
                else:
                    out.append(f"vec{count}({', '.join(reads)})")
            k += count
        return out

    def lines(self, kind: Kind, node: ShapeNode) -> list[tuple]:
        labels = [f"{kind.entries[level].name} {argument}" + (f".{axis}" if count > 1 else "")
                  for level, argument, count in kind.columns for axis in "xyzw"[:count]]
        labels += ["id"] if len(self.shared) > len(labels) else []
        varying = [label for label, value in zip(labels, self.shared) if value is None]
        fixed = [f"{label} {glsl_float(value)}" for label, value in zip(labels, self.shared) if value is not None]
        last = kind.first + len(kind.members) - 1
        out = [(f"// grid numbers {kind.first}-{last}: {kind.label}, a row each: {', '.join(varying) or 'none'}"
                + (f"; all rows: {', '.join(fixed)}" if fixed else ""), None, "")]
        if not self.width:
            return out
        out.append((f"const float {self.array}[{self.width * len(self.rows)}] = float[](", None, ""))
        for position, (index, row) in enumerate(zip(kind.members, self.rows)):
            comma = "," if position + 1 < len(self.rows) else ""
            where = node.children[index].span
            tag = f"  // {where.line}:{where.column}" if where is not None else ""
            out.append((f"    {', '.join(glsl_float(v) for v in row)}{comma}{tag}", None, ""))
        out.append((");", None, ""))
        return out


def grid_code(grid: CullGrid, node: ShapeNode, name: str, point: str, acc: str, pairs: bool,
              add_helper: Callable, count_cost: bool = False) -> GridCode:
    """The GLSL of ``grid`` (of the union ``node``): constants named ``NAME_...``, and the lines
    that lower the accumulator ``acc`` (a float, or a vec2 of distance and id where ``pairs``) by
    the grid's operands at ``point``. ``add_helper(glsl_function, span)`` registers the helpers
    the chains call."""
    dim = node.dim
    span = node.span
    vec, ivec = f"vec{dim}", f"ivec{dim}"
    cells = len(grid.margins)
    where = f"{span.line}:{span.column}" if span is not None else "?"
    out = [(f"// marcher(form: grid): {grid.operands} operands of the union at {where} in "
            f"{' x '.join(map(str, grid.counts))} cells (sdflang/cull_grid.py). Cell c lists the grid numbers", None, ""),
           (f"// {name}_ROW[{name}_START[c] .. {name}_START[c + 1] - 1] (operands whose box is within "
            f"{glsl_float(grid.reach)} of it) and keeps", None, ""),
           (f"// {name}_MARGIN[c], at most the distance from the cell to every operand it leaves out.", None, "")]
    lo, hi = np.array(grid.bounds.lo), np.array(grid.bounds.hi)
    centre = [float(np.float32((a + b) / 2)) for a, b in zip(lo, hi)]
    half = [_up(max(c - a, b - c) * (1 + 1e-6) + 1e-30) for c, a, b in zip(centre, lo, hi)]
    scale = [float(np.float32(1.0 / c)) for c in grid.cell]
    out += [(f"const {vec} {name}_ORIGIN = {_vec(grid.origin, dim)};", None, ""),
            (f"const {vec} {name}_SCALE = {_vec(scale, dim)};  // cells per unit", None, ""),
            (f"const {ivec} {name}_CELLS = {ivec}({', '.join(map(str, grid.counts))});", None, ""),
            (f"const {vec} {name}_CENTRE = {_vec(centre, dim)};  // the box of every grid operand", None, ""),
            (f"const {vec} {name}_HALF = {_vec(half, dim)};", None, "")]
    out += _array("int", f"{name}_START", _int_lines(grid.starts), cells + 1)
    out += _array("float", f"{name}_MARGIN", _float_lines(grid.margins), cells)
    row_chunks = _chunks(len(grid.rows))
    for number, (start, end) in enumerate(row_chunks):
        suffix = str(number) if len(row_chunks) > 1 else ""
        out += _array("int", f"{name}_ROW{suffix}", _int_lines(grid.rows[start:end]), max(1, end - start))
    tables = []
    for kind in grid.kinds:
        table = _Table.of(kind, node, pairs, f"{name}_{kind.label.upper().replace(' ', '_')}{kind.first}")
        tables.append(table)
        out += table.lines(kind, node)
        for entry in kind.entries:
            add_helper((entry.primitive or entry.point).glsl, span)
    out.append(("", None, ""))
    if len(row_chunks) > 1:
        out.append((f"int {name[0].lower() + name[1:].lower()}Row(int i) {{  // {name}_ROW, split in "
                    f"arrays of {MAX_ARRAY_VALUES}", None, ""))
        for number, (start, end) in enumerate(row_chunks):
            read = f"{name}_ROW{number}[i - {start}]" if start else f"{name}_ROW{number}[i]"
            test = f"if (i < {end}) " if number + 1 < len(row_chunks) else ""
            out.append((f"    {test}return {read};", None, ""))
        out.append(("}", None, ""))
        out.append(("", None, ""))
        row = lambda i: f"{name[0].lower() + name[1:].lower()}Row({i})"  # noqa: E731
    else:
        row = lambda i: f"{name}_ROW[{i}]"  # noqa: E731
    body = [("{", span, f"union (marcher(form: grid): {grid.operands} operands in cells)")]
    body += [(f"    {ivec} q = {ivec}(clamp(({point} - {name}_ORIGIN) * {name}_SCALE, {vec}(0.0), "
              f"{vec}({name}_CELLS) - 0.5));", span, "(the point's cell)"),
             ("    int cell = " + (f"q.x + {name}_CELLS.x * (q.y + {name}_CELLS.y * q.z);" if dim == 3
                                   else f"q.x + {name}_CELLS.x * q.y;"), None, ""),
             (f"    float margin = max({name}_MARGIN[cell], length(max(abs({point} - {name}_CENTRE) - {name}_HALF, 0.0)));",
              span, "(no operand left out is nearer)")]
    if pairs:
        body.append((f"    if (margin < {acc}.x) {acc} = vec2(margin, {acc}.y);", None, ""))
    else:
        body.append((f"    {acc} = min({acc}, margin);", None, ""))
    body += [(f"    int i = {name}_START[cell];", None, ""), (f"    int end = {name}_START[cell + 1];", None, "")]
    if count_cost:
        body.append(("    sdfCost += end - i;", span, "(the cost view)"))
    for number, (kind, table) in enumerate(zip(grid.kinds, tables)):
        bound = kind.first + len(kind.members)
        last = number + 1 == len(grid.kinds)
        condition = "i < end" if last else f"i < end && {row('i')} < {bound}"
        body.append((f"    for (; {condition}; i++) {{", span, f"{kind.label}: {len(kind.members)} rows of {table.array}"))
        if table.width:
            offset = f"({row('i')} - {kind.first}) * {table.width}" if kind.first else f"{row('i')} * {table.width}"
            body.append((f"        int r = {offset};", None, ""))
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
    body.append(("}", None, ""))
    return GridCode(tuple(out), tuple(body))
