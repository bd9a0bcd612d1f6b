"""GLSL generation of the scene's distance function (and its material id, in the same pass).

The generator walks the checked IR and writes straight-line GLSL in a form whose size and
driver compile time grow linearly with the scene: a combinator accumulates into one
variable (``d1 = opUnion(d1, ...);``, one line per operand), and an operand that is a
primitive, perhaps under one operator, is written inline in that line rather than as a
named temporary per node (Mesa's link time grows as N^2 to N^3 with the number of named
temporaries). Each line is tagged with the .sdf position of the node that produced it and
the names of the nodes it holds. Every node role of the catalogue has one method
(primitive, operator, combinator, material tag); the GLSL of each helper comes from the
catalogue, and only the helpers the scene uses are emitted, dependencies first, in order of
first use.

Materials: where the scene's parts have several ids, the scene is written once, as
``vec2 sceneMap(p)`` (distance, id) in Quilez's style: a combinator over operands of
different ids accumulates a ``vec2`` through an ``op*Id`` helper that picks the id with the
distance. ``sceneSDF`` and ``sceneMaterial`` read its two components (a driver drops the id
work where only the distance is used). Where a blending combinator (blend_union, ...) joins
parts of different materials, the surface at the hit is written the same way
(``sceneBlendedSurface(p, n)``: a distance and a surface accumulated side by side, the surfaces
mixed by the blend's weight). Large unions are evaluated through a bounding volume hierarchy
(:mod:`sdflang.bvh`) or as data and loops (:mod:`sdflang.instances`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from typing import Optional

from .version import __version__
from .catalogue import GlslFunction, Mapping, expression_helpers
from .corrections import GUARD_ABSOLUTE_SLACK, GUARD_RELATIVE_SLACK, BoxedCorrection, Correction, GuardedCorrection, ScaledCorrection, TwistCorrection
from .expr import FLOAT32_MAX, Const, Vec, glsl_float, to_glsl, vec_glsl
from .march_plan import MarchPlan
from .fast_init import fast_frozen_init
from .output_name import output_name
from .scene import Material, Scene, SceneNode, ShapeNode, walk
from .source import Span
from .params import uniform_chunks
from .source_map import Chunk, Generated, assemble
from .instances import chain as instance_chain, material_of
from .cull_grid import UnionGrid, grid_code, loop_table
from .template_loader import comment_safe, render

COMMENT_COLUMN = 52


@dataclass
class _Line:
    text: str
    span: Optional[Span] = None
    label: str = ""


@dataclass
class HelperSet:
    """The GLSL helpers a shader needs, in dependency order, and the node that first needed each."""

    functions: dict[str, GlslFunction] = field(default_factory=dict)
    first_use: dict[str, Span] = field(default_factory=dict)

    def add(self, function: GlslFunction, span: Span) -> None:
        for required in function.requires:
            self.add(required, span)
        if function.name not in self.functions:
            self.functions[function.name] = function
            self.first_use[function.name] = span

    def sources(self) -> list[str]:
        return [f.source for f in self.functions.values()]


@dataclass
class EmittedFunction:
    name: str
    lines: list[_Line]
    default_span: Optional[Span] = None  # where its untagged lines map, when none is tagged

    def text(self) -> str:
        out = []
        for line in self.lines:
            if line.span is None:
                out.append(line.text)
                continue
            tag = f"// {line.span.line}:{line.span.column} {line.label}".rstrip()
            out.append(f"{line.text.ljust(COMMENT_COLUMN - 1)} {tag}")
        return "\n".join(out)

    @property
    def first_span(self) -> Optional[Span]:
        return next((line.span for line in self.lines if line.span is not None), self.default_span)

    def chunk(self) -> Chunk:
        """The function after a blank line, each line with the span of the node that wrote it
        (the signature, ``return`` and braces: the function's first node's)."""
        first = self.first_span
        return Chunk("\n" + self.text(), first, (first,) + tuple(line.span or first for line in self.lines))


# Combinators whose helper is a GLSL builtin expression of the operands a and b.
BUILTIN_COMBINE = {"opUnion": "min({a}, {b})", "opIntersect": "max({a}, {b})", "opSubtract": "max({a}, -{b})"}
# Point mappings written as GLSL operators of the point ``p`` and the mapping's arguments: the
# catalogue's helper is that one expression, and a call is one more function for the driver to
# inline (and 11 more characters a line of a big scene).
BUILTIN_POINT = {"pTranslate2": "{p} - {0}", "pTranslate3": "{p} - {0}"}
_NAME = re.compile(r"^[\w.]+$")
_CALL = re.compile(r"^\w+\(.*\)$")


def _atom(text: str) -> str:
    """``text`` as an operand of a GLSL operator: in parentheses unless it is a name, a number or one call."""
    return text if _NAME.match(text) or (_CALL.match(text) and _closes_at_end(text)) else f"({text})"


def _closes_at_end(text: str) -> bool:
    """Whether the parenthesis a call's text opens closes at its end (``f(a) - g(b)``'s does not)."""
    depth = 0
    for position, char in enumerate(text):
        depth += (char == "(") - (char == ")")
        if depth == 0 and char == ")":
            return position == len(text) - 1
    return False


# An operand written inline (a primitive's call, perhaps under one operator) may be this long
# before its point or its distance gets a line of its own.
INLINE_LIMIT = 72


@fast_frozen_init
@dataclass(frozen=True)
class _Value:
    """What a node's GLSL evaluates to: ``text`` is an expression (``inline``: a primitive's call,
    perhaps inside an operator's, that holds the nodes ``names`` from ``span`` on) or a variable;
    a ``vec2`` of (distance, id) where ``pair``, else a distance of constant id ``material``.
    In a surface function a pair is two variables: the distance ``text`` and its ``surface``."""

    text: str
    inline: bool = False
    pair: bool = False
    material: str = "0.0"
    names: tuple[str, ...] = ()
    span: Optional[Span] = None
    surface: str = ""


def _label(node: SceneNode) -> str:
    return node.entry.name if isinstance(node, ShapeNode) else "@ id"


def _is_primitive(node: SceneNode) -> bool:
    while isinstance(node, Material):
        node = node.shape
    return node.entry.is_primitive


def _primitive_count(node: SceneNode) -> int:
    return sum(1 for part in walk(node) if isinstance(part, ShapeNode) and part.entry.is_primitive)


def _mixed_ids(root: SceneNode) -> set[int]:
    """``id(node)`` of the nodes whose parts have more than one material id (post-order, no recursion)."""
    ids: dict[int, frozenset] = {}
    stack = [(root, False)]
    while stack:
        node, visited = stack.pop()
        if isinstance(node, Material):
            ids[id(node)] = frozenset((node.material_id,))
            continue
        if not node.children:
            ids[id(node)] = frozenset((0,))
        elif visited:
            ids[id(node)] = frozenset().union(*(ids[id(child)] for child in node.children))
        else:
            stack.append((node, True))
            stack.extend((child, False) for child in node.children)
    return {key for key, value in ids.items() if len(value) > 1}


class SdfEmitter:
    """Writes ``float NAME(vecN p)`` for a scene (its distance), or ``vec2 NAME(vecN p)`` (its
    distance and material id); or ``TYPE NAME(vec3 p, vec3 n)``, its blended surface (see
    :meth:`surface_function`).

    ``corrections`` maps ``id(node)`` to the analysis's local Lipschitz correction of that
    node's distance (:data:`sdflang.corrections.Correction`: a factor 1/L, constant or on
    ``time``, or a factor within a guard box); nodes absent from it are emitted as they are.
    ``hierarchies`` maps ``id(node)`` of large unions to their :class:`sdflang.bvh.Hierarchy`.
    """

    def __init__(self, scene: Scene, helpers: Optional[HelperSet] = None, corrections: Optional[dict] = None,
                 hierarchies: Optional[dict] = None, count_cost: bool = False, instances: Optional[dict] = None):
        self.scene = scene
        # Unions whose like operands are rows of a constant array and a loop (sdflang.instances).
        self.instances = instances or {}
        self._array_names: set[str] = set()
        self._struct_names: dict[tuple, str] = {}  # the rows' struct of each chain and fields
        self.helpers = helpers if helpers is not None else HelperSet()
        self.corrections = corrections or {}
        self.hierarchies = hierarchies or {}
        # The cost view: add the primitives each evaluation computes to the global int sdfCost.
        self.count_cost = count_cost
        self._deform_names: dict[int, str] = {}
        self._surface_type: Optional[str] = None
        self.mixes = 0  # the materials mixed by the last surface function (blend_union, ...)

    def function(self, name: str, with_ids: bool) -> EmittedFunction:
        self._surface_type = None
        kind = "vec2" if with_ids else "float"
        return self._function(f"{kind} {name}(vec{self.scene.dim} p) {{", name, with_ids)

    def surface_function(self, name: str, surface_type: str) -> EmittedFunction:
        """``TYPE NAME(vec3 p, vec3 n)``: the surface at the hit, where each part's is its material's
        ``sceneSurface(id, p, n)``, a combinator picks one side's as ``sceneMaterial`` does (``?:``, or
        ``pickSurface`` for a structure), and a blending combinator mixes both sides' by its weight
        (``mixSurface``, or ``mix`` for colours).
        :attr:`mixes` counts the mixes written: none, and ``sceneSurface(sceneMaterial(p), p, n)``
        is the same surface."""
        self._surface_type = surface_type
        self.mixes = 0
        try:
            function = self._function(f"{surface_type} {name}(vec3 p, vec3 n) {{", name, True)
        finally:
            self._surface_type = None
        comment = ["// The surface at the hit: each part's material, mixed by the blend's weight where a blending",
                   "// combinator (blend_union, ...) joins parts of different materials."]
        function.lines[:0] = [_Line(text) for text in comment]
        return function

    def _leaf(self, material_id: str) -> str:
        """A part's material: its id, or in a surface function its surface at the hit."""
        return material_id if self._surface_type is None else f"sceneSurface({material_id}, p, n)"

    def _pair_distance(self, value: _Value) -> str:
        """The distance of a pair: its ``.x``, or in a surface function its own variable."""
        return value.text if self._surface_type is not None else f"{value.text}.x"

    def _function(self, signature: str, name: str, with_ids: bool) -> EmittedFunction:
        self._lines: list[_Line] = []
        self._counter = 0
        self._depth = 1
        self._mixed = _mixed_ids(self.scene.root) if with_ids else set()
        self._culled_primitives = 0  # primitives inside box tests (counted where they run)
        self._globals: list[_Line] = []  # the instance arrays, before the function
        self._array_names.clear()
        self._struct_names.clear()
        root = self.scene.root
        value = self._node(root, "p", id(root) in self._mixed)
        if value.inline:
            value = self._bind(value)
        if with_ids and self._surface_type is not None:
            result = value.surface if value.pair else self._leaf(value.material)
        elif with_ids:
            result = value.text if value.pair else f"vec2({value.text}, {value.material})"
        else:
            result = value.text
        cost = []
        if self.count_cost:
            always = _primitive_count(root) - self._culled_primitives
            cost = [_Line(f"    sdfCost += {always};", root.span, "(the cost view: primitives evaluated)")]
        body = self._globals + [_Line(signature)] + cost + self._lines + [_Line(f"    return {result};"), _Line("}")]
        return EmittedFunction(name, body)

    # --- helpers -----------------------------------------------------------------------

    def _fresh(self, prefix: str) -> str:
        self._counter += 1
        return f"{prefix}{self._counter}"

    def _line(self, text: str, span: Optional[Span], label: str) -> None:
        self._lines.append(_Line("    " * self._depth + text, span, label))

    def _emit(self, text: str, node: SceneNode, note: str = "") -> None:
        label = _label(node)
        self._line(text, node.span, f"{label} {note}" if note else label)

    def _args(self, node: ShapeNode, mapping: Mapping) -> list[str]:
        prepared = dict(node.prepared)
        angles = _angles(node.entry)
        needs: set = set()
        out = []
        for name in mapping.args:
            value = prepared[name]
            if type(value) is Vec:
                out.append(_constant_vec_glsl(value) or vec_glsl(value, needs=needs))
            elif type(value) is Const and name not in angles:
                out.append(glsl_float(value.value))  # what to_glsl writes for a constant
            else:
                out.append(to_glsl(value, angle=name in angles, needs=needs))
        if needs:
            for helper in expression_helpers(needs):
                self.helpers.add(helper, node.span)
        return out

    def _call(self, mapping: Mapping, node: ShapeNode, first: list[str]) -> str:
        self.helpers.add(mapping.glsl, node.span)
        return f"{mapping.glsl.name}({', '.join(first + self._args(node, mapping))})"

    def _point_call(self, mapping: Mapping, node: ShapeNode, point: str) -> str:
        """A domain operator's point: its helper's call, or the operator that is the helper (``p - t``)."""
        builtin = BUILTIN_POINT.get(mapping.glsl.name)
        if builtin is None:
            return self._call(mapping, node, [point])
        return builtin.format(*(_atom(arg) for arg in self._args(node, mapping)), p=point)

    def _bind(self, value: _Value) -> _Value:
        """An inline distance on a line of its own, in a variable."""
        variable = self._fresh("d")
        self._line(f"float {variable} = {value.text};", value.span, " ".join(value.names))
        return _Value(variable, material=value.material)

    # --- one method per node role ---------------------------------------------------------

    def _node(self, node: SceneNode, point: str, pairs: bool) -> _Value:
        if isinstance(node, Material):
            value = self._node(node.shape, point, False)
            return _Value(value.text, value.inline, value.pair, glsl_float(float(node.material_id)), value.names,
                          value.span, value.surface)
        entry = node.entry
        if entry.is_primitive:
            mapping = entry.primitive if entry.custom_primitive is None else entry.primitive_mapping(dict(node.prepared))
            value = _Value(self._call(mapping, node, [point]), inline=True, names=(entry.name,), span=node.span)
        elif entry.combine is not None:
            value = self._combinator(node, point, pairs)
        else:
            value = self._operator(node, point, pairs)
        correction = self.corrections.get(id(node))
        if correction is not None:
            value = self._correct(correction, node, value, point)
        return value

    def _correct(self, correction: Correction, node: SceneNode, value: _Value, point: str) -> _Value:
        """The line that applies the analysis's correction to a node's distance."""
        distance = self._pair_distance(value) if value.pair else value.text
        if isinstance(correction, GuardedCorrection):
            self.helpers.add(guard_helper(correction.dim), node.span)
            corrected = guard_call(correction, distance, point)
            note = "(Lipschitz correction: 1/L within a guard box)"
        elif isinstance(correction, BoxedCorrection):
            self.helpers.add(boxed_helper(correction.dim), node.span)
            corrected = boxed_call(correction, distance, point)
            note = "(Lipschitz correction: 1/L, never below the distance to its box)"
        elif isinstance(correction, TwistCorrection):
            for helper in twist_helpers(correction):
                self.helpers.add(helper, node.span)
            corrected = twist_call(correction, distance, point)
            note = "(Lipschitz correction: 1/L at the point's radius" + (
                ", never below the distance to its box)" if correction.boxed else ")")
        elif isinstance(correction, ScaledCorrection):
            if isinstance(correction.factor, Const) and correction.factor.value == 1.0:
                return value
            corrected = f"{distance} * {_factor_glsl(correction.factor)}"
            note = "(Lipschitz correction: 1/L)"
        else:
            raise TypeError(f"not a correction (sdflang.corrections): {correction!r}")
        if value.pair:
            self._emit(f"{distance} = {corrected};", node, note)
            return value
        variable = self._fresh("d")
        self._emit(f"float {variable} = {corrected};", node, note)
        return _Value(variable, material=value.material)

    def _operator(self, node: ShapeNode, point: str, pairs: bool) -> _Value:
        entry = node.entry
        child = node.children[0]
        inner = point
        inline_point = False
        point_mapping = entry.point
        if entry.custom_point is not None:
            point_mapping = entry.custom_point(dict(node.prepared), self._deform_name(node))
        if point_mapping is not None:
            call = self._point_call(point_mapping, node, point)
            if _is_primitive(child) and id(child) not in self.corrections and len(call) <= INLINE_LIMIT:
                inner, inline_point = call, True
            else:
                inner = self._fresh("p")
                self._emit(f"vec{child.dim} {inner} = {call};", node)
        value = self._node(child, inner, pairs)
        if inline_point:
            value = _Value(value.text, value.inline, value.pair, value.material, (entry.name,) + value.names, node.span,
                           value.surface)
        if entry.distance is None:
            return value
        if value.pair:
            distance = self._pair_distance(value)
            first = [distance, point] if entry.distance.with_point else [distance]
            self._emit(f"{distance} = {self._call(entry.distance, node, first)};", node)
            return value
        if value.inline and len(value.text) > INLINE_LIMIT:
            value = self._bind(value)
        first = [value.text, point] if entry.distance.with_point else [value.text]
        names = value.names if inline_point else (entry.name,) + value.names
        return _Value(self._call(entry.distance, node, first), inline=True, material=value.material, names=names,
                      span=node.span)

    def _deform_name(self, node: ShapeNode) -> str:
        if id(node) not in self._deform_names:
            self._deform_names[id(node)] = f"pDeform{len(self._deform_names) + 1}"
        return self._deform_names[id(node)]

    def _combinator(self, node: ShapeNode, point: str, pairs: bool) -> _Value:
        """One line per operand, accumulating into the first operand's variable: ``d1 = min(d1, ...)``
        (a builtin where the catalogue's helper is one: Mesa links a chain of calls that take the
        running value several times slower), ``d1 = opSmoothUnion(d1, ..., k)``; with ids,
        ``d1 = d < d1.x ? vec2(d, id) : d1`` for a union, ``vec2(op(d1.x, d), pick)`` otherwise;
        in a surface function a distance and a surface side by side (:meth:`_surface_step`)."""
        entry = node.entry
        state = {"acc": None, "material": "0.0", "surface": ""}

        def operand(index: int) -> None:
            child = node.children[index]
            value = self._node(child, point, pairs and id(child) in self._mixed)
            acc = state["acc"]
            if acc is None:
                state["material"] = value.material
                if value.pair or (not value.inline and not pairs):
                    state["acc"], state["surface"] = value.text, value.surface
                    return
                if pairs and self._surface_type is not None:
                    self._first_surface(node, value, state)
                    return
                state["acc"] = self._fresh("d")
                text = f"vec2({value.text}, {value.material})" if pairs else value.text
                declaration = f"{'vec2' if pairs else 'float'} {state['acc']} = {text};"
                if value.inline:
                    self._line(declaration, value.span, " ".join(value.names))
                else:
                    self._emit(declaration, node)
                return
            if pairs and self._surface_type is not None:
                line = self._surface_step(node, acc, state["surface"], value)
            elif pairs:
                line = self._pair_step(node, acc, value)
            else:
                line = f"{acc} = {self._combine(node, acc, value.text)};"
            if value.inline:
                self._line(line, value.span, f"{entry.name}: {' '.join(value.names)}")
            else:
                self._emit(line, node)

        hierarchy = self.hierarchies.get(id(node))
        groups = self.instances.get(id(node), [])
        if isinstance(groups, UnionGrid):  # marcher(form: grid); a surface function stays flat
            grid, groups = (groups if not (pairs and self._surface_type is not None) else None), []
            if grid is not None:
                self._culling_grid(node, grid, point, pairs, state, operand)
                return _Value(state["acc"], pair=pairs, material=state["material"], surface=state["surface"])
        if groups:
            rows = {index for group in groups for index in group.members}
            for index in range(len(node.children)):
                if index not in rows:
                    operand(index)
            for group in groups:
                self._instance_loop(node, group, point, pairs, state)
        elif hierarchy is None:
            for index in range(len(node.children)):
                operand(index)
        else:
            for index in hierarchy.first:
                operand(index)
            self._group(node, hierarchy, hierarchy.root, point, pairs, state, operand)
        return _Value(state["acc"], pair=pairs, material=state["material"], surface=state["surface"])

    def _first_surface(self, node: ShapeNode, value: _Value, state: dict) -> None:
        """A surface function's accumulators from the first operand: its distance (a variable of its
        own where it is inline) and its surface."""
        if value.inline:
            state["acc"] = self._fresh("d")
            self._line(f"float {state['acc']} = {value.text};", value.span, " ".join(value.names))
        else:
            state["acc"] = value.text
        state["surface"] = self._fresh("s")
        self._emit(f"{self._surface_type} {state['surface']} = {self._leaf(value.material)};", node)

    def _surface_step(self, node: ShapeNode, acc: str, surface: str, value: _Value) -> str:
        """The line that combines a surface function's accumulators (distance ``acc``, ``surface``)
        with an operand: the surface picked as sceneMaterial picks the id, or mixed by a blending
        combinator's weight of the operand, then the distance combined."""
        if value.pair:
            distance, other, wrap = value.text, value.surface, lambda line: line  # noqa: E731
        elif not value.inline:
            distance, other, wrap = value.text, self._leaf(value.material), lambda line: line  # noqa: E731
        else:
            distance, other = "d", self._leaf(value.material)
            wrap = lambda line: f"{{ float d = {value.text}; {line} }}"  # noqa: E731
        if node.entry.blend is not None:
            self.mixes += 1
            mix = "mix" if self._surface_type == "vec3" else "mixSurface"
            picked = f"{mix}({surface}, {other}, {self._call(node.entry.blend, node, [acc, distance])})"
        else:
            condition = node.entry.pick_first[0].format(a=acc, b=distance)
            picked = (f"{condition} ? {surface} : {other}" if self._surface_type == "vec3"
                      else f"pickSurface({condition}, {surface}, {other})")  # WebGL allows no ?: on structures
        return wrap(f"{surface} = {picked}; {acc} = {self._combine(node, acc, distance)};")

    def _instance_loop(self, node: ShapeNode, group, point: str, pairs: bool, state: dict) -> None:
        """A union's like operands as rows of constant ``vec4`` arrays (the values that differ from
        row to row, :class:`sdflang.cull_grid._Table`'s layout) and a loop over each array, an
        element a pass (why not structs, nor a row a pass: :mod:`sdflang.instances`)."""
        base = "_".join(entry.name for entry in group.entries).upper()
        kind, table = loop_table(group, node, pairs, _fresh_name(base, self._array_names))
        for array, _, _ in table.arrays():
            self._array_names.add(array)
        for chained in instance_chain(node.children[group.members[0]]):
            self.helpers.add((chained.entry.primitive or chained.entry.point).glsl, chained.span)
        where = f"{node.span.line}:{node.span.column}"
        self._globals.append(_Line(f"// The {len(group.members)} operands {group.label} of the union at {where}, "
                                   f"{table.row_words(kind, pairs)}."))
        per = table.rows_per_element if table.width else 1  # rows an element holds, read together
        self._globals.extend(_Line(text, span, label) for text, span, label in
                             table.array_lines(kind, node, spans=True, repeat_last=True))
        self._globals.append(_Line(""))
        acc = state["acc"]
        if acc is None:
            acc = state["acc"] = self._fresh("d")
            state["material"] = glsl_float(float(material_of(node.children[group.members[0]])))
            start = "vec2(1e30, 0.0)" if pairs else "1e30"
            self._emit(f"{'vec2' if pairs else 'float'} {acc} = {start};", node, "(every operand is in the loops below)")
        inner = "    " * (self._depth + 1)
        for array, first, end in table.arrays():
            rows = end - first
            label = f"{rows} x {group.label}" + (f", the rows of {array}" if table.width else "")
            if per > 1:  # an element a pass: the last one's spare rows repeat its last row (min(d, d) = d)
                self._emit(f"for (int i = 0; i < {-(-rows // per)}; i++) {{", node, label + f", {per} an element")
                self._lines.append(_Line(f"{inner}vec4 e = {array}[i];"))
                slots = range(per)
            else:
                self._emit(f"for (int i = 0; i < {rows}; i++) {{", node, label)
                self._lines.extend(_Line(inner + line) for line in table.reads(array, "i"))
                slots = [None]
            for slot in slots:
                self._lines.append(_Line(inner + self._row_step(group, kind, table, point, pairs, acc, node, slot)))
            self._lines.append(_Line("    " * self._depth + "}"))

    def _row_step(self, group, kind, table, point: str, pairs: bool, acc: str, node: ShapeNode, slot) -> str:
        """The line that lowers ``acc`` by one row of an instance loop (``slot``: its place in the
        element ``e``, None where the row is read into ``v``)."""
        expression = point
        for level, entry in enumerate(group.entries):
            mapping = entry.primitive or entry.point
            arguments = table.arguments(kind, level, slot)
            builtin = BUILTIN_POINT.get(mapping.glsl.name)
            if builtin is not None:
                expression = builtin.format(*arguments, p=expression)
            else:
                expression = f"{mapping.glsl.name}({', '.join([expression] + arguments)})"
        if pairs:
            identity = table.value(len(table.shared) - 1, slot)
            return f"{{ float d = {expression}; {acc} = d < {acc}.x ? vec2(d, {identity}) : {acc}; }}"
        return f"{acc} = {self._combine(node, acc, expression)};"

    def _culling_grid(self, node: ShapeNode, grid: UnionGrid, point: str, pairs: bool, state: dict, operand) -> None:
        """A union through its culling grids (:mod:`sdflang.cull_grid`): the operands outside them
        as lines, then a block per grid; their arrays go before the function."""
        for index in grid.always:
            operand(index)
        first = node.children[grid.parts[0].kinds[0].members[0]]
        if state["acc"] is None:
            state["acc"] = self._fresh("d")
            state["material"] = glsl_float(float(material_of(first)))
            start = "vec2(1e30, 0.0)" if pairs else "1e30"
            self._emit(f"{'vec2' if pairs else 'float'} {state['acc']} = {start};", node, "(every operand is in the grid)")
        for part in grid.parts:
            number = 1
            while f"GRID{number}" in self._array_names:
                number += 1
            self._array_names.add(f"GRID{number}")
            code = grid_code(part, node, f"GRID{number}", point, state["acc"], pairs, self.helpers.add, self.count_cost)
            self._globals.extend(_Line(text, span, label) for text, span, label in code.globals)
            indent = "    " * self._depth
            self._lines.extend(_Line(indent + text, span, label) for text, span, label in code.body)
            self._culled_primitives += sum(_primitive_count(node.children[i]) for kind in part.kinds for i in kind.members)
        if grid.overflow is not None:
            self._group(node, grid.overflow, grid.overflow.root, point, pairs, state, operand)

    def _combine(self, node: ShapeNode, a: str, b: str) -> str:
        """The combinator's distance of ``a`` and ``b``: a builtin where there is one, else its helper."""
        builtin = BUILTIN_COMBINE.get(node.entry.combine.glsl.name)
        if builtin is not None and not node.entry.combine.args:
            return builtin.format(a=a, b=b)
        return self._call(node.entry.combine, node, [a, b])

    def _pair_step(self, node: ShapeNode, acc: str, value: _Value) -> str:
        """The line that combines a (distance, id) accumulator with an operand, picking the id."""
        first = node.entry.pick_first[0]
        if value.pair:
            other, other_id, wrap = value.text, f"{value.text}.y", lambda line: line
            distance = f"{value.text}.x"
        elif not value.inline:
            other, other_id, distance = f"vec2({value.text}, {value.material})", value.material, value.text
            wrap = lambda line: line  # noqa: E731
        else:
            other, other_id, distance = f"vec2(d, {value.material})", value.material, "d"
            wrap = lambda line: f"{{ float d = {value.text}; {line} }}"  # noqa: E731
        if node.entry.combine.glsl.name == "opUnion":
            return wrap(f"{acc} = {distance} < {acc}.x ? {other} : {acc};")
        combined = self._combine(node, f"{acc}.x", distance)
        pick = first.format(a=f"{acc}.x", b=distance)
        return wrap(f"{acc} = vec2({combined}, {pick} ? {acc}.y : {other_id});")

    def _group(self, node: ShapeNode, hierarchy, group, point: str, pairs: bool, state: dict, operand) -> None:
        """One group of a hierarchy: its box test (none before the first operand, which has
        nothing to compare with), then its operands or its parts."""
        tested = state["acc"] is not None
        if tested:
            dim = node.dim
            self.helpers.add(bounds_helper(dim), node.span)
            centre, half = group.centre_half()
            vec = lambda values: f"vec{dim}({', '.join(glsl_float(v) for v in values)})"  # noqa: E731
            so_far = f"{state['acc']}.x" if pairs else state["acc"]
            if hierarchy.margin > 0:
                so_far += f" + {glsl_float(hierarchy.margin)}"
            self._emit(f"if (dBounds{dim}({point}, {vec(centre)}, {vec(half)}) < {so_far}) {{", node,
                       f"(bounds of {group.size} operands)")
            self._depth += 1
            if self.count_cost and group.members:
                count = sum(_primitive_count(node.children[index]) for index in group.members)
                self._culled_primitives += count
                self._line(f"sdfCost += {count};", node.span, "(the cost view)")
        for index in group.members:
            operand(index)
        for part in group.parts:
            self._group(node, hierarchy, part, point, pairs, state, operand)
        if tested:
            self._depth -= 1
            self._lines.append(_Line("    " * self._depth + "}"))


