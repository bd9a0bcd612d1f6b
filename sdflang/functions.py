"""Functions of the language: ``def NAME(PARAMETERS) = BODY``, inlined at each call.

A call binds its arguments to the parameters as a catalogue call does (positional ones
first, then ``name: value``), checks each argument against its parameter's type (stated,
``r: number``, or the type of its default, ``k = 0.1``), and then the checker checks the
body with the parameters bound to the argument values. The call's value is the body's
value: the scene IR holds the inlined body, so the analysis sees every call site with
its own arguments and the GLSL is what the same scene written out by hand gives.

This module holds what needs no checker: the parameter types, the binding of arguments,
the signature shown in messages, and the search for recursion in a file's definitions
(a function may call any function of its file, so cycles are found before any call).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterator, Optional

from . import syntax as sx
from .hints import parameter_meant, swapped_arguments
from .scene import Material, ShapeNode
from .source import Span
from .values import INVALID, Value, is_number, type_name
from .expr import Vec

# A parameter's stated type: what ``def f(r: TYPE)`` accepts.
PARAMETER_TYPES = {
    "number": "a number",
    "vec2": "a vec2",
    "vec3": "a vec3",
    "shape": "a shape",
    "shape2": "a 2D shape",
    "shape3": "a 3D shape",
}


def fits(kind: str, value) -> bool:
    """Whether a checked value has the parameter type ``kind``."""
    if kind == "number":
        return is_number(value)
    if kind in ("vec2", "vec3"):
        return isinstance(value, Vec) and value.dim == int(kind[-1])
    if not isinstance(value, (ShapeNode, Material)):
        return False
    return kind == "shape" or value.dim == int(kind[-1])


def type_of(value) -> Optional[str]:
    """The parameter type a default value gives its parameter (a shape's dimension included)."""
    if is_number(value):
        return "number"
    if isinstance(value, Vec):
        return f"vec{value.dim}"
    if isinstance(value, (ShapeNode, Material)):
        return f"shape{value.dim}"
    return None


@dataclass(eq=False)
class Function:
    """A checked ``def``: its syntax, the checker of the file that defines it, what its body
    may see and what its parameters take."""

    definition: sx.Def
    owner: object  # the check.Checker of the file that defines it
    visible: int  # the body sees the let bindings bound before the def: the first ``visible``
    kinds: dict[str, Optional[str]]  # parameter -> stated or inferred type (None: any)
    defaults: dict[str, Value]  # parameter -> default value (INVALID for one with an error)
    broken: bool = False  # its error is reported at the definition: calls give INVALID quietly
    used: bool = False
    calls: dict = field(default_factory=dict)  # the instantiations, see check.Checker.instantiate

    @property
    def name(self) -> str:
        return self.definition.name

    def signature(self, shown_name: Optional[str] = None) -> str:
        """``ball(r, k: number = 0.1)``, as messages show it."""
        parts = []
        for parameter in self.definition.parameters:
            text = parameter.name
            if parameter.type_name is not None:
                text += f": {parameter.type_name}"
            if parameter.default is not None:
                text += " = ..." if parameter.name not in self.defaults else f" = {_shown(self.defaults[parameter.name])}"
            parts.append(text)
        return f"{shown_name or self.name}({', '.join(parts)})"


def _shown(value) -> str:
    from .expr import Const

    if isinstance(value, Const):
        return f"{value.value:g}"
    if isinstance(value, Vec) and value.is_constant:
        return "(" + ", ".join(f"{v:g}" for v in value.values()) + ")"
    return "..."


def bind(function: Function, call, values: list, shown_name: str,
         defined_in: str = "", text_of=None) -> tuple[dict, list[tuple[str, Span]]]:
    """Match a call's arguments (``call.arguments`` with their checked ``values``) to the
    function's parameters: (parameter -> value in parameter order, errors as (message, span)).
    An argument of the wrong type is located at the call, and its message names where the
    parameter is declared (``defined_in``: ``"lib.sdf:"`` for a def of another file); two
    positional arguments in each other's places are one error (``text_of``: a span's source
    text or None, for the call to write)."""
    parameters = function.definition.parameters
    names = [p.name for p in parameters]
    bound: dict[str, Value] = {}
    spans: dict[str, Span] = {}
    errors: list[tuple[str, Span]] = []
    positional = [(v, a) for v, a in zip(values, call.arguments) if a.name is None]
    if len(positional) > len(parameters):
        count = len(parameters)
        errors.append((
            f"too many arguments: {function.signature(shown_name)} takes {count} argument{'s' if count != 1 else ''}, "
            f"got {len(positional)}",
            positional[count][1].span,
        ))
    for parameter, (value, argument) in zip(parameters, positional):
        bound[parameter.name] = value
        spans[parameter.name] = argument.span
    for value, argument in zip(values, call.arguments):
        if argument.name is None:
            continue
        if argument.name not in names:
            meant = parameter_meant(argument.name, names)
            hint = f"; did you mean '{meant}'?" if meant else ""
            errors.append((f"{shown_name}() has no parameter '{argument.name}'{hint} (it takes {function.signature(shown_name)})",
                           argument.span))
            continue
        if argument.name in bound:
            errors.append((f"argument '{argument.name}' is given twice", argument.span))
            continue
        bound[argument.name] = value
        spans[argument.name] = argument.span
    misnamed = bool(errors)
    for parameter in parameters:
        if parameter.name in bound:
            continue
        if parameter.name in function.defaults:
            bound[parameter.name] = function.defaults[parameter.name]
        elif parameter.default is None and not misnamed:
            errors.append((f"{shown_name}() is missing argument '{parameter.name}'; it takes {function.signature(shown_name)}",
                           call.span))
    if errors:
        return bound, errors
    for parameter in parameters:
        kind = function.kinds.get(parameter.name)
        value = bound.get(parameter.name, INVALID)
        if kind is None or value is INVALID or parameter.name not in spans or fits(kind, value):
            continue
        stated = "" if parameter.type_name is not None else " (the type of its default)"
        declared = parameter.name_span
        errors.append((
            f"argument '{parameter.name}' of {shown_name}() must be {PARAMETER_TYPES[kind]}{stated}, not a "
            f"{type_name(value)} (the parameter of def {function.name} at {defined_in}{declared.line}:{declared.column})",
            spans[parameter.name],
        ))
    swapped = _swapped(function, parameters, positional, errors, shown_name, call, text_of)
    return {p.name: bound.get(p.name, INVALID) for p in parameters}, swapped or errors


def _swapped(function: Function, parameters, positional, errors, shown_name: str, call,
             text_of) -> Optional[list[tuple[str, Span]]]:
    """For two positional arguments of types each of the other's parameter (``move((1, 0, 0),
    sphere(1))`` for ``move(s: shape3, v: vec3)``), the one error that says so; else None."""
    if len(errors) != 2:
        return None
    wrong = [i for i, ((_, argument), _) in enumerate(zip(positional, parameters))
             if argument.span in {span for _, span in errors}]
    if len(wrong) != 2:
        return None
    first, second = wrong
    kinds = [function.kinds.get(parameters[i].name) for i in wrong]
    if None in kinds or not (fits(kinds[0], positional[second][0]) and fits(kinds[1], positional[first][0])):
        return None
    texts = [text_of(a.span) if text_of else None for a in call.arguments]
    indices = [index for index, a in enumerate(call.arguments) if a.name is None]
    message = swapped_arguments(shown_name, function.signature(shown_name), parameters[first].name,
                                parameters[second].name, kinds[0].startswith("shape"), texts,
                                indices[first], indices[second])
    return [(message, positional[first][1].span)]


# --- walking the syntax of a body ---------------------------------------------------------


def _children(node) -> tuple:
    if isinstance(node, (sx.Number, sx.Name, sx.Broken)):
        return ()
    if isinstance(node, sx.VectorLiteral):
        return node.items
    if isinstance(node, sx.Unary):
        return (node.operand,)
    if isinstance(node, sx.Binary):
        return (node.left, node.right)
    if isinstance(node, (sx.Call, sx.MemberCall)):
        values = tuple(a.value for a in node.arguments)
        return (node.target, *values) if isinstance(node, sx.MemberCall) else values
    if isinstance(node, sx.Member):
        return (node.target,)
    if isinstance(node, sx.TagId):
        return (node.shape, node.material_id)
    if isinstance(node, sx.TagMaterial):
        return (node.shape,)
    raise AssertionError(f"unknown syntax node {type(node).__name__}")


def walk(expression) -> Iterator:
    """Every node of an expression's syntax, parents first (iteratively)."""
    stack = [expression]
    while stack:
        node = stack.pop()
        yield node
        stack.extend(reversed(_children(node)))


def called_names(expression) -> list[tuple[str, Span]]:
    """The names called (``NAME(...)``, not ``s.NAME(...)``) in an expression, in order."""
    return [(node.callee, node.callee_span) for node in walk(expression) if isinstance(node, sx.Call)]


def recursion_cycles(definitions: dict[str, sx.Def]) -> list[list[str]]:
    """The cycles of calls among a file's definitions, each as the chain of names from its
    first definition in file order back to it (``[a, b, a]``); a function calling itself is
    ``[f, f]``. Each definition is in at most one reported cycle."""
    graph = {name: [callee for callee, _ in called_names(d.body) if callee in definitions]
             for name, d in definitions.items()}
    in_cycle: set[str] = set()
    cycles = []
    for start in definitions:  # file order
        if start in in_cycle:
            continue
        path = _path_back(graph, start)
        if path is not None and not in_cycle.intersection(path):
            cycles.append(path)
            in_cycle.update(path)
    return cycles


def _path_back(graph: dict[str, list[str]], start: str) -> Optional[list[str]]:
    """The shortest chain of calls from ``start`` back to itself, or None (breadth first)."""
    previous: dict[str, str] = {}
    frontier = [start]
    while frontier:
        following = []
        for name in frontier:
            for callee in dict.fromkeys(graph[name]):
                if callee == start:
                    chain = [name]
                    while chain[-1] != start:
                        chain.append(previous[chain[-1]])
                    return [start, *reversed(chain[:-1]), start] if name != start else [start, start]
                if callee not in previous:
                    previous[callee] = name
                    following.append(callee)
        frontier = following
    return None


def describe_cycle(cycle: list[str]) -> str:
    """'ball calls itself' or 'a calls b, which calls a (a -> b -> a)'."""
    if len(cycle) == 2:
        return f"'{cycle[0]}' calls itself"
    steps = f"'{cycle[0]}' calls '{cycle[1]}'" + "".join(f", which calls '{name}'" for name in cycle[2:])
    return f"{steps} ({' -> '.join(cycle)})"
