"""GLSL generation of the scene's distance function (and its material function).

The generator walks the checked IR and writes straight-line GLSL: one local variable
per node, each line tagged with the .sdf position that produced it. Every node role
of the catalogue has one method (primitive, operator, combinator, material tag);
the GLSL of each helper comes from the catalogue, and only the helpers the scene
uses are emitted, dependencies first, in order of first use.
"""

from __future__ import annotations

import math
import re

from dataclasses import dataclass, field
from typing import Optional

from .version import __version__
from .catalogue import GlslFunction, Mapping, expression_helpers
from .corrections import GUARD_ABSOLUTE_SLACK, GUARD_RELATIVE_SLACK, BoxedCorrection, Correction, GuardedCorrection, ScaledCorrection, TwistCorrection
from .expr import Const, Vec, glsl_float, to_glsl, vec_glsl
from .march_plan import MarchPlan
from .output_name import output_name
from .scene import Material, Scene, SceneNode, ShapeNode, walk
from .source import Span
from .params import uniform_chunks
from .source_map import Chunk, Generated, assemble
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
        return next((line.span for line in self.lines if line.span is not None), None)

    def chunk(self) -> Chunk:
        """The function after a blank line, each line with the span of the node that wrote it
        (the signature, ``return`` and braces: the function's first node's)."""
        first = self.first_span
        return Chunk("\n" + self.text(), first, (first,) + tuple(line.span or first for line in self.lines))


_DEFINITION = re.compile(r"^\s*\w+\s+(\w+)\s*=\s*(.*)$")
_LOCAL = re.compile(r"\b[pdms]\d+\b")


def _live_lines(lines: list[_Line], result: str) -> list[_Line]:
    """The lines whose variable the result needs, directly or through other lines.

    The material function needs the operands' distances for its picks but not, for
    example, the union of the last two: that line is dropped rather than left dead.
    """
    needed = set(_LOCAL.findall(result))
    kept: list[_Line] = []
    for line in reversed(lines):
        definition = _DEFINITION.match(line.text)
        if definition and definition.group(1) not in needed:
            continue
        if definition:
            needed.update(_LOCAL.findall(definition.group(2)))
        kept.append(line)
    return kept[::-1]