def _fresh_name(base: str, taken: set) -> str:
    """``base``, or ``base2``, ``base3``, ... : the first not in ``taken`` (which it joins)."""
    name, number = base, 1
    while name in taken:
        number += 1
        name = f"{base}{number}"
    taken.add(name)
    return name


def bounds_helper(dim: int) -> GlslFunction:
    """``dBounds2``/``dBounds3``: the box test of :mod:`sdflang.bvh`."""
    return GlslFunction(f"dBounds{dim}", f"""// Distance from p to the box of centre c and half-size h (0 inside), the test of a
// bounding volume hierarchy: the operands in the box are evaluated only where it is below
// the distance found so far, as none of them can be nearer than their box.
float dBounds{dim}(vec{dim} p, vec{dim} c, vec{dim} h) {{
    return length(max(abs(p - c) - h, 0.0));
}}""")


def _constant_vec_glsl(vec: Vec) -> Optional[str]:
    """What :func:`sdflang.expr.vec_glsl` writes for a vector of constants (None for another vector)."""
    items = []
    for item in vec.items:
        if type(item) is not Const:
            return None
        items.append(glsl_float(item.value))
    if len(set(items)) == 1:
        return f"vec{len(items)}({items[0]})"
    return f"vec{len(items)}({', '.join(items)})"


