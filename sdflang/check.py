"""Checking: syntax tree -> typed scene IR (:mod:`sdflang.scene`).

The checker resolves names (let bindings, constants, the catalogue, math functions),
types every expression (number, vec2, vec3, shape2, shape3), folds constants, binds
call arguments to a catalogue variant, validates argument values, and inlines let
bindings. It reports every independent error of a file in one run: an expression
with an error checks to :data:`INVALID`, which silences errors that would only
follow from it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Optional

from . import catalogue as cat
from . import check_settings
from . import params as scene_params
from . import functions as fn
from . import polygon
from . import syntax as sx
from . import vectors
from .catalogue import Entry, Param
from .diagnostics import ERROR, CompileError, Diagnostic, DiagnosticSink, did_you_mean
from .expr import FUNCTIONS, Const, Coord, Expr, FoldError, Op, RangeParam, Time, Vec, apply
from .hints import OTHER_DIMENSION, TYPE_SYNONYMS, function_hint, name_hint, parameter_meant, swapped_arguments
from .imports import Exports, Imports
from .options import LIGHT_KINDS
from .parse import SyntaxErrors, parse_source
from .scene import Material, Scene, SceneNode, ShapeNode
from .source import SourceFile, Span
from .values import INVALID, Value, is_number as _is_number, type_name
from .vectors import VECTOR_FUNCTIONS

# Levels of calls and operators in one expression. Parentheses that only group are not
# counted: they leave no node in the syntax tree, so they cost no stage any recursion.
MAX_NESTING = 200
NESTING_COUNTS = "calls and operators; parentheses that only group are not counted"
# Limits on the scene after let bindings are expanded (a let used twice is copied twice):
# deeper or larger scenes would exhaust the stack or the memory of the later stages.
MAX_EXPANDED_DEPTH = 400
MAX_EXPANDED_SIZE = 100_000
FLOAT32_MAX = 3.4028234663852886e38
MAX_MATERIAL_ID = 1 << 24  # ids travel as GLSL floats; larger integers are not exact

CONSTANTS = {"pi": Const(math.pi), "tau": Const(2 * math.pi), "time": Time()}
COORDINATES = ("x", "y", "z")
KEYWORDS = ("let", "param", "def", "import", "as", "id", "material", "light", "camera", "marcher", "look")
# GLSL habits: the minimum of two distances is their union, the maximum their intersection.
SHAPE_COMBINATIONS = {"min": "union(a, b)", "max": "intersect(a, b)"}
# Values without parts: depth 1, size 1, and whether they are time (see Checker._measure).
_LEAF_MEASURES = {Const: (1, 1, False, None), Time: (1, 1, True, None), Coord: (1, 1, False, None),
                  RangeParam: (1, 1, False, None)}


_SHAPE_CLASSES = (ShapeNode, Material)
_NUMBER_CLASSES = (Const, Time, Coord, Op, RangeParam)  # what values.is_number accepts
# Parameter kinds -> the dimension they take (a single shape; a vector, maps included).
_SHAPE_KINDS = {cat.SHAPE2: 2, cat.SHAPE3: 3}
_VECTOR_KINDS = {cat.VEC2: 2, cat.VEC3: 3, cat.SIZE2: 2, cat.SIZE3: 3, cat.MAP2: 2, cat.MAP3: 3}


def _is_shape(value) -> bool:
    return isinstance(value, _SHAPE_CLASSES)


def _has_type(kind: str, value) -> bool:
    """Whether a value has the type a parameter of this kind takes (its value aside: a
    negative radius has the type of a radius)."""
    if kind in _SHAPE_KINDS:
        return _is_shape(value) and value.dim == _SHAPE_KINDS[kind]
    if kind == cat.NUMBER:
        return _is_number(value)
    if kind in (cat.SIZE2, cat.SIZE3) and _is_number(value):
        return True
    if kind in _VECTOR_KINDS:
        return isinstance(value, Vec) and value.dim == _VECTOR_KINDS[kind]
    return False


def _shape_label(node: SceneNode) -> str:
    name = node.entry.name if isinstance(node, ShapeNode) else "tagged shape"
    return f"{name} at {node.span.line}:{node.span.column}"


def _is_function_name(name: str) -> bool:
    """Whether a built-in function has the name (the catalogue's, the math and vector functions)."""
    return name in cat.CATALOGUE or name in FUNCTIONS or name in VECTOR_FUNCTIONS


@dataclass
class _Binding:
    value: Value
    span: Span
    used: bool = False
    order: int = 0  # its place among the file's bindings: a def's body sees those bound before it
    imported: bool = False  # bound by an import: neither exported again nor warned about when unused


@dataclass(frozen=True)
class _CallSite:
    """A call of a def being checked: what the diagnostics inside its body note."""

    function: fn.Function
    shown: str  # the name as the call writes it: ball, or s.ball
    span: Span
    source: SourceFile  # the file of the call


@dataclass
class _Frame:
    """The parameters of the def whose body a checker is checking."""

    function: fn.Function
    parameters: dict


class _Session:
    """What the checkers of one compile share: the one list of diagnostics, the imports, the
    calls of defs being checked (innermost last), and the span that the shapes built in an
    imported file get (the call or import in the scene's file that led there)."""

    def __init__(self, root: SourceFile, sink: DiagnosticSink, param_mode: scene_params.ParamMode):
        self.sink = sink
        self.root = root
        self.param_mode = param_mode
        self.params: list[scene_params.ParamDeclaration] = []
        self.calls: list[_CallSite] = []
        self.span_override: Optional[Span] = None
        self.reported: set = set()
        self.imports = Imports(root, self._check_library)

    def _check_library(self, source: SourceFile, imports: Imports) -> Exports:
        try:
            module = parse_source(source)
        except SyntaxErrors as failure:
            for diagnostic in failure.diagnostics:
                self.sink.add(Diagnostic(diagnostic.severity, diagnostic.message, diagnostic.span, source))
            if failure.recovered is None:
                return Exports(source)
            module = failure.recovered
        except CompileError as error:  # a NUL byte
            for diagnostic in error.diagnostics:
                self.sink.add(Diagnostic(diagnostic.severity, diagnostic.message, diagnostic.span, source))
            return Exports(source)
        return Checker(module, params=self.param_mode, session=self, library=True).check_library()

    def call_note(self, source: Optional[SourceFile]) -> str:
        """' (in the call of ball at 3:5)' for a diagnostic in ``source`` (None: the scene's
        file) inside the bodies of the calls being checked, innermost first."""
        if not self.calls:
            return ""
        here = source or self.root
        parts = []
        for index, call in enumerate(reversed(self.calls)):
            where = f"{call.span.line}:{call.span.column}"
            if call.source is not here:
                where = f"{call.source.filename}:{where}"
            parts.append(f"{'in' if index == 0 else 'from'} the call of {call.shown} at {where}")
        return " (" + ", ".join(parts) + ")"


class _ScopedSink(DiagnosticSink):
    """A checker's sink: its diagnostics go to the compile's one list, located in the checker's
    file (``source``, None for the scene's own) and noting the calls of defs they arose in. An
    error in a body reported for one call is not reported again for the next."""

    def __init__(self, session: _Session, source: Optional[SourceFile]):
        self.session = session
        self.source = source
        self.items = session.sink.items

    def add(self, diagnostic: Diagnostic) -> None:
        session = self.session
        note = session.call_note(self.source)
        if note:
            key = (diagnostic.severity, diagnostic.message, diagnostic.span, self.source)
            if key in session.reported:
                return
            session.reported.add(key)
        self.items.append(Diagnostic(diagnostic.severity, diagnostic.message + note, diagnostic.span,
                                     self.source or diagnostic.source))


@dataclass
class _Bound:
    """A call's arguments matched to one variant's parameters."""

    entry: Entry
    values: dict  # param name -> value (list of shapes for variadic parameters)
    spans: dict  # param name -> span of the argument (or of the call for defaults)


class Checker:
    """Checks one file. The scene's file is checked by :meth:`check`; an imported file
    (``library``) by :meth:`check_library`, for its exports, sharing the ``session``."""

    def __init__(self, module: sx.Module, sink: Optional[DiagnosticSink] = None,
                 params: scene_params.ParamMode = scene_params.CONSTANT,
                 session: Optional[_Session] = None, library: bool = False,
                 avoid_ids: frozenset[int] = frozenset()):
        self.module = module
        self.session = session or _Session(module.source, sink or DiagnosticSink(), params)
        self.library = library
        self.sink = _ScopedSink(self.session, module.source if library else None)
        # The params of every file of the compile, in one list: their uniforms are numbered in it.
        self.param_mode = self.session.param_mode
        self.params: list[scene_params.ParamDeclaration] = self.session.params
        self.bindings: dict[str, _Binding] = {}
        self.coordinates: dict[str, Coord] = {}
        # Named materials (``shape @ NAME``): the material statements' names and their ids.
        self.settings = check_settings.SettingsChecker(self)
        self.materials: dict[str, int] = {} if library else self.settings.declare_materials(module, avoid_ids)
        self.later_lets = {}
        # Names a let, param or def could not bind (its error is reported): their uses are quiet.
        self.refused: set[str] = set()
        self.used_before_binding: set[str] = set()  # no "never used" warning for these
        # id(value) -> (depth, size, uses time, value) of every checked value; see _measure.
        self._measures: dict[int, tuple[int, int, bool, object]] = {}
        # Functions: those bound so far (defs of the file and of plain imports), every def of
        # the file (a body may call a def written below it), the parameters of the body being
        # checked, and the names bound by 'import ... as NAME'.
        self.functions: dict[str, fn.Function] = {}
        self.definitions: dict[str, sx.Def] = {}
        self.frame: Optional[_Frame] = None
        self.aliases: dict[str, tuple[Optional[Exports], sx.Import]] = {}
        self.used_aliases: set[str] = set()
        # Each plain import that loaded, with the bindings and functions it bound (for the warning
        # about an import of which nothing is used).
        self.plain_imports: list[tuple[sx.Import, list[_Binding], list[fn.Function]]] = []
        for statement in module.statements:
            if isinstance(statement, (sx.Let, sx.ParamStatement)):
                self.later_lets.setdefault(statement.name, statement)
            elif isinstance(statement, sx.Def):
                self.definitions.setdefault(statement.name, statement)
        self.recursive: set[str] = set()
        for cycle in fn.recursion_cycles(self.definitions):
            self.sink.error(f"recursion is not allowed: {fn.describe_cycle(cycle)}", self.definitions[cycle[0]].name_span)
            self.recursive.update(cycle)

    # --- statements -------------------------------------------------------------------

    def check(self) -> Scene:
        root, settings = self.check_statements()
        self.sink.raise_if_errors()
        assert root is not None
        # Whether some node's prepared arguments use time: measured with the root (see _measure).
        uses_time = self._measure(root)[2]
        return Scene(root, self.module.source, tuple(self.sink.items), uses_time, settings,
                     tuple(self.params), self.param_mode.vary, tuple(self.session.imports.files))

    def check_statements(self):
        """Check every statement, collecting diagnostics; (the scene's root or None, the settings)."""
        scenes: list[tuple[Value, sx.SceneStatement]] = []
        for statement in self.module.statements:
            if self._declaration(statement):
                continue
            if isinstance(statement, sx.SceneStatement) and self._light_without_keyword(statement.expression):
                call = statement.expression
                self.sink.error(f"a light is a statement of its own, 'light {call.callee}(...)': write light before "
                                f"{call.callee}(...)", call.callee_span)
                self.settings.statement(sx.LightStatement(call, statement.span))  # (its own errors; no scene)
            elif isinstance(statement, sx.SceneStatement):
                scenes.append((self.expression(statement.expression, 0), statement))
            elif (isinstance(statement, sx.MaterialStatement) and isinstance(statement.label, sx.Name)
                  and statement.label.name in KEYWORDS):
                # (Material names are a namespace of their own, but '@ id' could not name this one.)
                self.sink.error(f"'{statement.label.name}' is a keyword and cannot name a material", statement.label.span)
            else:
                self.settings.statement(statement)
        root = self._scene_root(scenes)
        settings = self.settings.result(root)
        for name, binding in self.bindings.items():
            if binding.used or binding.imported or binding.value is INVALID or name in self.used_before_binding:
                continue  # an invalid value had its error already
            self.sink.warning(f"'{name}' is bound but never used", binding.span)
        for name, function in self.functions.items():
            if function.owner is self and not function.used and not function.broken:
                self.sink.warning(f"'{name}' is defined but never used", function.definition.name_span)
        for name, (exports, statement) in self.aliases.items():
            if exports is not None and name not in self.used_aliases:
                self.sink.warning(f"'{name}' is bound by an import but never used", statement.alias_span)
        for statement, bound, functions in self.plain_imports:
            if (bound or functions) and not any(b.used for b in bound) and not any(f.used for f in functions):
                self.sink.warning(f'nothing that import "{statement.path}" binds is used', statement.path_span)
        return root, settings

    def check_library(self) -> Exports:
        """Check an imported file's bindings, defs and imports: what it exports. Its scene and
        settings statements are not used (a library may carry a scene that previews it)."""
        for statement in self.module.statements:
            self._declaration(statement)
        values = {name: b.value for name, b in self.bindings.items() if not b.imported}
        functions = {name: f for name, f in self.functions.items() if f.owner is self}
        return Exports(self.module.source, values, functions)

    def _declaration(self, statement: sx.Statement) -> bool:
        """Check ``statement`` if it declares names (let, param, def, import), which a scene file
        and an imported library check alike; False for scene and settings statements."""
        method = _DECLARATION_CHECKS.get(type(statement))
        if method is None:
            return False
        method(self, statement)
        return True

    def _taken(self, name: str) -> Optional[str]:
        """Why a name cannot be bound here (a keyword, a built-in, bound already), or None."""
        if name in KEYWORDS:
            return f"'{name}' is a keyword and cannot be bound"
        if name in CONSTANTS or name in COORDINATES:
            return f"'{name}' is a built-in name and cannot be rebound"
        if _is_function_name(name):
            return f"'{name}' names a built-in function and cannot be rebound"
        if name in self.bindings:
            first = self.bindings[name].span
            how = "bound by an import" if self.bindings[name].imported else "already bound"
            return f"'{name}' is {how} (at line {first.line}); names cannot be rebound"
        if name in self.functions:
            first = self.functions[name].definition.name_span
            where = "" if self.functions[name].owner is self else f" in {self.functions[name].owner.module.source.filename}"
            return f"'{name}' is already defined as a function (at line {first.line}{where}); names cannot be rebound"
        if name in self.aliases:
            return f"'{name}' already names an import (at line {self.aliases[name][1].span.line}); names cannot be rebound"
        return None

    # --- functions and imports -----------------------------------------------------------

    def _def(self, statement: sx.Def) -> None:
        name = statement.name
        problem = self._taken(name)
        if problem is None and self.definitions.get(name) is not statement:
            first = self.definitions[name].name_span
            problem = f"'{name}' is already defined (at line {first.line}); names cannot be rebound"
        if problem is not None:
            self.sink.error(problem, statement.name_span)
            if _is_function_name(name):
                self.refused.add(name)  # its calls are quiet: they mean this def, not the built-in
            return
        kinds: dict = {}
        defaults: dict = {}
        broken = name in self.recursive
        seen: set[str] = set()
        for parameter in statement.parameters:
            broken |= not self._parameter(statement, parameter, seen, kinds, defaults)
        function = fn.Function(statement, self, len(self.bindings), kinds, defaults, broken)
        if not broken:
            function.broken = not self._names_resolve(statement, seen)
        self.functions[name] = function

    def _parameter(self, statement: sx.Def, parameter: sx.Parameter, seen: set, kinds: dict, defaults: dict) -> bool:
        """Check one parameter of a def, recording its type and default; False after an error."""
        name = parameter.name
        ok = True
        if name in KEYWORDS:
            self.sink.error(f"'{name}' is a keyword and cannot name a parameter", parameter.name_span)
            ok = False
        elif name in CONSTANTS or name in COORDINATES or _is_function_name(name):
            self.sink.error(f"'{name}' is a built-in name and cannot name a parameter", parameter.name_span)
            ok = False
        elif name in seen:
            self.sink.error(f"{statement.name}() has two parameters named '{name}'", parameter.name_span)
            ok = False
        seen.add(name)
        kind = parameter.type_name
        if kind is not None and kind not in fn.PARAMETER_TYPES:
            meant = TYPE_SYNONYMS.get(kind.lower())
            self.sink.error(f"unknown type '{kind}'" + (f"; did you mean '{meant}'?" if meant else
                                                         did_you_mean(kind, fn.PARAMETER_TYPES))
                            + f" (a parameter's type is one of {', '.join(fn.PARAMETER_TYPES)})", parameter.type_span)
            return False
        if parameter.default is not None:
            default = self.expression(parameter.default, 0)
            if default is INVALID:
                return False
            if kind is not None and not fn.fits(kind, default):
                self.sink.error(f"the default of '{name}' must be {fn.PARAMETER_TYPES[kind]}, not a {type_name(default)}",
                                parameter.default.span)
                return False
            defaults[name] = default
            kind = kind or fn.type_of(default)
        kinds[name] = kind
        return ok

    def _names_resolve(self, statement: sx.Def, parameters: set[str]) -> bool:
        """Whether every name the body reads or calls exists where the def is written; each one
        that does not is reported here, at the definition, whether or not the def is called."""
        ok = True
        for node in fn.walk(statement.body):
            if isinstance(node, sx.Name):
                name = node.name
                if (name in parameters or name in self.bindings or name in CONSTANTS or name in COORDINATES
                        or name in KEYWORDS or name in self.definitions or name in self.functions
                        or name in self.aliases or _is_function_name(name)):
                    continue
                if name in self.later_lets:
                    later = self.later_lets[name].name_span.line
                    self.used_before_binding.add(name)
                    self.sink.error(f"'{name}' is bound at line {later}, below the def of {statement.name}: "
                                    "a def sees the bindings above it", node.span)
                else:
                    _, hint = name_hint(name, [*parameters, *self.bindings, *CONSTANTS])
                    self.sink.error(f"unknown name '{name}'" + hint, node.span)
                ok = False
            elif isinstance(node, sx.Call):
                name = node.callee
                if (_is_function_name(name) or name in self.definitions or name in self.functions
                        or name in parameters or name in self.bindings or name in CONSTANTS):
                    continue
                self.sink.error(f"unknown function '{name}'" + function_hint(name, self._function_names()), node.callee_span)
                ok = False
        return ok

    def _function_names(self) -> list[str]:
        return [*cat.CATALOGUE, *FUNCTIONS, *VECTOR_FUNCTIONS, *self.definitions, *self.functions]

    def _import(self, statement: sx.Import) -> None:
        session = self.session
        saved = session.span_override
        if saved is None:
            session.span_override = statement.span  # shapes built while the file is checked
        try:
            exports = session.imports.load(self.module.source, statement, self.sink.error, session.sink.add)
        finally:
            session.span_override = saved
        if statement.alias is not None:
            problem = self._taken(statement.alias)
            if problem is not None:
                self.sink.error(problem, statement.alias_span)
                return
            self.aliases[statement.alias] = (exports, statement)
            return
        if exports is None:
            return
        bound, functions = [], []
        for name, value in exports.values.items():
            problem = self._taken(name)
            if problem is not None:
                self.sink.error(f'import "{statement.path}" binds \'{name}\', but {problem}', statement.path_span)
                continue
            self.bindings[name] = _Binding(value, statement.span, order=len(self.bindings), imported=True)
            bound.append(self.bindings[name])
        for name, function in exports.functions.items():
            problem = self._taken(name)
            if problem is not None:
                self.sink.error(f'import "{statement.path}" binds \'{name}\', but {problem}', statement.path_span)
                continue
            self.functions[name] = function
            functions.append(function)
        self.plain_imports.append((statement, bound, functions))

    def _call_function(self, function: fn.Function, node, depth: int, shown: str) -> Value:
        values = [self.expression(a.value, depth) for a in node.arguments]
        function.used = True
        if function.broken or any(v is INVALID for v in values):
            return INVALID
        source = function.owner.module.source
        bound, errors = fn.bind(function, node, values, shown,
                                "" if source is self.module.source else f"{source.filename}:", self._source_text)
        for message, span in errors:
            self.sink.error(message, span)
        if errors or any(v is INVALID for v in bound.values()):
            return INVALID
        call = _CallSite(function, shown, node.span, self.module.source)
        return function.owner.instantiate(function, bound, call, depth)

    def instantiate(self, function: fn.Function, bound: dict, call: _CallSite, depth: int) -> Value:
        """The value of a def's body with its parameters bound: the body checked once per
        distinct tuple of arguments (by identity), like a let bound to each of them."""
        session = self.session
        override = session.span_override
        if override is None and self.library:
            override = call.span  # a call in the scene's file of a def of an imported file
        key = (override, tuple(id(v) for v in bound.values()))
        known = function.calls.get(key)
        if known is not None:
            return known[0]
        saved = self.coordinates, self.frame, session.span_override
        self.coordinates = {}  # x, y and z exist in the deform maps the body itself writes
        self.frame = _Frame(function, bound)
        session.span_override = override
        session.calls.append(call)
        try:
            value = self.expression(function.definition.body, depth)
        finally:
            session.calls.pop()
            self.coordinates, self.frame, session.span_override = saved
        function.calls[key] = (value, tuple(bound.values()))
        return value

    def _let(self, statement: sx.Let) -> None:
        name = statement.name
        self._bind_name(name, statement.name_span, self.expression(statement.value, 0))

    def _bind_name(self, name: str, span: Span, value: Value) -> bool:
        """Bind a name (a let's or a param's); False, with the error, where it cannot be bound."""
        problem = self._taken(name)
        if problem is None and name in self.definitions:
            line = self.definitions[name].name_span.line
            problem = f"'{name}' is defined as a function (at line {line}); names cannot be rebound"
        if problem is not None:
            self.sink.error(problem, span)
            self.refused.add(name)
            return False
        self.bindings[name] = _Binding(value, span, order=len(self.bindings))
        return True

    def _param(self, statement: sx.ParamStatement) -> None:
        """``param NAME = VALUE in [LOW, HIGH] step S``: bound like a let, to its value as a
        constant or to a :class:`RangeParam` over its range (:mod:`sdflang.params`)."""
        name = statement.name
        parts = {"value": statement.value, "low end": statement.low, "high end": statement.high}
        if statement.step is not None:
            parts["step"] = statement.step
        numbers: dict[str, Optional[float]] = {}
        declared = {p.name for p in self.params}
        for what, node in parts.items():
            value = self.expression(node, 0)
            read = sorted(scene_params.names_read(node) & declared)
            numbers[what] = None
            if value is INVALID:
                continue
            if read:
                self.sink.error(f"the {what} of param '{name}' must be a constant, but it reads param '{read[0]}'", node.span)
            elif not isinstance(value, Const):
                kind = "an expression of time" if _is_number(value) else f"a {type_name(value)}"
                self.sink.error(f"the {what} of param '{name}' must be a constant number, not {kind}", node.span)
            else:
                numbers[what] = value.value
        value, low, high, step = (numbers.get(k) for k in ("value", "low end", "high end", "step"))
        ok = None not in (value, low, high) and (statement.step is None or step is not None)
        if low is not None and high is not None and low > high:
            self.sink.error(f"the range [{low:g}, {high:g}] of param '{name}' is empty: its low end is above its high end",
                            statement.low.span.to(statement.high.span))
            ok = False
        elif ok and not low <= value <= high:
            self.sink.error(f"param '{name}' = {value:g} is outside its range [{low:g}, {high:g}]", statement.value.span)
            ok = False
        if step is not None and step <= 0:
            self.sink.error(f"the step of param '{name}' must be > 0, got {step:g}", statement.step.span)
            ok = False
        if ok and name in self.param_mode.values:
            value = self.param_mode.values[name]
            if not low <= value <= high:
                self.sink.error(f"--param {name}={value:g} is outside the range [{low:g}, {high:g}] of param '{name}'",
                                statement.value.span)
                ok = False
        if not ok:
            self._bind_name(name, statement.name_span, INVALID)
            return
        declaration = scene_params.ParamDeclaration(name, value, low, high, step, scene_params.uniform_name(len(self.params)),
                                                    statement.span, statement.name_span)
        bound = RangeParam(name, declaration.uniform, value, low, high) if self.param_mode.vary else Const(value)
        if self._bind_name(name, statement.name_span, bound):
            self.params.append(declaration)

    def _light_without_keyword(self, expression: sx.Expression) -> bool:
        """Whether a scene statement is a light's constructor, ``point(...)`` or
        ``directional(...)``, that no name of the file's or the catalogue's takes (its 'light' left out)."""
        return (isinstance(expression, sx.Call) and expression.callee in LIGHT_KINDS
                and not cat.variants(expression.callee) and not _is_function_name(expression.callee)
                and expression.callee not in self.definitions and expression.callee not in self.functions
                and expression.callee not in self.bindings)

    def _scene_root(self, scenes) -> Optional[SceneNode]:
        if not scenes:
            statements = self.module.statements
            last = statements[-1].span if statements else Span(1, 1, 1, 1)
            hint = ""
            final = statements[-1] if statements else None
            binding = self.bindings.get(final.name) if isinstance(final, sx.Let) else None
            if binding is not None and binding.span == final.name_span and not binding.used and _is_shape(binding.value):
                # The scene bound and not written ('let ball = ...' as the last line), or a 'let ball ='
                # left unfinished above the scene's line, which is read as its value.
                hint = (f"; the last statement binds the shape '{final.name}' and nothing uses it: if it is the "
                        f"scene, write {final.name} on a line of its own below it")
                self.used_before_binding.add(final.name)  # (no 'never used' warning besides this)
            self.sink.error(
                "the file has no scene: it needs one shape expression, e.g. sphere(0.2)" + hint,
                Span.point(last.end_line, last.end_column),
            )
            return None
        first_value, first_statement = scenes[0]
        for _, extra in scenes[1:]:
            self.sink.error(
                f"a file has exactly one scene expression; the first is at line {first_statement.span.line} "
                "(combine shapes with union(...))",
                extra.span,
            )
        if first_value is INVALID:
            return None
        if not _is_shape(first_value):
            self.sink.error(f"the scene must be a shape, not a {type_name(first_value)}", first_statement.span)
            return None
        return first_value

    # --- expressions -----------------------------------------------------------------

    def expression(self, node: sx.Expression, depth: int) -> Value:
        if depth > MAX_NESTING:
            self.sink.error(
                f"the expression is nested too deeply (more than {MAX_NESTING} levels of {NESTING_COUNTS})",
                node.span,
            )
            raise CompileError(self.sink.items)
        kind = type(node)
        if kind is sx.Number:
            # The commonest expression, inline: a number in float32's range is its constant
            # (what _Number gives, and _limit passes on); any other goes there to be reported.
            value = node.value
            if -FLOAT32_MAX <= value <= FLOAT32_MAX:
                return Const(value)
        elif kind is sx.Unary and node.op == "-" and type(node.operand) is sx.Number and depth < MAX_NESTING:
            value = node.operand.value  # a negative number: what _Unary folds it to
            if -FLOAT32_MAX <= value <= FLOAT32_MAX:
                return Const(-value)
        method = _DISPATCH.get(kind)
        if method is None:
            method = _DISPATCH[kind] = getattr(Checker, "_" + kind.__name__)
        return self._limit(method(self, node, depth + 1), node.span)

    def _measure(self, value) -> tuple[int, int, bool, object]:
        """(depth, size, uses time, value) of a value as the later stages see it: let bindings
        copied at each use.

        Memoized by identity, so a binding used many times is measured once; every value
        the checker builds is measured as it is built, so the recursion only goes down to
        the operands measured before.
        """
        leaf = _LEAF_MEASURES.get(type(value))
        if leaf is not None:
            return leaf
        known = self._measures.get(id(value))
        if known is not None:
            return known
        if isinstance(value, ShapeNode):
            parts = [*value.children, *(v for _, v in value.prepared)]
        elif isinstance(value, Material):
            parts = [value.shape]
        elif isinstance(value, Vec):
            parts = value.items
        elif isinstance(value, Op):
            parts = value.args
        else:
            parts = ()
        depth, size, time = 0, 1, False
        measures = self._measures
        for part in parts:
            # Leaves and values measured before without a call (most parts are one or the other).
            part_depth, part_size, part_time, _ = (_LEAF_MEASURES.get(type(part)) or measures.get(id(part))
                                                   or self._measure(part))
            if part_depth > depth:
                depth = part_depth
            size += part_size
            time = time or part_time
        measured = self._measures[id(value)] = (depth + 1, size, time, value)
        return measured

    def _limit(self, value: Value, span: Span) -> Value:
        """The value, or INVALID with an error when expanding it would be too deep or too large."""
        if value is INVALID or type(value) in _LEAF_MEASURES:
            return value
        depth, size, _, _ = self._measure(value)
        if depth > MAX_EXPANDED_DEPTH:
            self.sink.error(
                f"the expression is too deep to compile: more than {MAX_EXPANDED_DEPTH} levels of shapes "
                "and operations, with let bindings expanded",
                span,
            )
            return INVALID
        if size > MAX_EXPANDED_SIZE:
            self.sink.error(
                f"the expression is too large to compile: more than {MAX_EXPANDED_SIZE} shapes and operations, "
                "with let bindings expanded (each use of a name copies its value)",
                span,
            )
            return INVALID
        return value

    def _Broken(self, node: sx.Broken, depth: int) -> Value:
        return INVALID  # a statement with a syntax error, reported by the parser

    def _Number(self, node: sx.Number, depth: int) -> Value:
        if not math.isfinite(node.value) or abs(node.value) > FLOAT32_MAX:
            self.sink.error(f"number {node.text} is out of range for 32-bit floats", node.span)
            return INVALID
        return Const(node.value)

    def _Name(self, node: sx.Name, depth: int) -> Value:
        name = node.name
        if name in KEYWORDS:
            self.sink.error(f"'{name}' is a keyword, not a value", node.span)
            return INVALID
        if name in self.coordinates:
            return self.coordinates[name]
        frame = self.frame
        if frame is not None and name in frame.parameters:
            return frame.parameters[name]
        if name in CONSTANTS:
            return CONSTANTS[name]
        if name in self.bindings and (frame is None or self.bindings[name].order < frame.function.visible):
            binding = self.bindings[name]
            binding.used = True
            return binding.value
        if name in self.refused:
            return INVALID  # (not 'used before its binding': its let above was refused, and said why)
        if name in self.later_lets:
            later = self.later_lets[name]
            self.used_before_binding.add(name)
            self.sink.error(f"'{name}' is used before its binding (at line {later.name_span.line})", node.span)
            return INVALID
        if name in COORDINATES:
            if self.coordinates:
                usable = " and ".join(self.coordinates)
                self.sink.error(
                    f"the shape of this deform is {len(self.coordinates)}D: its map can use {usable}, not '{name}'",
                    node.span,
                )
            else:
                self.sink.error(f"the coordinate '{name}' exists only inside the map of deform(s, map)", node.span)
            return INVALID
        if _is_function_name(name) or name in self.functions or name in self.definitions:
            if name in self.functions:
                self.functions[name].used = True  # (no 'never used' warning beside this error)
            self.sink.error(f"'{name}' is a function; call it, e.g. {name}(...)", node.span)
            return INVALID
        if name in self.aliases:
            line = self.aliases[name][1].span.line
            self.sink.error(f"'{name}' names the file imported at line {line}; use its names as {name}.NAME", node.span)
            return INVALID
        candidates = [*self.bindings, *CONSTANTS, *self.coordinates, *(frame.parameters if frame else ())]
        meant, hint = name_hint(name, candidates)
        if meant in self.bindings:
            self.bindings[meant].used = True  # the misspelt use is its use: no "never used" warning too
        self.sink.error(f"unknown name '{name}'" + hint, node.span)
        return INVALID

    def _VectorLiteral(self, node: sx.VectorLiteral, depth: int) -> Value:
        items = [self.expression(item, depth) for item in node.items]
        if len(items) in (2, 3) and all(type(item) is Const for item in items):
            return Vec(tuple(items))  # constant components (the common vector): nothing to report
        if any(item is INVALID for item in items):
            return INVALID
        for item, syntax_item in zip(items, node.items):
            if not _is_number(item):
                self.sink.error(f"vector components must be numbers, not a {type_name(item)}", syntax_item.span)
                return INVALID
        if len(items) not in (2, 3):
            self.sink.error(f"vectors have 2 or 3 components, not {len(items)}", node.span)
            return INVALID
        return Vec(tuple(items))

    def _Unary(self, node: sx.Unary, depth: int) -> Value:
        operand = self.expression(node.operand, depth)
        if operand is INVALID or node.op == "+":
            if node.op == "+" and _is_shape(operand):
                return self._arithmetic_on_shape(node)
            return operand
        if type(operand) is Const:
            return Const(-operand.value)  # what folding gives: a float32-range number stays one
        if _is_number(operand):
            return self._fold(lambda: apply("neg", operand), node.span)
        if isinstance(operand, Vec):
            return self._fold(lambda: Vec(tuple(apply("neg", i) for i in operand.items)), node.span)
        return self._arithmetic_on_shape(node)

    def _arithmetic_on_shape(self, node) -> Value:
        hint = {"+": "union(a, b)", "-": "subtract(a, b) or invert(s)"}.get(getattr(node, "op", ""), "")
        message = "arithmetic on shapes is not defined"
        if hint:
            message += f"; did you mean {hint}?"
        self.sink.error(message, node.span)
        return INVALID

    def _Binary(self, node: sx.Binary, depth: int) -> Value:
        # A long sum or product is a deep left spine of Binary nodes: walk it in a loop,
        # so that a 10000-term sum counts as one level of nesting, not 10000.
        chain = []
        leftmost: sx.Expression = node
        while isinstance(leftmost, sx.Binary):
            chain.append(leftmost)
            leftmost = leftmost.left
        value = self.expression(leftmost, depth)
        for step in reversed(chain):
            right = self.expression(step.right, depth)
            value = self._limit(self._binary(step, value, right), step.span)
        return value

    def _binary(self, node: sx.Binary, left: Value, right: Value) -> Value:
        if left is INVALID or right is INVALID:
            return INVALID
        if _is_shape(left) or _is_shape(right):
            return self._arithmetic_on_shape(node)
        op = node.op
        if _is_number(left) and _is_number(right):
            return self._fold(lambda: apply(op, left, right), node.span)
        if isinstance(left, Vec) and isinstance(right, Vec):
            if left.dim != right.dim:
                self.sink.error(f"cannot combine a vec{left.dim} and a vec{right.dim} with '{op}'", node.span)
                return INVALID
            return self._fold(lambda: Vec(tuple(apply(op, a, b) for a, b in zip(left.items, right.items))), node.span)
        # A number with a vector stands for that number in every component, as in GLSL.
        if isinstance(left, Vec) and _is_number(right):
            return self._fold(lambda: Vec(tuple(apply(op, a, right) for a in left.items)), node.span)
        if isinstance(right, Vec) and _is_number(left):
            return self._fold(lambda: Vec(tuple(apply(op, left, b) for b in right.items)), node.span)
        self.sink.error(f"cannot apply '{op}' to a {type_name(left)} and a {type_name(right)}", node.span)
        return INVALID

    def _fold(self, build, span: Span) -> Value:
        try:
            value = build()
        except FoldError as error:
            self.sink.error(str(error), span)
            return INVALID
        values = value.items if isinstance(value, Vec) else (value,)
        for item in values:
            if isinstance(item, Const) and abs(item.value) > FLOAT32_MAX:
                self.sink.error("the result is out of range for 32-bit floats", span)
                return INVALID
        return value

    def _TagId(self, node: sx.TagId, depth: int) -> Value:
        shape = self.expression(node.shape, depth)
        label = node.material_id
        if type(label) is sx.Name and label.name in self.materials and label.name not in self.bindings \
                and label.name not in CONSTANTS:
            self.sink.error(f"'@ id' takes a material's number; the named material '{label.name}' is tagged "
                            f"'@ {label.name}'", label.span)
            return INVALID
        material = self.expression(node.material_id, depth)
        material_id = self.material_id(material, node.material_id.span)
        if shape is INVALID or material_id is None:
            return INVALID
        if not _is_shape(shape):
            self.sink.error(f"'@ id' tags a shape, not a {type_name(shape)}", node.shape.span)
            return INVALID
        return Material(shape, material_id, None, self._node_span(node.span))

    def material_id(self, value: Value, span: Span) -> Optional[int]:
        if value is INVALID:
            return None
        if not isinstance(value, Const):
            what = "a constant number" if _is_number(value) else f"a number, not a {type_name(value)}"
            because = scene_params.why_not_constant(value, "") if _is_number(value) else ""
            self.sink.error(f"a material id must be {what}" + (f": {because}" if because else ""), span)
            return None
        if not value.value.is_integer() or value.value < 0:
            self.sink.error(f"a material id must be an integer >= 0, got {value.value:g}", span)
            return None
        if value.value >= MAX_MATERIAL_ID:
            self.sink.error(f"a material id must be below {MAX_MATERIAL_ID}", span)
            return None
        return int(value.value)

    def _TagMaterial(self, node: sx.TagMaterial, depth: int) -> Value:
        shape = self.expression(node.shape, depth)
        if node.material not in self.materials:
            if self.materials:
                hint = did_you_mean(node.material, self.materials)
            else:
                hint = " (the file defines no named materials; use '@ id N' for a material id)"
            self.sink.error(f"unknown material '{node.material}'{hint}", node.material_span)
            return INVALID
        if shape is INVALID:
            return INVALID
        if not _is_shape(shape):
            self.sink.error(f"'@ {node.material}' tags a shape, not a {type_name(shape)}", node.shape.span)
            return INVALID
        return Material(shape, self.materials[node.material], node.material, self._node_span(node.span))

    # --- calls -------------------------------------------------------------------------

    def _Call(self, node: sx.Call, depth: int) -> Value:
        name = node.callee
        if name in self.refused and name in self.definitions:
            for argument in node.arguments:  # (a def named as a built-in function, whose error is reported)
                self.expression(argument.value, depth)
            return INVALID
        if name in FUNCTIONS or name in VECTOR_FUNCTIONS:
            return self._math_call(node, depth)
        entries = cat.variants(name)
        if not entries and name in self.functions:
            return self._call_function(self.functions[name], node, depth, name)
        if not entries and name in self.definitions:
            line = self.definitions[name].name_span.line
            self.sink.error(f"'{name}' is called before its definition (at line {line}) is checked", node.callee_span)
            for argument in node.arguments:
                self.expression(argument.value, depth)
            return INVALID
        if not entries:
            if name in self.bindings or name in CONSTANTS:
                value = CONSTANTS[name] if name in CONSTANTS else self.bindings[name].value
                if name in self.bindings:
                    self.bindings[name].used = True
                if value is not INVALID:  # (a binding whose error is reported: a broken let or def)
                    self.sink.error(f"'{name}' is a {type_name(value)}, not a function", node.callee_span)
            else:
                self.sink.error(f"unknown function '{name}'" + function_hint(name, self._function_names()), node.callee_span)
            for argument in node.arguments:
                self.expression(argument.value, depth)
            return INVALID
        return self._catalogue_call(node, entries, depth)

    def _math_call(self, node: sx.Call, depth: int) -> Value:
        vector_function = VECTOR_FUNCTIONS.get(node.callee)
        arities = (vector_function.arity,) if vector_function else FUNCTIONS[node.callee].arities
        values = [self.expression(a.value, depth) for a in node.arguments]
        named = [a for a in node.arguments if a.name is not None]
        if named:
            self.sink.error(f"{node.callee}() takes positional arguments only", named[0].span)
            return INVALID
        if len(values) not in arities:
            counts = " or ".join(str(n) for n in arities)
            self.sink.error(f"{node.callee}() takes {counts} argument{'s' if arities != (1,) else ''}, got {len(values)}", node.span)
            return INVALID
        if any(v is INVALID for v in values):
            return INVALID
        for value, argument in zip(values, node.arguments):
            if not _is_number(value) and not isinstance(value, Vec):
                hint = ""
                if _is_shape(value) and node.callee in SHAPE_COMBINATIONS:
                    hint = f"; combine shapes with {SHAPE_COMBINATIONS[node.callee]}"
                self.sink.error(f"{node.callee}() works on numbers and vectors, not on a {type_name(value)}{hint}", argument.span)
                return INVALID
        if vector_function is not None:
            return self._vector_call(vector_function, node, values)
        vectors_given = vectors.broadcast(values)
        if isinstance(vectors_given, str):
            self.sink.error(f"{node.callee}() works on vectors of one size, not on {vectors_given}", node.span)
            return INVALID
        if vectors_given is not None:
            return self._fold(lambda: vectors.componentwise(node.callee, vectors_given), node.span)
        return self._fold(lambda: apply(node.callee, *values), node.span)

    def _vector_call(self, function: vectors.VectorFunction, node: sx.Call, values: list) -> Value:
        for value, argument in zip(values, node.arguments):
            if not isinstance(value, Vec) or value.dim not in function.sizes:
                sizes = " or ".join(f"a vec{n}" for n in function.sizes)
                self.sink.error(f"{function.name}() takes {sizes}, not a {type_name(value)}", argument.span)
                return INVALID
        if len({v.dim for v in values}) > 1:
            self.sink.error(f"{function.name}() takes vectors of one size, not a vec{values[0].dim} and a vec{values[1].dim}",
                            node.span)
            return INVALID
        return self._fold(lambda: function.compute(*values), node.span)

    # --- members: components, swizzles and the names of imports --------------------------

    def _alias(self, target) -> Optional[tuple[Optional[Exports], sx.Import]]:
        """The import that ``target`` names when it is a name bound by ``import ... as``."""
        if not isinstance(target, sx.Name) or target.name not in self.aliases:
            return None
        if self.frame is not None and target.name in self.frame.parameters:
            return None
        self.used_aliases.add(target.name)
        return self.aliases[target.name]

    def _Member(self, node: sx.Member, depth: int) -> Value:
        alias = self._alias(node.target)
        if alias is not None:
            exports, statement = alias
            if exports is None:
                return INVALID  # the import's error is reported
            if node.name in exports.values:
                return exports.values[node.name]
            if node.name in exports.functions:
                self.sink.error(f"'{node.target.name}.{node.name}' is a function; call it, e.g. "
                                f"{node.target.name}.{node.name}(...)", node.span)
                return INVALID
            self.sink.error(self._no_export(statement, exports, node.name), node.name_span)
            return INVALID
        target = self.expression(node.target, depth)
        if target is INVALID:
            return INVALID
        if not isinstance(target, Vec):
            self.sink.error(f"a {type_name(target)} has no components: '.{node.name}' reads a vector's", node.name_span)
            return INVALID
        value = vectors.swizzle(target, node.name)
        if isinstance(value, str):
            self.sink.error(value, node.name_span)
            return INVALID
        return value

    def _no_export(self, statement: sx.Import, exports: Exports, name: str) -> str:
        return f'"{statement.path}" has no let or def named \'{name}\'' + did_you_mean(name, exports.names())

    def _MemberCall(self, node: sx.MemberCall, depth: int) -> Value:
        alias = self._alias(node.target)
        if alias is None:
            target = self.expression(node.target, depth)
            for argument in node.arguments:
                self.expression(argument.value, depth)
            if target is not INVALID:
                self.sink.error(f"a {type_name(target)} has no functions: '.' calls the functions of an import "
                                f"('import \"file.sdf\" as s', then s.{node.callee}(...)); "
                                f"a built-in function is called as {node.callee}(...)", node.callee_span)
            return INVALID
        exports, statement = alias
        shown = f"{node.target.name}.{node.callee}"
        if exports is not None and node.callee in exports.functions:
            return self._call_function(exports.functions[node.callee], node, depth, shown)
        for argument in node.arguments:
            self.expression(argument.value, depth)
        if exports is None:
            return INVALID
        if node.callee in exports.values:
            self.sink.error(f"'{shown}' is a {type_name(exports.values[node.callee])}, not a function", node.callee_span)
        else:
            self.sink.error(self._no_export(statement, exports, node.callee), node.callee_span)
        return INVALID

    def _catalogue_call(self, node: sx.Call, entries: tuple[Entry, ...], depth: int) -> Value:
        map_names, map_positions = _map_parameters(node.callee)
        arguments = node.arguments
        if map_names or map_positions:

            def is_map(index: int, argument: sx.Argument) -> bool:
                return argument.name in map_names if argument.name else index in map_positions

            values: list[Value] = [INVALID] * len(arguments)
            for index, argument in enumerate(arguments):
                if not is_map(index, argument):
                    values[index] = self.expression(argument.value, depth)
            shape_dims = [v.dim for v in values if _is_shape(v)]
            for index, argument in enumerate(arguments):
                if is_map(index, argument):
                    values[index] = self._map_expression(argument.value, shape_dims[0] if shape_dims else 3, depth)
        else:
            values = [self.expression(argument.value, depth) for argument in arguments]
            shape_dims = [v.dim for v in values if type(v) in _SHAPE_CLASSES]

        for value in values:
            if value is INVALID:
                return INVALID
        given_dims = set(shape_dims)
        if all(argument.name is None for argument in arguments):
            # The common call: the first variant that can bind, bound and built by its plan
            # (_FastPlan), unless the plan finds anything that needs the full binding below.
            for entry in entries:
                if given_dims and _takes_other_dimension(entry, given_dims):
                    continue
                built = self._fast_call(entry, node, values)
                if built is not None:
                    return built
                break
        seen_names: dict[str, Span] = {}
        for argument in arguments:
            if argument.name is not None:
                if argument.name in seen_names:
                    first = seen_names[argument.name]
                    self.sink.error(
                        f"argument '{argument.name}' is given twice (first at {first.line}:{first.column})", argument.span
                    )
                    return INVALID
                seen_names[argument.name] = argument.span

        # The first variant that binds without errors. A variant whose shape parameters take
        # another dimension than a shape given cannot bind: it is bound (and its messages, one
        # per shape, written) only when no variant binds, to report the closest in order.
        hopeless = [given_dims and _takes_other_dimension(entry, given_dims) for entry in entries]
        attempts_at: dict[int, tuple] = {}
        for index, entry in enumerate(entries):
            if hopeless[index]:
                continue
            bound, errors = self._bind(entry, node, values)
            if not errors:
                return self._build(bound, node)
            attempts_at[index] = (bound, errors)
        for index, entry in enumerate(entries):
            if hopeless[index]:
                attempts_at[index] = self._bind(entry, node, values)
        attempts = [attempts_at[index] for index in range(len(entries))]
        first_dim = next((v.dim for v in values if _is_shape(v)), None)
        # Two arguments in each other's places (the call then binds) before a vector given as
        # separate numbers (the call then has the arity: rhombus(0.1, 0.1, (0.1, 0.2)) is both).
        grouping = self._swap_hint(node, entries, attempts, values, first_dim) or \
            self._grouping_hint(node, entries, values, first_dim)
        if grouping is not None:
            self.sink.error(*grouping)
            return INVALID
        # Report the variant that came closest: fewest errors, preferring one whose arity fits.
        signatures = sorted({entry.signature for entry in entries})
        if len(signatures) > 1 and all(rank == 1 for _, errors in attempts for _, _, rank in errors):
            unknown = self._unknown_argument_names(node, entries, signatures)
            for message, span in unknown:
                self.sink.error(message, span)
            if unknown:
                return INVALID
            given = len(node.arguments)
            self.sink.error(
                f"{node.callee}() takes {' or '.join(signatures)}; got {given} argument{'s' if given != 1 else ''}",
                node.span,
            )
            return INVALID
        _, errors = min(
            attempts,
            key=lambda attempt: (
                min(rank for _, _, rank in attempt[1]),
                attempt[0].entry.dim != first_dim,
                len(attempt[1]),
            ),
        )
        for message, span, _ in errors:
            self.sink.error(message, span)
        return INVALID

    def _grouping_hint(self, node: sx.Call, entries, values: list[Value], first_dim) -> Optional[tuple[str, Span]]:
        """For a vector given as separate numbers, ``box(0.2, 0.3, 0.1)``: (message, span) saying
        how to group them, when grouping makes the call's arity fit one variant; else None."""
        positional = [(v, a) for v, a in zip(values, node.arguments) if a.name is None]
        named = [(v, a) for v, a in zip(values, node.arguments) if a.name is not None]
        for entry in sorted(entries, key=lambda e: e.dim != first_dim):
            params = [p for p in entry.params if not p.named_only]
            for plan in _grouping_plans(params, positional, 0):
                groups = [(param, start, count) for param, start, count in plan if count > 1]
                if not groups:
                    continue
                arguments, grouped_values, texts = [], [], []
                for param, start, count in plan:
                    items = positional[start:start + count]
                    if count == 1:
                        grouped_values.append(items[0][0])
                        arguments.append(items[0][1])
                        texts.append(self._source_text(items[0][1].span))
                        continue
                    span = items[0][1].span.to(items[-1][1].span)
                    grouped_values.append(Vec(tuple(v for v, _ in items)))
                    arguments.append(sx.Argument(None, sx.VectorLiteral(tuple(a.value for _, a in items), span), span))
                    parts = [self._source_text(a.span) for _, a in items]
                    texts.append(None if None in parts else "(" + ", ".join(parts) + ")")
                grouped_values.extend(v for v, _ in named)
                arguments.extend(a for _, a in named)
                texts.extend(self._source_text(a.span) for _, a in named)
                regrouped = sx.Call(node.callee, node.callee_span, tuple(arguments), node.span)
                _, errors = self._bind(entry, regrouped, grouped_values)
                if any(rank == 1 for _, _, rank in errors):
                    continue
                numbers = sum(count for _, _, count in groups)
                if len(groups) == 1:
                    takes = f"a vec{groups[0][2]} for {groups[0][0].name}"
                else:
                    names = [param.name for param, _, _ in groups]
                    takes = f"vectors for {', '.join(names[:-1])} and {names[-1]}"
                call = None if None in texts else f"{node.callee}({', '.join(texts)})"
                if call is None or len(call) > 80:
                    call = "(" + ", ".join(["..."] * groups[0][2]) + ")"
                message = f"{entry.name}() takes {takes}, not {numbers} separate numbers: write {call}"
                _, start, count = groups[0]
                return message, positional[start][1].span.to(positional[start + count - 1][1].span)
        return None

    def _swap_hint(self, node: sx.Call, entries, attempts, values: list[Value],
                   first_dim) -> Optional[tuple[str, Span]]:
        """For two positional arguments given in each other's places, ``translate((0.1, 0, 0),
        sphere(1))``: (one message that says so, the first one's span) where a variant's only
        errors are those two arguments' types and each has the type the other's parameter takes;
        else None."""
        positional = [(v, a) for v, a in zip(values, node.arguments) if a.name is None]
        order = sorted(range(len(entries)), key=lambda index: entries[index].dim != first_dim)
        for index in order:
            entry, (_, errors) = entries[index], attempts[index]
            params = [p for p in entry.params if not p.named_only]
            if len(positional) > len(params) or any(p.type in cat.VARIADIC_TYPES for p in params) \
                    or not errors or any(rank != 0 for _, _, rank in errors):
                continue
            wrong = [i for i, ((value, argument), param) in enumerate(zip(positional, params))
                     if not _has_type(param.type, value)]
            if len(wrong) != 2 or {span for _, span, _ in errors} - {positional[i][1].span for i in wrong}:
                continue
            first, second = wrong
            if not (_has_type(params[first].type, positional[second][0])
                    and _has_type(params[second].type, positional[first][0])):
                continue
            texts = [self._source_text(argument.span) for argument in node.arguments]
            indices = [index for index, argument in enumerate(node.arguments) if argument.name is None]
            message = swapped_arguments(entry.name, entry.signature, params[first].name, params[second].name,
                                        params[first].is_shape, texts, indices[first], indices[second])
            return message, positional[first][1].span
        return None

    def _unknown_argument_names(self, node: sx.Call, entries, signatures) -> list[tuple[str, Span]]:
        """Arguments named after no parameter of any variant, each with the parameter most likely meant."""
        names = list(dict.fromkeys(p.name for entry in entries for p in entry.params))
        found = []
        for argument in node.arguments:
            if argument.name is not None and argument.name not in names:
                meant = parameter_meant(argument.name, names)
                hint = f"; did you mean '{meant}'?" if meant else ""
                found.append((f"{node.callee}() has no parameter '{argument.name}'{hint} (it takes {' or '.join(signatures)})",
                              argument.span))
        return found

    def _source_text(self, span: Span) -> Optional[str]:
        """The text of a one-line span of the file, or None for a span over several lines."""
        if span.line != span.end_line:
            return None
        return self.module.source.line_text(span.line)[span.column - 1:span.end_column - 1]

    def _map_expression(self, node: sx.Expression, dim: int, depth: int) -> Value:
        saved = self.coordinates
        self.coordinates = {name: Coord(axis) for axis, name in enumerate(COORDINATES[:dim])}
        try:
            return self.expression(node, depth)
        finally:
            self.coordinates = saved

    def _fast_call(self, entry: Entry, node: sx.Call, values: list[Value]) -> Optional[Value]:
        """The shape node of a call whose arguments are all positional, bound by the entry's
        :class:`_FastPlan`: what :meth:`_bind` then :meth:`_build` give when they find no
        error. None where the plan does not apply or anything is not the common case (a value
        of another type, one that breaks a constraint, a fold error): then the full binding
        runs and reports."""
        plan = _fast_plan(entry)
        if plan is None or len(values) > len(plan.steps):
            return None
        children: list = []
        arguments: dict = {}
        count = len(values)
        for index, (name, kind, dim, constraint, default, param) in enumerate(plan.steps):
            if index < count:
                value = values[index]
            elif default is None:
                return None  # a required parameter is missing
            else:
                value = default
            if kind is _SHAPE_STEP:
                if type(value) not in _SHAPE_CLASSES or value.dim != dim:
                    return None
                children.append(value)
                continue
            if type(value) is Vec:
                if kind is _NUMBER_STEP or len(value.items) != dim:
                    return None
                components = value.items
            elif type(value) in _NUMBER_CLASSES and kind is not _VECTOR_STEP:
                components = (value,)
            else:
                return None
            if constraint is not None and not _meets(constraint, components):
                if self._value_errors(entry, param, value, node.span):
                    return None
            if kind is _SIZE_STEP and type(value) is not Vec:
                value = Vec((value,) * dim)
            arguments[name] = value
        try:
            prepared = entry.prepare(dict(arguments))
        except FoldError:
            return None
        return ShapeNode(entry, tuple(arguments.items()), tuple(prepared.items()), tuple(children),
                         self._node_span(node.span))

    def _bind(self, entry: Entry, node: sx.Call, values: list[Value]):
        """Match the call's arguments to one variant. Returns (bound, errors).

        Each error is (message, span, rank); rank 0 is a type or value error (the
        arity fits), rank 1 an arity or naming error.
        """
        errors: list[tuple[str, Span, int]] = []
        by_name: dict[str, Value] = {}
        spans: dict[str, Span] = {}
        shape = _entry_shape(entry)
        params = entry.params
        positional_params = shape.positional
        arguments = node.arguments
        if shape.all_positional_plain and len(values) <= len(positional_params) and all(
                a.name is None for a in arguments):
            # Every argument by position, to parameters that take one each (the common call).
            for param, value, argument in zip(positional_params, values, arguments):
                by_name[param.name] = value
                spans[param.name] = argument.span
        else:
            self._bind_arguments(entry, shape, node, values, by_name, spans, errors)
        misnamed = bool(errors)  # a misspelt parameter name: its missing twin is no news
        if len(by_name) < len(params):
            for param in params:
                if param.name not in by_name:
                    if param.required and param.type in cat.VARIADIC_TYPES:
                        needed = param.minimum_count
                        what = "point" if param.type == cat.POINTS2 else "shape"
                        errors.append((f"{entry.name}() needs at least {needed} {what}{'s' if needed != 1 else ''}", node.span, 1))
                    elif param.required and not misnamed:
                        errors.append((f"{entry.name}() is missing argument '{param.name}' ({_short(param.doc)}); it takes {entry.signature}", node.span, 1))
                    elif param.required:
                        continue
                    else:
                        by_name[param.name] = Const(float(param.default))
                        spans[param.name] = node.span
        if not errors:
            for param in params:
                found = self._type_errors(entry, param, by_name[param.name], spans[param.name])
                if found:
                    errors.extend((m, s, 0) for m, s in found)
        return _Bound(entry, by_name, spans), errors

    def _bind_arguments(self, entry: Entry, shape: "_EntryShape", node: sx.Call, values: list[Value],
                        by_name: dict, spans: dict, errors: list) -> None:
        """Positional arguments, then named ones, into ``by_name`` and ``spans``; arity and naming errors."""
        params = entry.params
        positional_params = shape.positional
        positional = [(v, a) for v, a in zip(values, node.arguments) if a.name is None]
        index = 0
        for param in positional_params:
            if index >= len(positional):
                break
            if param.type in cat.VARIADIC_TYPES:
                by_name[param.name] = [v for v, _ in positional[index:]]
                spans[param.name] = [a.span for _, a in positional[index:]]
                index = len(positional)
            else:
                by_name[param.name] = positional[index][0]
                spans[param.name] = positional[index][1].span
                index += 1
        if index < len(positional):
            extra = positional[index][1]
            hint = ""
            named_only = [p.name for p in params if p.named_only]
            if named_only:
                hint = f"; give {', '.join(named_only)} by name, e.g. {named_only[0]}: ..."
            count = len(positional_params)
            errors.append((
                f"too many arguments: {entry.signature} takes {count} positional argument{'s' if count != 1 else ''}, "
                f"got {len(positional)}{hint}",
                extra.span,
                1,
            ))
        for value, argument in zip(values, node.arguments):
            if argument.name is None:
                continue
            param = shape.by_name.get(argument.name)
            if param is None:
                meant = parameter_meant(argument.name, [p.name for p in params])
                hint = f"; did you mean '{meant}'?" if meant else ""
                errors.append((f"{entry.name}() has no parameter '{argument.name}'{hint} (it takes {entry.signature})", argument.span, 1))
                continue
            if param.name in by_name:
                errors.append((f"argument '{param.name}' is given twice: by position and by name", argument.span, 1))
                continue
            by_name[param.name] = [value] if param.type in cat.VARIADIC_TYPES else value
            spans[param.name] = [argument.span] if param.type in cat.VARIADIC_TYPES else argument.span

    def _type_errors(self, entry: Entry, param: Param, value, span) -> list[tuple[str, Span]]:
        kind = param.type
        # The common cases first, without building any message: a shape of the dimension
        # asked for, a number, a vector of the dimension asked for.
        if kind in _SHAPE_KINDS:
            if type(value) in _SHAPE_CLASSES and value.dim == _SHAPE_KINDS[kind]:
                return []
        elif kind == cat.NUMBER:
            if type(value) in _NUMBER_CLASSES:
                return self._value_errors(entry, param, value, span)
        elif kind in _VECTOR_KINDS:
            if type(value) is Vec and len(value.items) == _VECTOR_KINDS[kind]:
                return self._value_errors(entry, param, value, span)
        what = f"argument '{param.name}' of {entry.name}()"
        if kind == cat.POINTS2:
            return self._point_errors(entry, param, value, span)
        if kind in cat.VARIADIC_TYPES:
            dim = cat.SHAPE_TYPES[kind]
            if len(value) < param.minimum_count:
                return [(f"{entry.name}() needs at least {param.minimum_count} shapes, got {len(value)}", entry_span(span))]
            errors = []
            fitting = next((v for v in value if _is_shape(v) and v.dim == dim), None)
            for item, item_span in zip(value, span):
                if not _is_shape(item):
                    hint = ""
                    named = [p.name for p in entry.params if p.named_only]
                    if named and _is_number(item):
                        hint = f"; give {named[0]} by name, e.g. {named[0]}: {getattr(item, 'value', 0.1):g}"
                    errors.append((f"{entry.name}() takes shapes, not a {type_name(item)}{hint}", item_span))
                elif item.dim != dim:
                    other = f" ({_shape_label(fitting)} is {dim}D)" if fitting is not None else ""
                    errors.append((f"{entry.name}() cannot mix 2D and 3D shapes: {_shape_label(item)} is {item.dim}D{other}", item_span))
            return errors
        if kind in (cat.SHAPE2, cat.SHAPE3):
            dim = cat.SHAPE_TYPES[kind]
            if not _is_shape(value):
                return [(f"{what} must be a {dim}D shape, not a {type_name(value)}", span)]
            if value.dim != dim:
                other = OTHER_DIMENSION.get((entry.name, value.dim))
                hint = f"; {other}" if other else ""
                return [(f"{what} must be a {dim}D shape, but {_shape_label(value)} is {value.dim}D{hint}", span)]
            return []
        if kind == cat.NUMBER:
            if not _is_number(value):
                return [(f"{what} must be a number, not a {type_name(value)}", span)]
            return self._value_errors(entry, param, value, span)
        if kind in (cat.VEC2, cat.VEC3, cat.SIZE2, cat.SIZE3, cat.MAP2, cat.MAP3):
            dim = 2 if kind in (cat.VEC2, cat.SIZE2, cat.MAP2) else 3
            if kind in (cat.SIZE2, cat.SIZE3) and _is_number(value):
                return self._value_errors(entry, param, value, span)
            if not isinstance(value, Vec):
                expected = f"a number or a vec{dim}" if kind in (cat.SIZE2, cat.SIZE3) else f"a vec{dim}"
                return [(f"{what} must be {expected}, not a {type_name(value)}", span)]
            if value.dim != dim:
                shape_dims = [p for p in entry.params if p.is_shape]
                context = f" (the shape is {dim}D)" if shape_dims else ""
                expected = f"a number or a vec{dim}" if kind in (cat.SIZE2, cat.SIZE3) else f"a vec{dim}"
                return [(f"{what} must be {expected}{context}, not a vec{value.dim}", span)]
            return self._value_errors(entry, param, value, span)
        raise AssertionError(f"unknown parameter type {kind}")

    def _point_errors(self, entry: Entry, param: Param, value: list, span: list) -> list[tuple[str, Span]]:
        """A point list (polygon): at least ``minimum_count`` points, each a vec2."""
        if len(value) < param.minimum_count:
            return [(f"{entry.name}() needs at least {param.minimum_count} points, got {len(value)}", entry_span(span))]
        errors = []
        for item, item_span in zip(value, span):
            if isinstance(item, Vec) and item.dim == 2:
                continue
            shown = f"a vec{item.dim}" if isinstance(item, Vec) else f"a {type_name(item)}"
            errors.append((f"{entry.name}() takes vec2 points, e.g. (0.1, 0.2), not {shown}", item_span))
        return errors

    def _value_errors(self, entry: Entry, param: Param, value, span) -> list[tuple[str, Span]]:
        constraint = param.constraint
        if constraint is None:
            return []
        components = value.items if isinstance(value, Vec) else (value,)
        constraint = param.constraint
        if constraint in cat.WHOLE_CONSTRAINTS:
            least = cat.WHOLE_CONSTRAINTS[constraint]
            if not all(isinstance(c, Const) for c in components):
                return [(f"{entry.name}() needs {param.name} to be a constant whole number >= {least} "
                         f"({_short(param.doc)}), not a value that changes (with time or a param)", span)]
            numbers = [c.value for c in components]
            if all(n == math.floor(n) and n >= least for n in numbers):
                return []
            shown = f"({', '.join(f'{n:g}' for n in numbers)})" if isinstance(value, Vec) else f"{numbers[0]:g}"
            return [(f"{entry.name}() needs {param.name} to be a whole number >= {least} ({_short(param.doc)}), got {shown}", span)]
        if all(isinstance(c, Const) for c in components):
            ranges = [(c.value, c.value) for c in components]
        elif all(isinstance(c, Const) or scene_params.reads_only_params(c) for c in components):
            ranges = [scene_params.value_range(c) for c in components]  # every slider position must be valid
        else:
            return []
        if constraint == cat.NONNEG and any(lo < 0 for lo, _ in ranges):
            problem, low = ">= 0", min(lo for lo, _ in ranges)
        elif constraint == cat.POSITIVE and any(lo <= 0 for lo, _ in ranges):
            problem, low = "> 0", min(lo for lo, _ in ranges)
        elif constraint == cat.NONZERO and all(lo <= 0 <= hi for lo, hi in ranges):
            problem, low = "to be " + ("a nonzero vector" if isinstance(value, Vec) else "a nonzero number"), None
        else:
            return []
        needs = f"{entry.name}() needs {param.name} {problem} ({_short(param.doc)})"
        if any(lo != hi for lo, hi in ranges):
            reaches = "can be 0" if low is None else f"goes down to {low:g}"
            return [(f"{needs}, but over the ranges of its params it {reaches}", span)]
        numbers = [lo for lo, _ in ranges]
        shown = f"({', '.join(f'{n:g}' for n in numbers)})" if isinstance(value, Vec) else f"{numbers[0]:g}"
        return [(f"{needs}, got {shown}", span)]

    def _build(self, bound: _Bound, node: sx.Call) -> Value:
        entry = bound.entry
        children: list[SceneNode] = []
        arguments: dict = {}
        for param in entry.params:
            value = bound.values[param.name]
            if param.type == cat.POINTS2:
                arguments[param.name] = polygon.flatten(value)
            elif param.type in cat.VARIADIC_TYPES:
                children.extend(value)
            elif param.is_shape:
                children.append(value)
            else:
                if param.type in (cat.SIZE2, cat.SIZE3) and not isinstance(value, Vec):
                    value = Vec.splat(value, 2 if param.type == cat.SIZE2 else 3)
                arguments[param.name] = value
        for distinct in entry.distinct:
            a, b = arguments[distinct.first], arguments[distinct.second]
            if isinstance(a, Vec) and isinstance(b, Vec) and a.is_constant and b.is_constant and a.values() == b.values():
                self.sink.error(distinct.message, bound.spans[distinct.second])
                return INVALID
        try:
            prepared = entry.prepare(dict(arguments))
        except FoldError as error:
            self.sink.error(f"invalid arguments to {entry.name}(): {error}", node.span)
            return INVALID
        return ShapeNode(entry, tuple(arguments.items()), tuple(prepared.items()), tuple(children), self._node_span(node.span))

    def _node_span(self, span: Span) -> Span:
        """The span a shape built here gets: its own, or in an imported file the span of the
        call (or import) in the scene's file that led there, so that the source map, the
        analysis's warnings and every later stage stay in the scene's file."""
        override = self.session.span_override
        return span if override is None else override


_SHAPE_STEP, _NUMBER_STEP, _VECTOR_STEP, _SIZE_STEP = "shape", "number", "vector", "size"


@dataclass(frozen=True)
class _FastPlan:
    """How :meth:`Checker._fast_call` binds an entry's parameters: per parameter, in order,
    (name, step kind, dimension, constraint, default as a Const or None, the Param)."""

    entry: Entry
    steps: tuple


# id(entry) -> its _FastPlan, or (entry, None) where none applies (it holds the entry: an id
# reused by another entry is not taken).
_FAST_PLANS: dict[int, tuple] = {}


def _fast_plan(entry: Entry) -> Optional[_FastPlan]:
    known = _FAST_PLANS.get(id(entry))
    if known is not None and known[0] is entry:
        return known[1]
    plan = None
    if _entry_shape(entry).all_positional_plain and not entry.distinct:
        steps = []
        for param in entry.params:
            kind = param.type
            if kind in _SHAPE_KINDS:
                step = (_SHAPE_STEP, _SHAPE_KINDS[kind])
            elif kind == cat.NUMBER:
                step = (_NUMBER_STEP, 1)
            elif kind in (cat.SIZE2, cat.SIZE3):
                step = (_SIZE_STEP, _VECTOR_KINDS[kind])
            elif kind in _VECTOR_KINDS:
                step = (_VECTOR_STEP, _VECTOR_KINDS[kind])
            else:
                break
            if not param.required and not isinstance(param.default, (int, float)):
                break
            default = None if param.required else Const(float(param.default))
            steps.append((param.name, step[0], step[1], param.constraint, default, param))
        else:
            plan = _FastPlan(entry, tuple(steps))
    _FAST_PLANS[id(entry)] = (entry, plan)
    return plan


def _meets(constraint: str, components) -> bool:
    """Whether constant components surely meet a simple constraint (False: not known here)."""
    if not all(type(c) is Const for c in components):
        return False
    if constraint == cat.NONNEG:
        return all(c.value >= 0.0 for c in components)
    if constraint == cat.POSITIVE:
        return all(c.value > 0.0 for c in components)
    if constraint == cat.NONZERO:
        return any(c.value != 0.0 for c in components)
    return False


def _takes_other_dimension(entry: Entry, given_dims: set[int]) -> bool:
    """Whether every shape parameter of the entry takes one dimension, and a shape given has another."""
    dims = _entry_shape(entry).shape_dims
    return len(dims) == 1 and not given_dims <= dims


# The statements that declare names, each with its check (Checker._declaration).
_DECLARATION_CHECKS = {sx.Let: Checker._let, sx.ParamStatement: Checker._param, sx.Def: Checker._def,
                       sx.Import: Checker._import}


@dataclass(frozen=True)
class _EntryShape:
    """What binding a call reads of an entry's parameters, computed once per entry."""

    entry: Entry
    positional: tuple[Param, ...]  # the parameters that may be given by position
    by_name: dict  # parameter name -> the first parameter of that name
    shape_dims: frozenset  # the dimensions of its shape parameters
    all_positional_plain: bool  # no parameter is named-only or variadic


# id(entry) -> its _EntryShape (which holds the entry: an id reused by another entry is not taken).
_ENTRY_SHAPES: dict[int, _EntryShape] = {}


def _entry_shape(entry: Entry) -> _EntryShape:
    known = _ENTRY_SHAPES.get(id(entry))
    if known is not None and known.entry is entry:
        return known
    params = entry.params
    by_name: dict = {}
    for param in params:
        by_name.setdefault(param.name, param)
    shape = _EntryShape(
        entry,
        tuple(p for p in params if not p.named_only),
        by_name,
        frozenset(cat.SHAPE_TYPES[p.type] for p in params if p.is_shape),
        not any(p.named_only or p.type in cat.VARIADIC_TYPES for p in params),
    )
    _ENTRY_SHAPES[id(entry)] = shape
    return shape


@functools.lru_cache(maxsize=None)
def _map_parameters(callee: str) -> tuple[frozenset, frozenset]:
    """(names, positions) of the parameters of the callee's variants that take a map (deform's)."""
    entries = cat.variants(callee)
    names = frozenset(p.name for e in entries for p in e.params if p.type in cat.MAP_TYPES)
    positions = frozenset(i for e in entries for i, p in enumerate(e.params) if p.type in cat.MAP_TYPES)
    return names, positions


def _short(doc: str) -> str:
    """A parameter's doc without its parenthesized remarks, to quote inside a message."""
    return doc.split(" (")[0]


_VECTOR_DIMS = {cat.VEC2: 2, cat.VEC3: 3, cat.SIZE2: 2, cat.SIZE3: 3}


def _grouping_plans(params: list[Param], positional: list, index: int):
    """Ways to read the positional arguments from ``index`` on as the parameters ``params``, each
    vector parameter taking one argument or its components as consecutive numbers.

    Yields lists of (param, first argument index, argument count). Variadic parameters
    end the search: their arity fits any count.
    """
    if not params or index == len(positional):
        if index == len(positional):
            yield []
        return
    param, rest = params[0], params[1:]
    if param.type in cat.VARIADIC_TYPES:
        return
    counts = [1]
    dim = _VECTOR_DIMS.get(param.type)
    if dim is not None:
        counts.append(dim)
    for count in counts:
        items = positional[index:index + count]
        if len(items) < count or (count > 1 and not all(_is_number(v) for v, _ in items)):
            continue
        for plan in _grouping_plans(rest, positional, index + count):
            yield [(param, index, count), *plan]


def entry_span(span) -> Span:
    if isinstance(span, list):
        return span[0].to(span[-1]) if span else Span(1, 1, 1, 2)
    return span


# Syntax node class -> the Checker method that checks it (``_`` + the class's name), filled as
# node classes are met: one dictionary look-up per expression instead of building the name.
_DISPATCH: dict[type, object] = {}


def check(module: sx.Module, sink: Optional[DiagnosticSink] = None,
          params: scene_params.ParamMode = scene_params.CONSTANT, dependencies: Optional[list] = None,
          missing: Optional[list] = None) -> Scene:
    """Check a parsed module; raise :class:`CompileError` listing every error found.
    ``params``: the params as constants (their values, or those given) or over their ranges.
    ``dependencies``, when given, gets the paths of the files the module imports (those not
    in it already), also when checking fails: what a watcher of the scene must watch;
    ``missing`` those of the files its imports name that do not exist (to watch for)."""
    start = len(sink.items) if sink is not None else 0
    checker = Checker(module, sink, params)
    try:
        scene = checker.check()
        if checker.materials:
            clash = check_settings.ids_besides_names(scene.root) & set(checker.materials.values())
            if clash:
                # A named material took an id that parts of the scene have otherwise (0, of an
                # untagged part, or a computed '@ id k'), so they would share its colour: check
                # again with those ids kept from the named materials.
                if sink is not None:
                    del sink.items[start:]
                avoid = frozenset(check_settings.ids_besides_names(scene.root))
                checker = Checker(module, sink, params, avoid_ids=avoid)
                scene = checker.check()
        return scene
    finally:
        _files_read(checker, dependencies, missing)


def _files_read(checker: "Checker", dependencies: Optional[list], missing: Optional[list]) -> None:
    imports = checker.session.imports
    for found, into in ((imports.files, dependencies), (imports.missing, missing)):
        if into is not None:
            into.extend(f for f in found if f not in into)


def with_checker_errors(failure: SyntaxErrors, dependencies: Optional[list] = None,
                        missing: Optional[list] = None) -> list[Diagnostic]:
    """The syntax errors and the checker's errors in the statements recovered around them,
    in file order; warnings are left out (a name used only in a broken statement is not unused).

    A checker's error whose span holds a place the recovery patched repeats that syntax
    error (``box(size=0.2)`` read as ``box(size:0.2)``: no parameter 'size'), and is dropped.
    """
    if failure.recovered is None:
        return list(failure.diagnostics)
    sink = DiagnosticSink()
    # Over the params' ranges, as a file with params is checked first (sdflang.compiler.front_end).
    mode = scene_params.OVER_RANGES if scene_params.declares_params(failure.recovered) else scene_params.CONSTANT
    checker = Checker(failure.recovered, sink, mode)
    try:
        checker.check_statements()
    except CompileError:  # an expression nested too deeply stops the checker
        pass
    _files_read(checker, dependencies, missing)
    errors = [
        d for d in sink.items
        if d.severity == ERROR and (d.source is not None or not any(_holds(d.span, patched) for patched in failure.patched))
    ]
    return sorted([*failure.diagnostics, *errors], key=lambda d: (d.source is not None, d.span.line, d.span.column))


def _holds(span: Span, point: Span) -> bool:
    return (span.line, span.column) <= (point.line, point.column) < (span.end_line, span.end_column)
