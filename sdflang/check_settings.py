"""Checking the settings statements (``material``, ``light``, ``camera``, ``marcher``).

Each constructor's options are declared once in :data:`CONSTRUCTORS` (name, kind,
default, allowed symbols); this module binds a statement's arguments to them, checks
every value and builds the :mod:`sdflang.settings` IR. Numeric values go through the
scene checker's expressions (lets, constants and arithmetic work) and must fold to
constants. Bare names such as ``hard``, ``spherical`` or ``iChannel0`` are symbols,
validated per option with a did-you-mean.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional

from . import check as _check
from . import syntax as sx
from .diagnostics import did_you_mean
from .expr import Const, Vec
from .scene import Material, SceneNode, ShapeNode
from .settings import (DEFAULT_LIGHT, DIRECTIONAL, HIT_TESTS, NORMAL_SCHEMES, POINT, PROJECTIONS, SHADOWS, Blend, Camera, Light, Marcher,
                       MaterialSpec, Settings, Texture, palette_material)
from .source import Span

NUMBER = "number"
COUNT = "count"  # an integer >= 1
VEC3 = "vec3"
COLOR = "color"  # a vec3 with components >= 0
SYMBOL = "symbol"
CHANNEL = "channel"  # iChannel0..3
BLEND = "blend"  # (iChannelA, iChannelB, power)
FACTOR = "factor"  # a symbol or a number

CHANNELS = tuple(f"iChannel{i}" for i in range(4))
MAX_STEPS = 100000


@dataclass(frozen=True)
class Option:
    name: str
    kind: str
    doc: str
    symbols: tuple[str, ...] = ()
    minimum: Optional[float] = None  # values must be >= minimum (or > when exclusive)
    exclusive: bool = False
    maximum: Optional[float] = None


@dataclass(frozen=True)
class Constructor:
    name: str
    options: tuple[Option, ...]
    required: tuple[str, ...] = ()

    @property
    def signature(self) -> str:
        return f"{self.name}({', '.join(o.name for o in self.options)})"


_SHADOW = (Option("shadow", SYMBOL, "shadows cast by this light", SHADOWS),
           Option("softness", NUMBER, "penumbra hardness k of a soft shadow (larger is harder)", minimum=0, exclusive=True),
           Option("specular", SYMBOL, "whether this light adds a specular term to the materials that have one",
                  ("on", "off")))
_LIGHT_COMMON = (Option("color", COLOR, "the light's colour"),
                 Option("intensity", NUMBER, "the light's intensity", minimum=0))

CONSTRUCTORS = {
    "material": Constructor("material", (
        Option("color", COLOR, "the base colour (r, g, b)"),
        Option("ambient", NUMBER, "ambient intensity", minimum=0),
        Option("diffuse", NUMBER, "diffuse coefficient", minimum=0),
        Option("specular", NUMBER, "specular coefficient", minimum=0),
        Option("shininess", NUMBER, "the thesis's k of h_k(x) = x^(2^k)", minimum=0, maximum=10),
        Option("exponent", NUMBER, "the plain specular exponent n of x^n", minimum=0, exclusive=True, maximum=1024),
        Option("texture", CHANNEL, "the texture's channel", CHANNELS),
        Option("projection", SYMBOL, "how the texture is laid on the surface", PROJECTIONS),
        Option("scale", NUMBER, "texture repetitions per unit", minimum=0, exclusive=True),
        Option("blend", BLEND, "(second texture, mask texture, n): mix through the mask shaped by x^n"),
        Option("mask_scale", NUMBER, "the blend's mask is read at uv * mask_scale", minimum=0, exclusive=True),
        Option("mask_gain", NUMBER, "the blend's mask value is min(red * mask_gain, 1) before x^n",
               minimum=0, exclusive=True),
    )),
    POINT: Constructor(POINT, (
        Option("position", VEC3, "where the light is"),
        *_LIGHT_COMMON,
        Option("attenuation", VEC3, "(kc, kl, kq) of 1/(kc + kl d + kq d^2)", minimum=0),
        *_SHADOW,
    ), required=("position",)),
    DIRECTIONAL: Constructor(DIRECTIONAL, (
        Option("direction", VEC3, "the direction towards the light"),
        *_LIGHT_COMMON,
        *_SHADOW,
    ), required=("direction",)),
    "camera": Constructor("camera", (
        Option("eye", VEC3, "where the eye is"),
        Option("target", VEC3, "the point the eye looks at"),
        Option("fov", NUMBER, "field of view across the shorter side, in degrees", minimum=0, exclusive=True, maximum=179),
        Option("orbit", SYMBOL, "what turns the camera around the target", ("none", "mouse")),
    )),
    "marcher": Constructor("marcher", (
        Option("steps", COUNT, "the step limit"),
        Option("epsilon", NUMBER, "hit tolerance at distance 1 (it grows with distance)", minimum=0, exclusive=True),
        Option("far", NUMBER, "the far plane", minimum=0, exclusive=True),
        Option("step_factor", FACTOR, "k of t += k*d: auto, global or a number in (0, 1]", ("auto", "global"),
               minimum=0, exclusive=True, maximum=1),
        Option("background", COLOR, "the colour of rays that hit nothing"),
        Option("hit", SYMBOL, "the hit test: absolute |d| < epsilon, or signed d < epsilon (stops inside the solid)",
               HIT_TESTS),
        Option("normals", SYMBOL, "the normals' gradient scheme: tetrahedron (4 evaluations), central differences "
               "(6) or forward differences (4, the thesis's)", NORMAL_SCHEMES),
    )),
}

LIGHT_KINDS = (POINT, DIRECTIONAL)


def _syntax_children(node) -> list:
    if isinstance(node, sx.Call):
        return [a.value for a in node.arguments]
    if isinstance(node, sx.Binary):
        return [node.left, node.right]
    if isinstance(node, sx.Unary):
        return [node.operand]
    if isinstance(node, sx.VectorLiteral):
        return list(node.items)
    if isinstance(node, sx.TagId):
        return [node.shape, node.material_id]
    if isinstance(node, sx.TagMaterial):
        return [node.shape]
    return []


def literal_tag_ids(module: sx.Module) -> set[int]:
    """The ids of every ``@ id N`` with a literal N in the file (named materials avoid them)."""
    ids: set[int] = set()
    stack = [s.value if isinstance(s, sx.Let) else s.expression for s in module.statements
             if isinstance(s, (sx.Let, sx.SceneStatement))]
    while stack:
        node = stack.pop()
        if isinstance(node, sx.TagId) and isinstance(node.material_id, sx.Number):
            if node.material_id.value.is_integer() and node.material_id.value >= 0:
                ids.add(int(node.material_id.value))
        stack.extend(_syntax_children(node))
    return ids


def scene_material_ids(root: SceneNode) -> set[int]:
    """The material ids the scene's surfaces can have (untagged parts are id 0)."""
    ids: set[int] = set()
    stack = [root]
    while stack:
        node = stack.pop()
        if isinstance(node, Material):
            ids.add(node.material_id)
        elif isinstance(node, ShapeNode):
            if not node.children:
                ids.add(0)
            stack.extend(node.children)
    return ids