# id(entry) -> (entry, the names of its angle parameters); the entry held so that an id reused
# by another entry is not taken.
_ANGLES: dict[int, tuple[object, frozenset]] = {}


def _angles(entry) -> frozenset:
    known = _ANGLES.get(id(entry))
    if known is None or known[0] is not entry:
        known = _ANGLES[id(entry)] = (entry, frozenset(p.name for p in entry.params if p.angle))
    return known[1]


def _factor_glsl(factor) -> str:
    return glsl_float(factor.value) if isinstance(factor, Const) else f"({to_glsl(factor)})"


def guard_helper(dim: int) -> GlslFunction:
    """``dGuard2``/``dGuard3``: the GLSL of :class:`sdflang.corrections.GuardedCorrection`."""
    components = "max(q.x, q.y)" if dim == 2 else "max(max(q.x, q.y), q.z)"
    return GlslFunction(f"dGuard{dim}", f"""// Local Lipschitz correction with a guard box (centre c, half-size h): within the box grown
// by m, the distance d times f = 1/L (L bounded over that grown box); outside, the distance to
// the box with d's sign, a bound because the surface lies inside the box.
float dGuard{dim}(float d, vec{dim} p, float f, vec{dim} c, vec{dim} h, float m) {{
    vec{dim} q = abs(p - c) - h;
    return {components} > m ? sign(d) * length(max(q, 0.0)) : d * f;
}}""")


