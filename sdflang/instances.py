"""Instancing: many operands of one union that differ only in their numbers, written as data.

With ``marcher(form: loop)`` the operands of a ``union`` that are the same chain of domain
operators ending in one primitive (``translate(sphere(r), v)``, ``rotXZ(box(b), a)``, ...),
every parameter a constant, are written as constant ``vec4`` arrays (the numbers that differ
from row to row, one to four rows an element, each line tagged with its rows' .sdf positions)
and a loop over them, instead of one line of code per operand: the driver compiles one copy of
the operand's code, however many rows there are. The union's minimum does not depend on the
order of its operands, so the rows may come after the other operands; with several material
ids the row carries its id. The arrays of a scene stay within :data:`sdflang.cull_grid.MAX_DATA`
elements, as the grid's do (:func:`sdflang.cull_grid.scene_loops`).

Not arrays of structs: Mesa (llvmpipe 22.3) builds a constant array of structs as a temporary,
element by element, in every invocation, where it keeps an array of vectors as constant data
(1,000 primitives over a plane, 320x180: 127 s to the first frame and 3.2 s a frame as structs,
2.2 s and 1.8 s as vectors). A loop reads two rows of two numbers from one element rather than
picking a half of it by ``i % 2`` (at 100 primitives: 62 ms a frame against 456 ms). What stays
slower than flat on llvmpipe at 1,000 (1.8 s against 0.47 s) is the reads: llvmpipe loads an
element indexed by a loop counter lane by lane, as it cannot tell that the index is the same in
every lane; a GPU reads it once for its whole warp.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from .expr import Const, Vec
from .scene import Material, Scene, SceneNode, ShapeNode, walk

# Fewer operands of one kind than this stay lines of code.
MIN_INSTANCES = 8
# Rows per group, a loop each: NVIDIA's GLSL compiler (driver 580) rejected a constructor of 3,334
# rows ("too much data in type constructor", when rows were structs); 1,000 compiled. Longer runs
# are split (and each group's vec4 arrays at sdflang.cull_grid.MAX_ELEMENTS elements).
MAX_ROWS = 1000


@dataclass(frozen=True)
class Field:
    """One parameter of the chain: the node's position in the chain, the mapping's argument."""

    level: int
    argument: str
    glsl_type: str
    name: str  # the struct's member: the entry's name and the argument's


@dataclass(frozen=True)
class InstanceGroup:
    """Operands (indices into the union's children) of one chain of entries."""

    entries: tuple  # the chain's catalogue entries, outermost first, the primitive last
    fields: tuple[Field, ...]
    members: tuple[int, ...]

    @property
    def label(self) -> str:
        return " ".join(entry.name for entry in self.entries)


def _constant(value) -> bool:
    if isinstance(value, Vec):
        return all(isinstance(item, Const) for item in value.items)
    return isinstance(value, Const)


def chain(node: SceneNode) -> Optional[list[ShapeNode]]:
    """The nodes of an instanceable operand, outermost first, or None: domain operators with
    constant arguments down to a primitive with constant ones. Material tags anywhere along the
    chain are not part of it: the operand has one primitive, so one material (:func:`material_of`),
    whichever node of the chain carries the tag."""
    return _chain(node)[0]


def not_a_chain(node: SceneNode) -> Optional[str]:
    """Why an operand is not instanceable (words for a diagnostic), or None where it is."""
    return _chain(node)[1]


def _chain(node: SceneNode) -> tuple[Optional[list[ShapeNode]], Optional[str]]:
    nodes = []
    while True:
        while isinstance(node, Material):
            node = node.shape
        entry = node.entry
        mapping = entry.primitive or entry.point
        if entry.combine is not None:
            return None, f"{entry.name}() combines shapes"
        if mapping is None or entry.distance is not None or entry.custom_point is not None:
            return None, f"{entry.name}() is not a domain operator that moves the point alone"
        prepared = dict(node.prepared)
        varying = [name for name in mapping.args if not _constant(prepared[name])]
        if varying:
            return None, f"{entry.name}()'s {varying[0]} is not a constant (it reads time or a param)"
        nodes.append(node)
        if entry.primitive is not None:
            return nodes, None
        node = node.children[0]


def material_of(node: SceneNode) -> int:
    """The material id of an instanceable operand (:func:`chain`): its outermost tag's, since a tag
    gives its id to everything under it (inner tags included, as the flat form writes it), 0 if
    it has none."""
    while isinstance(node, ShapeNode) and node.children:
        node = node.children[0]
    return node.material_id if isinstance(node, Material) else 0


def signature(nodes: list[ShapeNode]) -> tuple:
    """What operands must share to be rows of one array: per chained node its entry and, per
    argument, its name and width (1 for a number, the dimension of a vector)."""
    parts = []
    for node in nodes:
        prepared = dict(node.prepared)
        mapping = node.entry.primitive or node.entry.point
        parts.append((id(node.entry), tuple((name, prepared[name].dim if isinstance(prepared[name], Vec) else 1)
                                            for name in mapping.args)))
    return tuple(parts)


def union_instances(node: ShapeNode, corrected: set) -> list[InstanceGroup]:
    """The instance groups of one union's operands (none for other combinators)."""
    if node.entry.name != "union":
        return []
    by_signature: dict[tuple, list[int]] = {}
    chains: dict[tuple, list[ShapeNode]] = {}
    for index, child in enumerate(node.children):
        nodes = chain(child)
        if nodes is None or any(id(part) in corrected for part in nodes):
            continue
        key = signature(nodes)
        by_signature.setdefault(key, []).append(index)
        chains.setdefault(key, nodes)
    groups = []
    for key, members in by_signature.items():
        if len(members) < MIN_INSTANCES:
            continue
        nodes = chains[key]
        fields, names = [], set()
        for level, (_, widths) in enumerate(key):
            for argument, width in widths:
                name = f"{nodes[level].entry.name}_{argument}"
                name = name if name not in names else f"{name}{level}"
                names.add(name)
                fields.append(Field(level, argument, "float" if width == 1 else f"vec{width}", name))
        fields = tuple(fields)
        for start in range(0, len(members), MAX_ROWS):
            groups.append(InstanceGroup(tuple(n.entry for n in nodes), fields, tuple(members[start:start + MAX_ROWS])))
    return groups


def scene_instances(scene: Scene, corrections) -> dict[int, list[InstanceGroup]]:
    """``id(node)`` -> its instance groups, for every union of the scene that has some (all of them:
    :func:`sdflang.cull_grid.scene_loops` keeps those that fit the shader's constant data)."""
    corrected = set(corrections)
    found = {}
    for node in walk(scene.root):
        if isinstance(node, ShapeNode) and node.entry.name == "union":
            groups = union_instances(node, corrected)
            if groups:
                found[id(node)] = groups
    return found