class SettingsChecker:
    """Checks the settings statements of one file for a :class:`sdflang.check.Checker`."""

    def __init__(self, checker):
        self.checker = checker
        self.sink = checker.sink
        self.materials: dict[int, MaterialSpec] = {}
        self.material_names: dict[str, tuple[int, Span]] = {}
        self.lights: list[Light] = []
        self.camera: Optional[Camera] = None
        self.marcher: Optional[Marcher] = None
        self.first_span: dict[str, Span] = {}

    # --- materials' ids, before anything is checked -------------------------------------

    def declare_materials(self, module: sx.Module) -> dict[str, int]:
        """Give every named material an id: the smallest not taken by a numbered one or an ``@ id N``."""
        statements = [s for s in module.statements if isinstance(s, sx.MaterialStatement)]
        taken = literal_tag_ids(module)
        taken |= {int(s.label.value) for s in statements if isinstance(s.label, sx.Number) and s.label.value.is_integer()}
        names: dict[str, int] = {}
        next_id = 0
        for statement in statements:
            if isinstance(statement.label, sx.Name) and statement.label.name not in names:
                while next_id in taken:
                    next_id += 1
                names[statement.label.name] = next_id
                taken.add(next_id)
        return names

    # --- statements -------------------------------------------------------------------

    def statement(self, statement) -> None:
        if isinstance(statement, sx.MaterialStatement):
            self._material(statement)
        elif isinstance(statement, sx.LightStatement):
            self._light(statement)
        else:
            self._setting(statement)

    def _call(self, value, expected: tuple[str, ...], what: str) -> Optional[sx.Call]:
        if isinstance(value, sx.Call) and value.callee in expected:
            return value
        shown = " or ".join(f"{name}(...)" for name in expected)
        if isinstance(value, sx.Call):
            self.sink.error(f"unknown {what} '{value.callee}' (a {what} is {shown})"
                            + did_you_mean(value.callee, expected), value.callee_span)
        else:
            self.sink.error(f"a {what} is {shown}", value.span)
        return None

    def _material(self, statement: sx.MaterialStatement) -> None:
        label = statement.label
        if isinstance(label, sx.Number):
            material_id = self.checker._material_id(Const(label.value), label.span)
            name = None
            key = f"material {label.text}"
        else:
            name = label.name
            material_id = self.checker.materials.get(name)
            key = f"material '{name}'"
            if name in self.material_names:
                first = self.material_names[name][1]
                self.sink.error(f"{key} is already defined (at line {first.line})", label.span)
                return
        call = self._call(statement.value, ("material",), "material")
        if material_id is None or call is None:
            return
        if material_id in self.materials:
            first = self.materials[material_id].span
            self.sink.error(f"material id {material_id} is already defined (at line {first.line})", label.span)
            return
        values = self._bind(CONSTRUCTORS["material"], call.arguments, call.span)
        if values is None:
            return
        if "shininess" in values and "exponent" in values:
            self.sink.error("give either shininess (k of x^(2^k)) or exponent (n of x^n), not both",
                            values["exponent"][1])
            return
        texture = None
        if "texture" in values:
            blend = None
            if "blend" in values:
                channel, mask, power = values["blend"][0]
                blend = Blend(channel, mask, power, values.get("mask_scale", (1.0,))[0],
                              values.get("mask_gain", (1.0,))[0])
            else:
                for option in ("mask_scale", "mask_gain"):
                    if option in values:
                        self.sink.error(f"'{option}' shapes a blend's mask; add blend: (iChannel1, iChannel2, 8)",
                                        values[option][1])
                        return
            texture = Texture(values["texture"][0], values.get("projection", ("spherical",))[0],
                              values.get("scale", (1.0,))[0], blend)
        else:
            for option in ("projection", "scale", "blend", "mask_scale", "mask_gain"):
                if option in values:
                    self.sink.error(f"'{option}' needs a texture, e.g. texture: iChannel0", values[option][1])
                    return
        base = palette_material(material_id)
        exponent = base.exponent
        if "shininess" in values:
            exponent = 2.0 ** values["shininess"][0]
        elif "exponent" in values:
            exponent = values["exponent"][0]
        color = values["color"][0] if "color" in values else ((1.0, 1.0, 1.0) if texture else base.color)
        spec = MaterialSpec(
            material_id, name, color,
            ambient=values.get("ambient", (base.ambient,))[0],
            diffuse=values.get("diffuse", (base.diffuse,))[0],
            specular=values.get("specular", (base.specular,))[0],
            exponent=exponent, texture=texture, span=statement.span,
        )
        self.materials[material_id] = spec
        if name is not None:
            self.material_names[name] = (material_id, label.span)

    def _light(self, statement: sx.LightStatement) -> None:
        call = self._call(statement.value, LIGHT_KINDS, "light")
        if call is None:
            return
        values = self._bind(CONSTRUCTORS[call.callee], call.arguments, call.span)
        if values is None:
            return
        shadow = values.get("shadow", ("none",))[0]
        if "softness" in values and shadow != "soft":
            self.sink.error("'softness' shapes a soft shadow; add shadow: soft", values["softness"][1])
            return
        common = dict(
            color=values.get("color", ((1.0, 1.0, 1.0),))[0],
            intensity=values.get("intensity", (1.0,))[0],
            shadow=shadow,
            softness=values.get("softness", (DEFAULT_LIGHT.softness,))[0],
            specular=values.get("specular", ("on",))[0] == "on",
            span=statement.span,
        )
        if call.callee == POINT:
            attenuation = values.get("attenuation", ((1.0, 0.0, 0.0), None))
            if sum(attenuation[0]) <= 0:
                self.sink.error("attenuation (kc, kl, kq) needs some factor > 0", attenuation[1])
                return
            if attenuation[0][0] <= 0:
                self.sink.warning("with kc = 0 the light is infinitely bright at its position", attenuation[1])
            self.lights.append(Light(POINT, values["position"][0], attenuation=attenuation[0], **common))
        else:
            direction, span = values["direction"]
            length = math.sqrt(sum(c * c for c in direction))
            if length == 0:
                self.sink.error("a directional light needs a nonzero direction (towards the light)", span)
                return
            unit = tuple(c / length for c in direction)
            self.lights.append(Light(DIRECTIONAL, unit, **common))

    def _setting(self, statement: sx.SettingStatement) -> None:
        keyword = statement.keyword
        if keyword in self.first_span:
            first = self.first_span[keyword]
            self.sink.error(f"{keyword}(...) is already set (at line {first.line}); state it once", statement.keyword_span)
            return
        self.first_span[keyword] = statement.span
        values = self._bind(CONSTRUCTORS[keyword], statement.arguments, statement.span)
        if values is None:
            return
        get = lambda name, default: values[name][0] if name in values else default  # noqa: E731
        if keyword == "camera":
            default = Camera()
            camera = Camera(get("eye", default.eye), get("target", default.target), get("fov", default.fov),
                            get("orbit", "none") == "mouse", statement.span)
            if camera.eye == camera.target:
                where = values.get("target", values.get("eye", (None, statement.span)))[1]
                self.sink.error("the camera's eye and target are the same point", where)
                return
            self.camera = camera
        else:
            default = Marcher()
            self.marcher = Marcher(get("steps", default.steps), get("epsilon", default.epsilon), get("far", default.far),
                                   get("step_factor", default.step_factor), get("background", default.background),
                                   get("hit", default.hit), get("normals", default.normals), statement.span)

    # --- the result ---------------------------------------------------------------------

    def result(self, root: Optional[SceneNode]) -> Settings:
        if root is not None:
            used = scene_material_ids(root)
            for material in self.materials.values():
                if material.material_id not in used:
                    label = f"'{material.name}'" if material.name else str(material.material_id)
                    self.sink.warning(f"material {label} is not used by the scene", material.span)
            if root.dim == 2:
                stated = [m.span for m in self.materials.values()] + [l.span for l in self.lights]
                stated += [s.span for s in (self.camera, self.marcher) if s is not None]
                if stated:
                    first = min(stated, key=lambda s: (s.line, s.column))
                    self.sink.warning("a 2D scene is drawn as its distance field; lights, materials, camera and "
                                      "marcher settings have no effect", first)
        return Settings(
            materials=tuple(sorted(self.materials.values(), key=lambda m: m.material_id)),
            lights=tuple(self.lights) or (DEFAULT_LIGHT,),
            camera=self.camera or Camera(),
            marcher=self.marcher or Marcher(),
        )

    # --- binding and values ---------------------------------------------------------------

    def _bind(self, constructor: Constructor, arguments, span: Span) -> Optional[dict]:
        """Option name -> (value, span) for the given arguments; None after an error."""
        options = {o.name: o for o in constructor.options}
        bound: dict[str, tuple] = {}
        ok = True
        for index, argument in enumerate(arguments):
            if argument.name is None:
                if index >= len(constructor.options) or any(a.name for a in arguments[:index]):
                    self.sink.error(f"{constructor.name}() takes its options by name, e.g. "
                                    f"{constructor.options[0].name}: ...; it takes {constructor.signature}", argument.span)
                    ok = False
                    continue
                option = constructor.options[index]
            else:
                option = options.get(argument.name)
                if option is None:
                    self.sink.error(f"{constructor.name}() has no option '{argument.name}'"
                                    + did_you_mean(argument.name, options) + f" (it takes {constructor.signature})",
                                    argument.span)
                    ok = False
                    continue
            if option.name in bound:
                self.sink.error(f"option '{option.name}' is given twice", argument.span)
                ok = False
                continue
            value = self._value(constructor, option, argument.value)
            if value is None:
                ok = False
                continue
            bound[option.name] = (value, argument.value.span)
        for name in constructor.required:
            if name not in bound and ok:
                option = options[name]
                self.sink.error(f"{constructor.name}() is missing option '{name}' ({option.doc}); "
                                f"e.g. {constructor.name}({name}: (1, 1, 1))", span)
                ok = False
        return bound if ok else None

    def _symbol(self, what: str, node, symbols: tuple[str, ...]) -> Optional[str]:
        shown = ", ".join(symbols)
        if not isinstance(node, sx.Name):
            self.sink.error(f"{what} must be one of {shown}", node.span)
            return None
        if node.name not in symbols:
            self.sink.error(f"{what} must be one of {shown}, not '{node.name}'" + did_you_mean(node.name, symbols),
                            node.span)
            return None
        return node.name

    def _value(self, constructor: Constructor, option: Option, node):
        what = f"option '{option.name}' of {constructor.name}()"
        kind = option.kind
        if kind == SYMBOL:
            return self._symbol(what, node, option.symbols)
        if kind == CHANNEL:
            symbol = self._symbol(what, node, option.symbols)
            return None if symbol is None else CHANNELS.index(symbol)
        if kind == FACTOR and isinstance(node, sx.Name) and (node.name in option.symbols or node.name not in self.checker.bindings):
            return self._symbol(what, node, option.symbols)
        if kind == BLEND:
            if not isinstance(node, sx.VectorLiteral) or len(node.items) != 3:
                self.sink.error(f"{what} is (second texture, mask texture, n), e.g. (iChannel1, iChannel2, 8)", node.span)
                return None
            first = self._symbol(f"the second texture of {what}", node.items[0], CHANNELS)
            mask = self._symbol(f"the mask of {what}", node.items[1], CHANNELS)
            power = self._number(Option("n", NUMBER, "", minimum=0, exclusive=True), f"the n of {what}", node.items[2])
            if first is None or mask is None or power is None:
                return None
            return CHANNELS.index(first), CHANNELS.index(mask), power
        if kind in (NUMBER, FACTOR, COUNT):
            value = self._number(option, what, node)
            if value is not None and kind == COUNT:
                if not value.is_integer() or not 1 <= value <= MAX_STEPS:
                    self.sink.error(f"{what} must be a whole number from 1 to {MAX_STEPS}, got {value:g}", node.span)
                    return None
                return int(value)
            return value
        return self._vector(option, what, node)

    def _constant(self, what: str, node):
        value = self.checker.expression(node, 0)
        if value is _check.INVALID:
            return value
        if isinstance(value, Vec) or _check._is_number(value):
            items = value.items if isinstance(value, Vec) else (value,)
            if not all(isinstance(i, Const) for i in items):
                self.sink.error(f"{what} must be a constant: settings cannot depend on time", node.span)
                return _check.INVALID
        return value

    def _number(self, option: Option, what: str, node) -> Optional[float]:
        value = self._constant(what, node)
        if value is _check.INVALID:
            return None
        if not isinstance(value, Const):
            self.sink.error(f"{what} must be a number, not a {_check.type_name(value)}", node.span)
            return None
        if not self._in_range(option, what, value.value, node.span):
            return None
        return value.value

    def _vector(self, option: Option, what: str, node) -> Optional[tuple]:
        value = self._constant(what, node)
        if value is _check.INVALID:
            return None
        if not isinstance(value, Vec) or value.dim != 3:
            example = "(r, g, b)" if option.kind == COLOR else "(x, y, z)"
            self.sink.error(f"{what} must be a vec3 {example}, not a {_check.type_name(value)}", node.span)
            return None
        components = value.values()
        checked = replace(option, minimum=0.0) if option.kind == COLOR else option
        bad = [c for c in components if not self._in_range(checked, what, c, node.span, quiet=True)]
        if bad:
            self._in_range(checked, what, bad[0], node.span, shown=components)
            return None
        return tuple(float(c) for c in components)

    def _in_range(self, option: Option, what: str, value: float, span: Span, shown=None, quiet=False) -> bool:
        text = f"({', '.join(f'{c:g}' for c in shown)})" if shown is not None else f"{value:g}"
        problem = None
        if option.minimum is not None:
            if option.exclusive and value <= option.minimum:
                problem = f"> {option.minimum:g}"
            elif not option.exclusive and value < option.minimum:
                problem = f">= {option.minimum:g}"
        if problem is None and option.maximum is not None and value > option.maximum:
            problem = f"<= {option.maximum:g}"
        if problem is not None and not quiet:
            component = " (every component)" if shown is not None else ""
            self.sink.error(f"{what} must be {problem}{component}, got {text}", span)
        return problem is None