def guard_call(correction: GuardedCorrection, distance: str, point: str) -> str:
    centre, half = correction.centre_half()
    dim = correction.dim
    vec = lambda values: f"vec{dim}({', '.join(glsl_float(v) for v in values)})"  # noqa: E731
    return (f"dGuard{dim}({distance}, {point}, {_factor_glsl(correction.factor)}, {vec(centre)}, {vec(half)}, "
            f"{glsl_float(correction.margin)})")


def boxed_helper(dim: int) -> GlslFunction:
    """``dBoxed2``/``dBoxed3``: the GLSL of :class:`sdflang.corrections.BoxedCorrection`."""
    components = "max(q.x, q.y)" if dim == 2 else "max(q.x, max(q.y, q.z))"
    return GlslFunction(f"dBoxed{dim}", f"""// Local Lipschitz correction that stays local: d times f = 1/L, never below the signed
// distance to the box (centre c, half-size h) that holds the solid. Both are bounds, so
// their maximum is one; far from the box it is the box's distance (full steps there).
float dBoxed{dim}(float d, vec{dim} p, float f, vec{dim} c, vec{dim} h) {{
    vec{dim} q = abs(p - c) - h;
    return max(d * f, length(max(q, 0.0)) + min({components}, 0.0));
}}""")


def boxed_call(correction: BoxedCorrection, distance: str, point: str) -> str:
    centre, half = correction.centre_half()
    dim = correction.dim
    vec = lambda values: f"vec{dim}({', '.join(glsl_float(v) for v in values)})"  # noqa: E731
    return f"dBoxed{dim}({distance}, {point}, {_factor_glsl(correction.factor)}, {vec(centre)}, {vec(half)})"