class SdfEmitter:
    """Writes ``float NAME(vecN p)`` for a scene: its distance, or its material id; or
    ``TYPE NAME(vec3 p, vec3 n)``, its blended surface (see :meth:`surface_function`).

    ``corrections`` maps ``id(node)`` to the analysis's local Lipschitz correction of that
    node's distance (:data:`sdflang.corrections.Correction`: a factor 1/L, constant or on
    ``time``, or a factor within a guard box); nodes absent from it are emitted as they are.
    """

    def __init__(self, scene: Scene, helpers: Optional[HelperSet] = None, corrections: Optional[dict] = None):
        self.scene = scene
        self.helpers = helpers if helpers is not None else HelperSet()
        self.corrections = corrections or {}
        self._deform_names: dict[int, str] = {}
        self._surface_type: Optional[str] = None
        self.mixes = 0  # the materials mixed by the last surface function (blend_union, ...)

    def function(self, name: str, with_ids: bool) -> EmittedFunction:
        self._surface_type = None
        return self._function(f"float {name}(vec{self.scene.dim} p)", name, with_ids)

    def surface_function(self, name: str, surface_type: str) -> EmittedFunction:
        """``TYPE NAME(vec3 p, vec3 n)``: the surface at the hit, where each leaf is its material's
        ``sceneSurface(id, p, n)``, a combinator picks one side's as ``sceneMaterial`` does (``?:``, or
        ``pickSurface`` for a structure), and a blending combinator mixes both sides' by its weight
        (``mixSurface``, or ``mix`` for colours).
        :attr:`mixes` counts the mixes written: none, and ``sceneSurface(sceneMaterial(p), p, n)``
        is the same surface."""
        self._surface_type = surface_type
        self.mixes = 0
        try:
            comment = ["// The surface at the hit: each part's material, mixed by the blend's weight where a blending",
                       "// combinator (blend_union, ...) joins parts of different materials."]
            return self._function(f"{surface_type} {name}(vec3 p, vec3 n)", name, True, comment)
        finally:
            self._surface_type = None

    def _function(self, signature: str, name: str, with_ids: bool, comment: tuple = ()) -> EmittedFunction:
        self._lines: list[_Line] = []
        self._counter = 0
        distance, material = self._node(self.scene.root, "p", with_ids)
        result = material if with_ids else distance
        lines = _live_lines(self._lines, result)
        body = [_Line(text) for text in comment] + [_Line(f"{signature} {{")] + lines + [_Line(f"    return {result};"), _Line("}")]
        return EmittedFunction(name, body)

    def _leaf(self, material_id: str) -> str:
        """A part's material: its id, or in a surface function its surface at the hit."""
        return material_id if self._surface_type is None else f"sceneSurface({material_id}, p, n)"

    # --- helpers -----------------------------------------------------------------------

    def _fresh(self, prefix: str) -> str:
        self._counter += 1
        return f"{prefix}{self._counter}"

    def _emit(self, text: str, node: SceneNode, note: str = "") -> None:
        label = node.entry.name if isinstance(node, ShapeNode) else "@ id"
        label = f"{label} {note}" if note else label
        self._lines.append(_Line("    " + text, node.span, label))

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

    # --- one method per node role ---------------------------------------------------------

    def _node(self, node: SceneNode, point: str, with_ids: bool) -> tuple[str, str]:
        if isinstance(node, Material):
            return self._material(node, point, with_ids)
        entry = node.entry
        if entry.is_primitive:
            distance, material = self._primitive(node, point)
        elif entry.combine is not None:
            distance, material = self._combinator(node, point, with_ids)
        else:
            distance, material = self._operator(node, point, with_ids)
        correction = self.corrections.get(id(node))
        if correction is not None:
            distance = self._correct(correction, node, distance, point)
        return distance, material

    def _correct(self, correction: Correction, node: SceneNode, distance: str, point: str) -> str:
        """The line that applies the analysis's correction to a node's distance (its variable)."""
        if isinstance(correction, GuardedCorrection):
            self.helpers.add(guard_helper(correction.dim), node.span)
            corrected = self._fresh("d")
            self._emit(f"float {corrected} = {guard_call(correction, distance, point)};", node,
                       "(Lipschitz correction: 1/L within a guard box)")
            return corrected
        if isinstance(correction, BoxedCorrection):
            self.helpers.add(boxed_helper(correction.dim), node.span)
            corrected = self._fresh("d")
            self._emit(f"float {corrected} = {boxed_call(correction, distance, point)};", node,
                       "(Lipschitz correction: 1/L, never below the distance to its box)")
            return corrected
        if isinstance(correction, TwistCorrection):
            for helper in twist_helpers(correction):
                self.helpers.add(helper, node.span)
            corrected = self._fresh("d")
            self._emit(f"float {corrected} = {twist_call(correction, distance, point)};", node,
                       "(Lipschitz correction: 1/L at the point's radius" + (", never below the distance to its box)"
                                                                              if correction.boxed else ")"))
            return corrected
        if not isinstance(correction, ScaledCorrection):
            raise TypeError(f"not a correction (sdflang.corrections): {correction!r}")
        if isinstance(correction.factor, Const) and correction.factor.value == 1.0:
            return distance
        corrected = self._fresh("d")
        self._emit(f"float {corrected} = {distance} * {_factor_glsl(correction.factor)};", node,
                   "(Lipschitz correction: 1/L)")
        return corrected

    def _material(self, node: Material, point: str, with_ids: bool) -> tuple[str, str]:
        distance, _ = self._node(node.shape, point, False)
        return distance, self._leaf(glsl_float(float(node.material_id)))

    def _primitive(self, node: ShapeNode, point: str) -> tuple[str, str]:
        variable = self._fresh("d")
        mapping = node.entry.primitive_mapping(dict(node.prepared))
        self._emit(f"float {variable} = {self._call(mapping, node, [point])};", node)
        return variable, self._leaf("0.0")

    def _operator(self, node: ShapeNode, point: str, with_ids: bool) -> tuple[str, str]:
        entry = node.entry
        inner = point
        point_mapping = entry.point
        if entry.custom_point is not None:
            point_mapping = entry.custom_point(dict(node.prepared), self._deform_name(node))
        if point_mapping is not None:
            inner = self._fresh("p")
            child_dim = node.children[0].dim
            self._emit(f"vec{child_dim} {inner} = {self._call(point_mapping, node, [point])};", node)
        distance, material = self._node(node.children[0], inner, with_ids)
        if entry.distance is not None:
            mapped = self._fresh("d")
            first = [distance, point] if entry.distance.with_point else [distance]
            self._emit(f"float {mapped} = {self._call(entry.distance, node, first)};", node)
            distance = mapped
        return distance, material

    def _deform_name(self, node: ShapeNode) -> str:
        if id(node) not in self._deform_names:
            self._deform_names[id(node)] = f"pDeform{len(self._deform_names) + 1}"
        return self._deform_names[id(node)]

    def _combinator(self, node: ShapeNode, point: str, with_ids: bool) -> tuple[str, str]:
        entry = node.entry
        distance, material = self._node(node.children[0], point, with_ids)
        for child in node.children[1:]:
            other, other_material = self._node(child, point, with_ids)
            combined = self._fresh("d")
            if with_ids and entry.blend is not None and self._surface_type is not None:
                material = self._mix(node, distance, other, material, other_material)
            elif with_ids:
                material = self._pick(node, distance, other, material, other_material)
            self._emit(f"float {combined} = {self._call(entry.combine, node, [distance, other])};", node)
            distance = combined
        return distance, material

    def _pick(self, node: ShapeNode, a: str, b: str, material_a: str, material_b: str) -> str:
        if material_a == material_b:
            return material_a
        condition = node.entry.pick_first[0].format(a=a, b=b)
        if self._surface_type == "vec3":
            variable = self._fresh("s")
            self._emit(f"vec3 {variable} = {condition} ? {material_a} : {material_b};", node)
            return variable
        if self._surface_type is not None:  # WebGL allows no ?: on structures
            variable = self._fresh("s")
            self._emit(f"{self._surface_type} {variable} = pickSurface({condition}, {material_a}, {material_b});", node)
            return variable
        variable = self._fresh("m")
        self._emit(f"float {variable} = {condition} ? {material_a} : {material_b};", node)
        return variable

    def _mix(self, node: ShapeNode, a: str, b: str, surface_a: str, surface_b: str) -> str:
        """Both sides' surfaces mixed by the blend's weight of b (the smooth min's mix factor)."""
        if surface_a == surface_b:
            return surface_a
        self.mixes += 1
        weight = self._call(node.entry.blend, node, [a, b])
        mix = "mix" if self._surface_type == "vec3" else "mixSurface"
        variable = self._fresh("s")
        self._emit(f"{self._surface_type} {variable} = {mix}({surface_a}, {surface_b}, {weight});", node,
                   "(materials mixed by the blend's weight)")
        return variable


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
RAY_DIRECTION = GlslFunction("sdfRay", """// The unit direction of the ray that march() follows while it runs, vec3(0.0) while sceneSDF
// is read for anything else (normals, shadows, occlusion): a local correction may then bound
// the field along that ray alone, the distance to the surface along it (all that a sphere
// tracer's step and its over-relaxation's overlap test need).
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

TWIST_RAY_HELPER = GlslFunction("dTwistRay", """// dTwist where march() follows the ray sdfRay: the smaller of sigma(k rho) and the stretch
// along the ray, 1 + k rho |v.a| (a: the twist's Y axis), a bound on the distance along it.
float dTwistRay(float d, vec3 p, float k, float r, vec3 a) {
    float rho = length(p.xz);
    float s = abs(k) * min(rho + abs(d), max(rho, r));
    float l = 0.5 * (s + sqrt(4.0 + s * s));
    return d / (dot(sdfRay, sdfRay) > 0.0 ? min(l, 1.0 + s * abs(dot(sdfRay, a))) : l);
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
    radius = glsl_float(bound.radius * (1 + GUARD_RELATIVE_SLACK) + GUARD_ABSOLUTE_SLACK)  # float32 never shrinks it
    if correction.ray_axis is None:
        call = f"dTwist({distance}, {point}, {rate}, {radius})"
    else:
        call = f"dTwistRay({distance}, {point}, {rate}, {radius}, vec3({', '.join(glsl_float(v) for v in correction.ray_axis)}))"
    if not correction.boxed:
        return call
    centre, half = correction.centre_half()
    vec = lambda values: f"vec3({', '.join(glsl_float(v) for v in values)})"  # noqa: E731
    return f"dBoxed3({call}, {point}, 1.0, {vec(centre)}, {vec(half)})"


def emit_scene_functions(scene: Scene, with_material: bool = False, corrections: Optional[dict] = None):
    """The helpers and the scene functions: ``sceneSDF`` and, if asked, ``sceneMaterial``.

    Returns (helpers, [functions]).
    """
    helpers, functions, _ = emit_shader_functions(scene, with_material, corrections)
    return helpers, functions


def emit_shader_functions(scene: Scene, with_material: bool = False, corrections: Optional[dict] = None,
                          surface_type: Optional[str] = None):
    """As :func:`emit_scene_functions`, and with ``surface_type`` (``Surface`` or ``vec3``) the
    blended surface ``sceneBlendedSurface(p, n)`` where the scene mixes materials (blend_union, ...),
    else None. Its helpers (the weights) are in the set; the function itself calls ``sceneSurface``,
    so it goes after the materials.

    Returns (helpers, [functions], blended surface or None).
    """
    helpers = HelperSet()
    emitter = SdfEmitter(scene, helpers, corrections)
    functions = [emitter.function("sceneSDF", with_ids=False)]
    if with_material:
        functions.append(emitter.function("sceneMaterial", with_ids=True))
    blended = None
    if with_material and surface_type is not None and _has_blend(scene):
        blended = emitter.surface_function("sceneBlendedSurface", surface_type)
        if not emitter.mixes:
            blended = None
    return helpers, functions, blended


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
    helpers, functions = emit_scene_functions(scene, corrections=plan.corrections)
    banner = render("sdf.glsl.j2", version=__version__, filename=comment_safe(output_name(scene.source.filename)), dim=scene.dim,
                    exactness=sdf_banner(plan), uses_time=scene.uses_time)
    uniforms = uniform_chunks(scene.params, scene.params_vary)
    return assemble([Chunk(banner, None), *uniforms] + scene_chunks(helpers, functions))
