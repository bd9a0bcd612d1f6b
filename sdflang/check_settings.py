"""Checking the settings statements (``material``, ``light``, ``camera``, ``marcher``, ``look``).

Each constructor's options are declared once in :mod:`sdflang.options` (name, kind,
range, default, derived constants); this module binds a statement's arguments to
them, checks every value and the float32 constants the emitter derives from them,
and builds the :mod:`sdflang.settings` IR. Numeric values go through the
scene checker's expressions (lets, constants and arithmetic work) and must fold to
constants. Bare names such as ``hard``, ``spherical`` or ``iChannel0`` are symbols,
validated per option with a did-you-mean.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional

from . import syntax as sx
from .diagnostics import did_you_mean
from .hints import parameter_meant
from .expr import Const, Vec, evaluate, uses_time, uses_time_value
from .interval import evaluate as bounds_over_all_time
from .options import (BLEND, CHANNEL, CHANNELS, COLOR, CONSTRUCTORS, COUNT, FACTOR, FLOAT32_MAX, FLOAT32_MIN_NORMAL,
                      LIGHT_KINDS, NUMBER, SYMBOL, Constructor, Option, has_field, value_of)
from .scene import Material, SceneNode, ShapeNode
from .settings import (DEFAULT_LIGHT, DIRECTIONAL, MODERN_LIGHTS, POINT, Blend, Camera, Light, Look, Marcher,
                       MaterialSpec, Settings, Texture, palette_material)
from .source import Span
from .params import why_not_constant
from .values import INVALID, is_number, type_name


def _stated_or_default(constructor: Constructor, values: dict):
    """name -> the stated value of that option, or its declared default."""
    def stated(name: str):
        return values[name][0] if name in values else constructor.option(name).default
    return stated


def _shown(values) -> str:
    return "(" + ", ".join(f"{v:g}" for v in values) + ")"


def color_suggestion(components) -> tuple[tuple[float, ...], float]:
    """What a colour above 1 probably meant, and by what it was scaled: bytes 0..255 scaled to
    0..1 when every component is a whole number up to 255 and one is above 10 (``(255, 128, 0)``
    -> ``(1, 0.502, 0)``), else the colour scaled so that its brightest component is 1 (what a
    light's ``intensity`` can then make up)."""
    brightest = max(components)
    if all(float(c).is_integer() for c in components) and 10 < brightest <= 255:
        scale = 255.0
    else:
        scale = brightest
    return tuple(round(c / scale, 3) for c in components), scale


def _syntax_children(node) -> list:
    if isinstance(node, sx.Call):
        return [a.value for a in node.arguments]
    if isinstance(node, sx.MemberCall):
        return [node.target, *(a.value for a in node.arguments)]
    if isinstance(node, sx.Member):
        return [node.target]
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
    stack = [s.value if isinstance(s, sx.Let) else s.body if isinstance(s, sx.Def) else s.expression
             for s in module.statements if isinstance(s, (sx.Let, sx.Def, sx.SceneStatement))]
    while stack:
        node = stack.pop()
        if isinstance(node, sx.TagId) and isinstance(node.material_id, sx.Number):
            if node.material_id.value.is_integer() and node.material_id.value >= 0:
                ids.add(int(node.material_id.value))
        stack.extend(_syntax_children(node))
    return ids


def ids_besides_names(root: SceneNode) -> set[int]:
    """The ids that parts of the scene get otherwise than by a material's name: those of its
    ``@ id N`` tags, and 0 where a part has no tag at all."""
    ids: set[int] = set()
    stack = [(root, False)]
    while stack:
        node, tagged = stack.pop()
        if isinstance(node, Material):
            if node.name is None:
                ids.add(node.material_id)
            stack.append((node.shape, True))
        elif isinstance(node, ShapeNode):
            if not node.children and not tagged:
                ids.add(0)
            stack.extend((child, tagged) for child in node.children)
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


def _smallest_free_ids(names: list[str], taken: set[int]) -> dict[str, int]:
    """Each name (the first time it appears) -> the smallest id not in ``taken`` nor given before it."""
    ids: dict[str, int] = {}
    next_id = 0
    for name in names:
        if name not in ids:
            while next_id in taken:
                next_id += 1
            ids[name] = next_id
            next_id += 1
    return ids


# The look(...) options that only a 2D scene's view reads, those of the clean 2D view, and those
# that only the marched picture of a 3D scene reads.
LOOK_2D_OPTIONS = ("view", "fill", "outline", "outline_color")
LOOK_CLEAN_OPTIONS = ("fill", "outline", "outline_color", "background")
LOOK_3D_OPTIONS = ("aa", "aa_mode", "ao", "ao_radius", "fog", "sky", "horizon")


@dataclass(frozen=True)
class Moving:
    """A setting's value that depends on time: its expression (an Expr, or a Vec) and its value at time 0."""

    expression: object
    at_zero: object


MOVING_OPTIONS_TEXT = ("the camera's eye and target, a light's position, direction, color and intensity, "
                       "a material's color and look(fog:)")


def _motion(moving: dict) -> tuple:
    return tuple(sorted(moving.items(), key=lambda item: item[0]))


class SettingsChecker:
    """Checks the settings statements of one file for a :class:`sdflang.check.Checker`."""

    def __init__(self, checker):
        self.checker = checker
        self.sink = checker.sink
        self.materials: dict[int, MaterialSpec] = {}
        self.material_names: dict[str, tuple[int, Span]] = {}
        # name -> the id whose palette colour a named material without a colour takes (see declare_materials)
        self.palette_ids: dict[str, int] = {}
        self.lights: list[Light] = []
        self.camera: Optional[Camera] = None
        self.marcher: Optional[Marcher] = None
        self.look: Optional[Look] = None
        self.first_span: dict[str, Span] = {}
        self._moving: dict[str, object] = {}  # the last _bind's options that depend on time, by name
        self.look_stated: dict[str, Span] = {}  # the options look(...) states, at their spans

    # --- materials' ids, before anything is checked -------------------------------------

    def declare_materials(self, module: sx.Module, avoid: frozenset[int] = frozenset()) -> dict[str, int]:
        """Give every named material an id: the smallest not taken by a numbered one, a literal
        ``@ id N`` or ``avoid`` (the ids that a first check found parts of the scene to have
        otherwise, 0 of its untagged parts among them: see :func:`sdflang.check.check`). A named
        material's default colour is the palette's colour of the id it gets without ``avoid``,
        so that it does not change with what else the scene tags."""
        statements = [s for s in module.statements if isinstance(s, sx.MaterialStatement)]
        if not any(isinstance(s.label, sx.Name) for s in statements):
            return {}  # no named material: no id to choose, and no need to walk the file for taken ones
        taken = literal_tag_ids(module)
        taken |= {int(s.label.value) for s in statements if isinstance(s.label, sx.Number) and s.label.value.is_integer()}
        names = [s.label.name for s in statements if isinstance(s.label, sx.Name)]
        self.palette_ids = _smallest_free_ids(names, taken)
        return _smallest_free_ids(names, taken | avoid) if avoid else dict(self.palette_ids)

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
        if isinstance(value, sx.Broken):
            return None  # a syntax error, reported by the parser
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
            material_id = self.checker.material_id(Const(label.value), label.span)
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
        stated = _stated_or_default(CONSTRUCTORS["material"], values)
        texture = None
        if "texture" in values:
            blend = None
            if "blend" in values:
                channel, mask, power = values["blend"][0]
                blend = Blend(channel, mask, power, stated("mask_scale"), stated("mask_gain"))
            else:
                for option in ("mask_scale", "mask_gain"):
                    if option in values:
                        self.sink.error(f"'{option}' shapes a blend's mask; add blend: (iChannel1, iChannel2, 8)",
                                        values[option][1])
                        return
            texture = Texture(values["texture"][0], stated("projection"), stated("scale"), blend)
        else:
            for option in ("projection", "scale", "blend", "mask_scale", "mask_gain"):
                if option in values:
                    self.sink.error(f"'{option}' needs a texture, e.g. texture: iChannel0", values[option][1])
                    return
        fields, extra = self._ir_values(CONSTRUCTORS["material"], values, MaterialSpec,
                                        consumed=("shininess", "texture", "projection", "scale", "blend", "mask_scale",
                                                  "mask_gain"))
        base = palette_material(material_id if name is None else self.palette_ids[name])
        base = replace(base, material_id=material_id)
        if "shininess" in values:
            fields["exponent"] = 2.0 ** values["shininess"][0]
        fields.setdefault("color", (1.0, 1.0, 1.0) if texture else base.color)
        spec = replace(base, name=name, texture=texture, span=statement.span, extra=extra, motion=_motion(self._moving),
                       **fields)
        self.materials[material_id] = spec
        if name is not None:
            self.material_names[name] = (material_id, label.span)

    def _light(self, statement: sx.LightStatement) -> None:
        call = self._call(statement.value, LIGHT_KINDS, "light")
        if call is None:
            return
        constructor = CONSTRUCTORS[call.callee]
        values = self._bind(constructor, call.arguments, call.span)
        if values is None:
            return
        stated = _stated_or_default(constructor, values)
        if "softness" in values and stated("shadow") != "soft":
            self.sink.error("'softness' shapes a soft shadow; add shadow: soft", values["softness"][1])
            return
        fields, extra = self._ir_values(constructor, values, Light)
        if call.callee == POINT:
            attenuation = (stated("attenuation"), values["attenuation"][1] if "attenuation" in values else None)
            # A factor below float32's smallest normal may be 0 on the GPU.
            effective = [c if c >= FLOAT32_MIN_NORMAL else 0.0 for c in attenuation[0]]
            if sum(effective) <= 0:
                self.sink.error(f"attenuation (kc, kl, kq) needs some factor >= {FLOAT32_MIN_NORMAL:g} "
                                "(the smallest normal 32-bit float)", attenuation[1])
                return
            if effective[0] <= 0:
                self.sink.warning("with kc = 0 the light is infinitely bright at its position", attenuation[1])
        else:
            direction, span = values["direction"]
            length = math.sqrt(sum(c * c for c in direction))
            if length == 0:
                self.sink.error("a directional light needs a nonzero direction (towards the light)", span)
                return
            fields["vector"] = tuple(c / length for c in direction)
        self.lights.append(Light(call.callee, span=statement.span, extra=extra, motion=_motion(self._moving), **fields))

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
        if keyword == "camera":
            fields, extra = self._ir_values(CONSTRUCTORS["camera"], values, Camera)
            camera = Camera(span=statement.span, extra=extra, motion=_motion(self._moving), **fields)
            if camera.eye == camera.target:
                where = values.get("target", values.get("eye", (None, statement.span)))[1]
                self.sink.error("the camera's eye and target are the same point", where)
                return
            self.camera = camera
        elif keyword == "look":
            fields, extra = self._ir_values(CONSTRUCTORS["look"], values, Look)
            self.look = Look(span=statement.span, extra=extra, motion=_motion(self._moving), **fields)
            self.look_stated = {name: span for name, (_, span) in values.items()}
        else:
            fields, extra = self._ir_values(CONSTRUCTORS["marcher"], values, Marcher)
            stated = tuple((name, span) for name, (_, span) in values.items())  # what --quality leaves alone
            self.marcher = Marcher(span=statement.span, extra=extra, stated=stated, **fields)

    def _ir_values(self, constructor: Constructor, values: dict, ir_class, consumed=()) -> tuple[dict, tuple]:
        """The stated options as IR: keyword arguments for the fields of ``ir_class``, and the
        ``extra`` values of options it has no field for (except those the caller ``consumed``)."""
        fields, extra = {}, {}
        for option in constructor.options:
            if option.name in values and option.name not in consumed:
                value = option.ir_value(values[option.name][0])
                if has_field(ir_class, option):
                    fields[option.attribute] = value
                else:
                    extra[option.name] = value
        return fields, tuple(sorted(extra.items()))

    # --- the result ---------------------------------------------------------------------

    def result(self, root: Optional[SceneNode]) -> Settings:
        if root is not None:
            used = scene_material_ids(root) if self.materials else set()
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
            self._warn_idle_look_options(root.dim)
        look = self.look or Look()
        return Settings(
            materials=tuple(sorted(self.materials.values(), key=lambda m: m.material_id)),
            lights=tuple(self.lights) or ((DEFAULT_LIGHT,) if look.thesis else MODERN_LIGHTS),
            camera=self.camera or Camera(),
            marcher=self.marcher or Marcher(),
            look=look,
        )

    def _warn_idle_look_options(self, dim: int) -> None:
        """A warning for the look(...) options that draw nothing in a scene of this dimension:
        the 2D view's in a 3D scene, the marched picture's in a 2D one, and the clean 2D view's
        in the field view. (``style: thesis`` is left alone: the thesis's 2D figures state it.)"""
        if not self.look_stated:
            return
        if dim == 3:
            groups = [(LOOK_2D_OPTIONS, "in a 3D scene (view, fill, outline and outline_color draw 2D scenes)")]
        else:
            groups = [(LOOK_3D_OPTIONS, "in a 2D scene, which is drawn as its distance field, not marched")]
            if value_of(self.look, "view") != "clean":
                groups.append((LOOK_CLEAN_OPTIONS, "in the field view of a 2D scene (fill, outline, "
                                                   "outline_color and background are look(view: clean)'s)"))
        for options, where in groups:
            idle = [name for name in options if name in self.look_stated]
            if idle:
                names = idle[0] if len(idle) == 1 else ", ".join(idle[:-1]) + " and " + idle[-1]
                first = min((self.look_stated[name] for name in idle), key=lambda s: (s.line, s.column))
                self.sink.warning(f"look(...)'s option{'s' if len(idle) > 1 else ''} {names} "
                                  f"{'have' if len(idle) > 1 else 'has'} no effect {where}", first)

    # --- binding and values ---------------------------------------------------------------

    def _bind(self, constructor: Constructor, arguments, span: Span) -> Optional[dict]:
        """Option name -> (value, span) for the given arguments; None after an error."""
        options = {o.name: o for o in constructor.options}
        bound: dict[str, tuple] = {}
        self._moving = {}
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
                    meant = parameter_meant(argument.name, options)
                    hint = f"; did you mean '{meant}'?" if meant else ""
                    self.sink.error(f"{constructor.name}() has no option '{argument.name}'{hint} "
                                    f"(it takes {constructor.signature})", argument.span)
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
            if isinstance(value, Moving):
                self._moving[option.name] = value.expression
                value = value.at_zero
            bound[option.name] = (value, argument.value.span)
        for name in constructor.required:
            if name not in bound and ok:
                option = options[name]
                self.sink.error(f"{constructor.name}() is missing option '{name}' ({option.doc}); "
                                f"e.g. {constructor.name}({name}: (1, 1, 1))", span)
                ok = False
        if ok and not self._derived_fit(constructor, bound):
            return None
        return bound if ok else None

    def _derived_fit(self, constructor: Constructor, bound: dict) -> bool:
        """Whether every float32 constant derived from the statement's values is finite in float32;
        an error at the first stated option that declares one that is not."""
        values = {o.name: bound[o.name][0] if o.name in bound else o.default for o in constructor.options}
        reported = []
        for option in constructor.options:
            for derived in option.derived:
                if derived in reported or option.name not in bound:
                    continue
                reported.append(derived)
                try:
                    constants = derived.compute(values)
                except (ArithmeticError, ValueError):
                    constants = (math.inf,)
                shown = _shown(constants) if len(constants) > 1 else f"{constants[0]:g}" if constants else ""
                what = f"option '{option.name}' of {constructor.name}() makes the {derived.name} = {shown}"
                if any(not math.isfinite(c) or abs(c) > FLOAT32_MAX for c in constants):
                    self.sink.error(f"{what}, beyond a 32-bit float (largest about 3.4e38)", bound[option.name][1])
                    return False
                if derived.positive and any(c < FLOAT32_MIN_NORMAL for c in constants):
                    self.sink.error(f"{what}, below the smallest normal 32-bit float ({FLOAT32_MIN_NORMAL:g}; "
                                    "a GPU may make it 0)", bound[option.name][1])
                    return False
        return True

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
                problem = option.out_of_range(value)
                if problem:
                    self.sink.error(f"{what} must be {problem}, got {value:g}", node.span)
                    return None
                return int(value)
            return value
        return self._vector(constructor, option, what, node)

    def _constant(self, what: str, node, option: Optional[Option] = None):
        """The folded value; a value that depends on time only for an option that may (``moving``)."""
        value = self.checker.expression(node, 0)
        if value is INVALID:
            return value
        if isinstance(value, Vec) or is_number(value):
            items = value.items if isinstance(value, Vec) else (value,)
            if not all(isinstance(i, Const) for i in items):
                if option is not None and option.moving and all(isinstance(i, Const) or uses_time(i) for i in items):
                    return value
                because = why_not_constant(value, "this setting cannot depend on time (those that can: "
                                                  f"{MOVING_OPTIONS_TEXT})")
                self.sink.error(f"{what} must be a constant: {because}", node.span)
                return INVALID
        return value

    def _moving_in_range(self, option: Option, what: str, items, span: Span) -> bool:
        """Whether every component stays in the option's range at every time (interval arithmetic over
        all time); an error naming the range it leaves otherwise."""
        for item in items:
            if isinstance(item, Const):
                if not self._in_range(option, what, item.value, span):
                    return False
                continue
            bound = bounds_over_all_time(item)
            for end in (float(bound.lo), float(bound.hi)):
                # Interval arithmetic rounds outwards: 0.5 + 0.5 * sin(time) comes out at -4e-16.
                for limit in (option.minimum, option.maximum):
                    if limit is not None and abs(end - limit) <= 1e-9 * max(1.0, abs(limit)):
                        end = limit
                problem = option.out_of_range(end)
                if problem:
                    self.sink.error(f"{what} must be {problem} at every time; over all time it ranges over "
                                    f"[{float(bound.lo):g}, {float(bound.hi):g}]", span)
                    return False
        return True

    def _number(self, option: Option, what: str, node):
        value = self._constant(what, node, option)
        if value is INVALID:
            return None
        if is_number(value) and not isinstance(value, Const) and uses_time(value):
            if not self._moving_in_range(option, what, (value,), node.span):
                return None
            return Moving(value, float(evaluate(value, 0.0)))
        if not isinstance(value, Const):
            self.sink.error(f"{what} must be a number, not a {type_name(value)}", node.span)
            return None
        if not self._in_range(option, what, value.value, node.span):
            return None
        return value.value

    def _bright_color(self, constructor: Constructor, what: str, components, span: Span) -> None:
        suggestion, scale = color_suggestion(components)
        meant = _shown(suggestion)
        if scale != 255.0 and "intensity" in {o.name for o in constructor.options}:
            meant += f" with intensity: {scale:g}"
        self.sink.warning(f"{what}: colour components run from 0 to 1, so {_shown(components)} is brighter "
                          f"than white; did you mean {meant}?", span)

    def _vector(self, constructor: Constructor, option: Option, what: str, node):
        value = self._constant(what, node, option)
        if value is INVALID:
            return None
        if not isinstance(value, Vec) or value.dim != 3:
            example = "(r, g, b)" if option.kind == COLOR else "(x, y, z)"
            self.sink.error(f"{what} must be a vec3 {example}, not a {type_name(value)}", node.span)
            return None
        if uses_time_value(value):
            if not self._moving_in_range(option, what, value.items, node.span):
                return None
            return Moving(value, tuple(float(c) for c in value.evaluate(0.0)))
        components = value.values()
        bad = [c for c in components if not self._in_range(option, what, c, node.span, quiet=True)]
        if bad:
            self._in_range(option, what, bad[0], node.span, shown=components)
            return None
        if option.kind == COLOR and max(components) > 1:
            self._bright_color(constructor, what, components, node.span)
        return tuple(float(c) for c in components)

    def _in_range(self, option: Option, what: str, value: float, span: Span, shown=None, quiet=False) -> bool:
        text = f"({', '.join(f'{c:g}' for c in shown)})" if shown is not None else f"{value:g}"
        problem = option.out_of_range(value)
        if problem and not quiet:
            component = " (every component)" if shown is not None else ""
            self.sink.error(f"{what} must be {problem}{component}, got {text}", span)
        return not problem