# The marched ray's direction, for the local corrections that bound the field along it.
RAY_DIRECTION = GlslFunction("sdfRay", """// The unit direction of the ray that march() or a hard shadow's march follows while it runs,
// vec3(0.0) while sceneSDF is read for anything else (normals, materials, soft shadows'
// penumbrae, occlusion): a local correction may then bound the field along that ray alone, the
// distance to the surface along it (all that a sphere tracer's step, its hit test and its
// over-relaxation's overlap test need).
vec3 sdfRay = vec3(0.0);""")

TWIST_HELPER = GlslFunction("dTwist", """// Twist's local Lipschitz correction (about Y at rate k, its surface within radius r of the
// axis; sdflang.corrections.TwistBound): d over sigma(k rho) = (k rho + sqrt(4 + (k rho)^2)) / 2,
// the untwisting map's largest stretch on the way from p to the surface, where
// rho = min(|p.xz| + |d|, max(|p.xz|, r)). A bound; at rho = r it is the global 1/L.
float dTwist(float d, vec3 p, float k, float r) {
    float rho = length(p.xz);
    float s = abs(k) * min(rho + abs(d), max(rho, r));
    return 2.0 * d / (s + sqrt(4.0 + s * s));
}""")

TWIST_RAY_HELPER = GlslFunction("dTwistRay", """// dTwist where a march follows the ray sdfRay: d over the untwisting map's largest stretch
// along the ray, a bound on the distance along it. In the twist's frame (v_y = v.a, a: its Y
// axis) the map stretches v by |J v| = |(v_h + w v_y, v_y)| with |w| = s = k rho, so with
// c = |v_y|: |J v|^2 <= 1 + (s c)^2 + 2 s c sqrt(1 - c^2), equal where v_h lies along w, never
// above sigma(k rho)^2 or (1 + s c)^2. Without a ray, sigma(k rho).
float dTwistRay(float d, vec3 p, float k, float r, vec3 a) {
    float rho = length(p.xz);
    float s = abs(k) * min(rho + abs(d), max(rho, r));
    if (dot(sdfRay, sdfRay) == 0.0) return 2.0 * d / (s + sqrt(4.0 + s * s));
    float c = min(abs(dot(sdfRay, a)), 1.0);
    float sc = s * c;
    return d / sqrt(1.0 + sc * (sc + 2.0 * sqrt(1.0 - c * c)));
}""", (RAY_DIRECTION,))


def twist_helpers(correction: TwistCorrection) -> list[GlslFunction]:
    """The helpers of :class:`sdflang.corrections.TwistCorrection`'s GLSL."""
    helpers = [TWIST_HELPER if correction.ray_axis is None else TWIST_RAY_HELPER]
    if correction.boxed:
        helpers.append(boxed_helper(3))
    return helpers


def twist_call(correction: TwistCorrection, distance: str, point: str) -> str:
    bound = correction.bound
    rate = glsl_float(bound.rate.value) if isinstance(bound.rate, Const) else f"({to_glsl(bound.rate)})"
    # Grown so that float32 never shrinks it; at most the largest float32 (the radius of a huge shape).
    radius = glsl_float(min(bound.radius * (1 + GUARD_RELATIVE_SLACK) + GUARD_ABSOLUTE_SLACK, FLOAT32_MAX))
    if correction.ray_axis is None:
        call = f"dTwist({distance}, {point}, {rate}, {radius})"
    else:
        call = f"dTwistRay({distance}, {point}, {rate}, {radius}, vec3({', '.join(glsl_float(v) for v in correction.ray_axis)}))"
    if not correction.boxed:
        return call
    centre, half = correction.centre_half()
    vec = lambda values: f"vec3({', '.join(glsl_float(v) for v in values)})"  # noqa: E731
    return f"dBoxed3({call}, {point}, 1.0, {vec(centre)}, {vec(half)})"


def emit_scene_functions(scene: Scene, with_material: bool = False, corrections: Optional[dict] = None,
                         hierarchies: Optional[dict] = None, count_cost: bool = False,
                         instances: Optional[dict] = None):
    """The helpers and the scene functions: ``sceneSDF`` and, if asked, ``sceneMaterial``.

    With materials the scene is written once, as ``vec2 sceneMap(p)`` (distance, id), and
    ``sceneSDF`` and ``sceneMaterial`` read its components. ``hierarchies``
    (:func:`sdflang.bvh.scene_hierarchies`) evaluates large unions through their bounding
    volume hierarchy, ``instances`` (:func:`sdflang.instances.scene_instances`) writes their
    like operands as data and loops. ``count_cost`` (the cost view) declares ``int sdfCost``,
    the primitive evaluations of the pixel, which the scene function adds to.
    Returns (helpers, [functions]).
    """
    helpers, functions, _ = emit_shader_functions(scene, with_material, corrections, hierarchies=hierarchies,
                                                  count_cost=count_cost, instances=instances)
    return helpers, functions


def emit_shader_functions(scene: Scene, with_material: bool = False, corrections: Optional[dict] = None,
                          surface_type: Optional[str] = None, hierarchies: Optional[dict] = None,
                          count_cost: bool = False, instances: Optional[dict] = None):
    """As :func:`emit_scene_functions`, and with ``surface_type`` (``Surface`` or ``vec3``) the
    blended surface ``sceneBlendedSurface(p, n)`` where the scene mixes materials (blend_union, ...),
    else None. Its helpers (the weights) are in the set; the function itself calls ``sceneSurface``,
    so it goes after the materials. It is evaluated once a pixel, at the hit: flat, uncounted.

    Returns (helpers, [functions], blended surface or None).
    """
    helpers = HelperSet()
    emitter = SdfEmitter(scene, helpers, corrections, hierarchies, count_cost, instances)
    counter = [_Line("int sdfCost = 0;  // primitive evaluations of this pixel (the cost view)")] if count_cost else []
    if not with_material:
        function = emitter.function("sceneSDF", with_ids=False)
        function.lines[:0] = counter + ([_Line("")] if counter else [])
        return helpers, [function], None
    scene_map = emitter.function("sceneMap", with_ids=True)
    vec = f"vec{scene.dim}"
    span = scene_map.first_span
    readers = [EmittedFunction(name, [_Line(f"// {comment}"), _Line(f"float {name}({vec} p) {{"),
                                      _Line(f"    return sceneMap(p).{component};"), _Line("}")])
               for name, component, comment in (
                   ("sceneSDF", "x", "The scene's distance (the driver drops the id work it does not use)."),
                   ("sceneMaterial", "y", "The material id of the part nearest p."))]
    readers = [replace(reader, default_span=span) for reader in readers]
    signature = next(i for i, line in enumerate(scene_map.lines) if line.text.startswith("vec2 sceneMap("))
    scene_map.lines[signature:signature] = [
        _Line("// The scene's distance and material id at p (x: distance, y: id), in one pass.")]
    scene_map.lines[:0] = counter + ([_Line("")] if counter else [])
    blended = None
    if surface_type is not None and _has_blend(scene):
        surface_emitter = SdfEmitter(scene, helpers, corrections)
        blended = surface_emitter.surface_function("sceneBlendedSurface", surface_type)
        if not surface_emitter.mixes:
            blended = None
    return helpers, [scene_map] + readers, blended


def _has_blend(scene: Scene) -> bool:
    return any(isinstance(node, ShapeNode) and node.entry.blend is not None for node in walk(scene.root))


def scene_chunks(helpers: HelperSet, functions: list[EmittedFunction]) -> list[Chunk]:
    """The helpers (each at the node that first needed it) and the scene functions, as chunks."""
    chunks = [Chunk("\n" + source, helpers.first_use[name]) for name, source in zip(helpers.functions, helpers.sources())]
    return chunks + [function.chunk() for function in functions]


def sdf_banner(plan: MarchPlan) -> str:
    """What the generated ``sceneSDF`` is, for the banner of the ``sdf`` target (comment lines)."""
    if plan.exactness == "exact":
        return "Analysis: sceneSDF is the exact signed distance."
    if plan.exactness == "bound":
        return "Analysis: sceneSDF is a bound of the distance (never larger): safe at full step."
    if plan.exactness == "corrected":
        shown = f"{plan.lipschitz:.3g}" if math.isfinite(plan.lipschitz) else "a time-dependent bound"
        return (f"Analysis: sceneSDF is corrected to a bound: the parts that overestimate (L up to {shown})\n"
                "// are divided by their Lipschitz bound L (the lines marked 'Lipschitz correction').")
    return "Analysis: sceneSDF overestimates distances (no local correction): march with a step factor."


def generate_sdf_target(scene: Scene, plan: MarchPlan) -> Generated:
    """The ``sdf`` target: the banner, then ``sceneSDF`` and the helpers it needs, nothing else.

    ``plan`` (:func:`sdflang.march_plan.plan_sdf`) carries the corrections: under the
    policy ``auto`` ``sceneSDF`` is a bound wherever the analysis finds one; under
    ``global`` or a number it is the field as written. The banner says which.
    """
    helpers, functions = emit_scene_functions(scene, corrections=plan.corrections, hierarchies=plan.hierarchies,
                                              instances=plan.instances)
    banner = render("sdf.glsl.j2", version=__version__, filename=comment_safe(output_name(scene.source.filename)), dim=scene.dim,
                    exactness=sdf_banner(plan), uses_time=scene.uses_time)
    uniforms = uniform_chunks(scene.params, scene.params_vary)
    return assemble([Chunk(banner, None), *uniforms] + scene_chunks(helpers, functions))
