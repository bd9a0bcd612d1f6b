"""What an editor asks about a scene file, answered from the compiler's own products.

The language server (:mod:`sdflang.lsp`) is a thin protocol layer over this module, which
knows nothing of the protocol: positions are the compiler's (lines and columns from 1,
counted in characters, as in :class:`sdflang.source.Span`), and answers are small frozen
dataclasses. Everything comes from the library seam and the tables that define the
language:

* diagnostics: :func:`sdflang.library.check_source`, the very list ``sdflang check --json``
  prints (warnings included);
* hover: a call's signature and the first sentence of its doc from the catalogue
  (:mod:`sdflang.catalogue`, the settings of :mod:`sdflang.options`, the math functions),
  and for a shape its exactness class inside and outside, its Lipschitz bound L and its
  bounding box, read from the same report's analysis as ``check --json`` (the same
  rounding);
* completion, signature help: the catalogue's entries and parameters, the settings
  statements and their options, and the names the file binds before the cursor;
* definition, references, symbols: the syntax tree (:func:`sdflang.parse.parse_source`;
  for a file with syntax errors, the statements the parser recovered);
* formatting: :func:`sdflang.library.format_text`.

A binding is any statement with ``name`` and ``name_span`` (``let``, and the language's
other binding statements), so a new kind of binding is found without a change here.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cached_property
from typing import Optional

from . import catalogue as cat
from . import syntax as sx
from .check import CONSTANTS, COORDINATES
from .correction_words import node_words
from .diagnostics import CompileError, Diagnostic
from .docs import CONSTANT_DOCS, default_text, range_text, type_name
from .expr import FUNCTIONS
from .fmt import format_module
from .imports import decode, resolve_path
from .library import Report, check_source, format_text
from .options import CONSTRUCTORS, LIGHT_KINDS, Option
from .parse import SyntaxErrors, parse_source
from .source import SourceFile, Span

SETTING_CALLS = ("camera", "marcher", "look")


# --- a checked document ----------------------------------------------------------------------------


@dataclass(frozen=True)
class ImportedFile:
    """A file the document imports (read from disk, as the compiler reads it) and its syntax
    tree (what the parser recovered, if it has syntax errors)."""

    statement: sx.Import
    source: SourceFile
    module: sx.Module

    @property
    def alias(self) -> Optional[str]:
        return self.statement.alias


@dataclass(frozen=True)
class Document:
    """One version of a file: its check report, its syntax tree (None if nothing parsed) and
    the files its imports name (those that can be read and parsed)."""

    source: SourceFile
    report: Report
    module: Optional[sx.Module]
    imported: tuple[ImportedFile, ...] = ()

    @property
    def diagnostics(self) -> tuple[Diagnostic, ...]:
        return self.report.diagnostics

    def analysed_nodes(self) -> dict[tuple[int, int], list[dict]]:
        """``check --json``'s analysed nodes by (line, column) of their call, each with ``marcher``:
        what the generated code does with its distances, in words (:mod:`sdflang.correction_words`)."""
        found: dict[tuple[int, int], list[dict]] = {}
        for node, words in zip(self.report.to_json()["nodes"], self._marcher_words):
            found.setdefault((node["line"], node["column"]), []).append(dict(node, marcher=tuple(words)))
        return found

    @cached_property
    def _marcher_words(self) -> list[list[str]]:
        return node_words(self.report.analysis) if self.report.analysis is not None else []


def _parsed(source: SourceFile) -> Optional[sx.Module]:
    try:
        return parse_source(source)
    except SyntaxErrors as failure:
        return failure.recovered
    except CompileError:
        return None


def open_document(text: str, filename: str = "<input>") -> Document:
    report = check_source(text, filename)
    source = report.source
    module = _parsed(source)
    return Document(source, report, module, _imported_files(source, module))


def _imported_files(source: SourceFile, module: Optional[sx.Module]) -> tuple[ImportedFile, ...]:
    """The files the module's imports name, each parsed; one that cannot be read is left out
    (the check reports it)."""
    if module is None:
        return ()
    found = []
    for statement in module.statements:
        if not isinstance(statement, sx.Import) or not statement.path:
            continue
        path = resolve_path(source, statement.path)
        try:
            with open(path, "rb") as handle:
                imported_source, _ = decode(handle.read(), path)
        except OSError:
            continue
        imported_module = _parsed(imported_source)
        if imported_module is not None:
            found.append(ImportedFile(statement, imported_source, imported_module))
    return tuple(found)


# --- walking the tree ----------------------------------------------------------------------------


def walk(module: sx.Module):
    """Every node of the module, parents before children (no recursion)."""
    stack = list(reversed(module.statements))
    while stack:
        node = stack.pop()
        yield node
        stack.extend(reversed(sx.children(node)))


def _inside(span: Span, line: int, column: int) -> bool:
    """Whether the position is in the span or just after its end (where a cursor after a word is)."""
    return (span.line, span.column) <= (line, column) <= (span.end_line, span.end_column)


def path_at(module: sx.Module, line: int, column: int) -> list:
    """The nodes around a position, outermost first."""
    path: list = []
    candidates = list(module.statements)
    while True:
        inner = next((n for n in candidates if hasattr(n, "span") and _inside(n.span, line, column)), None)
        if inner is None:
            return path
        path.append(inner)
        candidates = sx.children(inner)


def bindings(module: sx.Module) -> list:
    """The statements that bind a name (``let`` and the like), in file order."""
    return [s for s in module.statements if isinstance(getattr(s, "name", None), str) and hasattr(s, "name_span")]


def binding_keyword(statement) -> str:
    """The keyword of a binding statement: ``Let`` -> let, ``ParamStatement`` -> param."""
    return type(statement).__name__.removesuffix("Statement").lower()


def materials(module: sx.Module) -> list[sx.MaterialStatement]:
    return [s for s in module.statements if isinstance(s, sx.MaterialStatement) and isinstance(s.label, sx.Name)]


# --- what is at a position -------------------------------------------------------------------------


@dataclass(frozen=True)
class Symbol:
    """A name under the cursor: what kind of name and where it is written."""

    name: str
    span: Span
    kind: str  # "call", "name", "binding", "material", "argument", "member", "member_call"
    node: object
    path: tuple = ()  # the nodes around it, outermost first (to find the defs it is inside)


def _alias_target(node) -> Optional[str]:
    """The name before the dot of ``s.ball(...)`` or ``s.radius``, if it is a plain name."""
    return node.target.name if isinstance(node.target, sx.Name) else None


def symbol_at(module: sx.Module, line: int, column: int) -> Optional[Symbol]:
    path = tuple(path_at(module, line, column))
    for node in reversed(path):
        if isinstance(node, sx.Call) and _inside(node.callee_span, line, column):
            return Symbol(node.callee, node.callee_span, "call", node, path)
        if isinstance(node, sx.MemberCall) and _inside(node.callee_span, line, column):
            return Symbol(node.callee, node.callee_span, "member_call", node, path)
        if isinstance(node, sx.Member) and _inside(node.name_span, line, column):
            return Symbol(node.name, node.name_span, "member", node, path)
        if isinstance(node, sx.SettingStatement) and _inside(node.keyword_span, line, column):
            return Symbol(node.keyword, node.keyword_span, "call", node, path)
        if isinstance(node, sx.Name):
            return Symbol(node.name, node.span, "name", node, path)
        if isinstance(node, sx.TagMaterial) and _inside(node.material_span, line, column):
            return Symbol(node.material, node.material_span, "material", node, path)
        if isinstance(node, sx.MaterialStatement) and isinstance(node.label, sx.Name) and _inside(node.label.span, line, column):
            return Symbol(node.label.name, node.label.span, "material", node, path)
        if isinstance(node, sx.Import) and node.alias_span is not None and _inside(node.alias_span, line, column):
            return Symbol(node.alias, node.alias_span, "binding", node, path)
        if hasattr(node, "name_span") and isinstance(getattr(node, "name", None), str) and _inside(node.name_span, line, column):
            return Symbol(node.name, node.name_span, "binding", node, path)
        if isinstance(node, sx.Argument) and node.name is not None:
            name_end = Span(node.span.line, node.span.column, node.span.line, node.span.column + len(node.name))
            if _inside(name_end, line, column):
                return Symbol(node.name, name_end, "argument", node, path)
    return None


def _enclosing_call(module: sx.Module, argument: sx.Argument):
    for node in walk(module):
        if isinstance(node, (sx.Call, sx.MemberCall, sx.SettingStatement)) and any(a is argument for a in node.arguments):
            return node
    return None


def _callee_of(node) -> str:
    return node.keyword if isinstance(node, sx.SettingStatement) else node.callee


# --- what a name means ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Place:
    """A span in a file: the open document's or one it imports (``source`` says which)."""

    source: SourceFile
    span: Span


@dataclass(frozen=True)
class Bound:
    """What a name is bound to: a statement of the open file or of a file it imports (a
    ``let``, ``param``, ``def``, an import's alias), or a parameter of the def around it."""

    node: object
    source: SourceFile
    imported: Optional[ImportedFile] = None  # the import it is reached through; None: the open file
    owner: Optional[sx.Def] = None  # the def whose parameter it is

    @property
    def place(self) -> Place:
        span = self.node.alias_span if isinstance(self.node, sx.Import) else self.node.name_span
        return Place(self.source, span)

    @property
    def is_function(self) -> bool:
        return isinstance(self.node, sx.Def)


def _defs_around(path) -> list[sx.Def]:
    """The defs whose body holds the position, innermost first."""
    return [node for node in reversed(path) if isinstance(node, sx.Def)]


def _bound_in(module: sx.Module, name: str, function: bool) -> Optional[sx.Def]:
    found = [b for b in bindings(module) if b.name == name and (not function or isinstance(b, sx.Def))]
    return found[0] if found else None


def _import_of(document: Document, alias: Optional[str]) -> Optional[ImportedFile]:
    return next((f for f in document.imported if alias is not None and f.alias == alias), None)


def resolve(document: Document, symbol: Symbol) -> Optional[Bound]:
    """The binding the name at ``symbol`` refers to, as the checker resolves it: a parameter
    of a def around it, a binding of the file, an import's alias, a binding of a file imported
    without ``as``; ``s.NAME`` is a binding of the file imported as ``s``."""
    module = document.module
    if symbol.kind == "binding":
        owner = next((d for d in _defs_around(symbol.path) if any(p is symbol.node for p in d.parameters)), None)
        return Bound(symbol.node, document.source, owner=owner)
    if symbol.kind in ("member", "member_call"):
        imported = _import_of(document, _alias_target(symbol.node))
        if imported is None:
            return None
        node = _bound_in(imported.module, symbol.name, symbol.kind == "member_call")
        return Bound(node, imported.source, imported) if node is not None else None
    if symbol.kind not in ("name", "call"):
        return None
    function = symbol.kind == "call"
    if not function:
        for definition_ in _defs_around(symbol.path):
            parameter = next((p for p in definition_.parameters if p.name == symbol.name), None)
            if parameter is not None:
                return Bound(parameter, document.source, owner=definition_)
    node = _bound_in(module, symbol.name, function)
    if node is not None:
        return Bound(node, document.source)
    aliased = _import_of(document, symbol.name)
    if aliased is not None and not function:
        return Bound(aliased.statement, document.source)
    for imported in document.imported:
        if imported.alias is None:
            node = _bound_in(imported.module, symbol.name, function)
            if node is not None:
                return Bound(node, imported.source, imported)
    return None


# --- definitions and references --------------------------------------------------------------------


def definition(document: Document, line: int, column: int) -> Optional[Place]:
    """Where the name at the position is bound: its ``let`` (or other binding), its def's
    parameter, its material, or a binding in a file the document imports."""
    module = document.module
    if module is None:
        return None
    symbol = symbol_at(module, line, column)
    if symbol is None:
        return None
    if symbol.kind == "material":
        found = [m.label.span for m in materials(module) if m.label.name == symbol.name]
        return Place(document.source, found[0]) if found else None
    bound = resolve(document, symbol)
    return bound.place if bound is not None else None


def _uses_in(module: sx.Module, name: str, function: bool, within=None) -> list[Span]:
    """Where ``name`` is used in ``module`` (or only in the expression ``within``) as the
    file's own binding: plain names (and calls, for a def), not those a def's parameter of
    the same name hides."""
    found = []
    stack = [(node, False) for node in reversed(module.statements if within is None else (within,))]
    while stack:
        node, hidden = stack.pop()
        if isinstance(node, sx.Def):
            hidden = hidden or (not function and any(p.name == name for p in node.parameters))
        if not hidden:
            if isinstance(node, sx.Name) and node.name == name:
                found.append(node.span)
            elif function and isinstance(node, sx.Call) and node.callee == name:
                found.append(node.callee_span)
        stack.extend((child, hidden) for child in reversed(sx.children(node)))
    return found


def _member_uses(module: sx.Module, alias: str, name: str, function: bool) -> list[Span]:
    kind = sx.MemberCall if function else sx.Member
    return [n.callee_span if function else n.name_span for n in walk(module)
            if isinstance(n, kind) and _alias_target(n) == alias and (n.callee if function else n.name) == name]


def references(document: Document, line: int, column: int, include_declaration: bool = True) -> list[Place]:
    """Every place the name at the position is written (its binding first, if asked): in the
    open document and, for a name a file it imports binds, in that file."""
    module = document.module
    if module is None:
        return []
    symbol = symbol_at(module, line, column)
    if symbol is None:
        return []
    here = document.source
    if symbol.kind == "material":
        out = [Place(here, m.label.span) for m in materials(module) if m.label.name == symbol.name] if include_declaration else []
        return out + [Place(here, n.material_span) for n in walk(module)
                      if isinstance(n, sx.TagMaterial) and n.material == symbol.name]
    bound = resolve(document, symbol)
    if bound is None:
        return []
    out = [bound.place] if include_declaration else []
    name = bound.node.alias if isinstance(bound.node, sx.Import) else bound.node.name
    function = bound.is_function
    if bound.owner is not None:  # a def's parameter: its uses in that def's body
        return out + [Place(here, span) for span in _uses_in(module, name, False, bound.owner.body)]
    if bound.imported is None:
        return out + [Place(here, span) for span in _uses_in(module, name, function)]
    imported = bound.imported
    out += [Place(imported.source, span) for span in _uses_in(imported.module, name, function)]
    if imported.alias is not None:
        return out + [Place(here, span) for span in _member_uses(module, imported.alias, name, function)]
    return out + [Place(here, span) for span in _uses_in(module, name, function)]


# --- document symbols ------------------------------------------------------------------------------


@dataclass(frozen=True)
class OutlineItem:
    name: str
    detail: str
    kind: str  # "binding", "function", "import", "material", "light", "setting", "scene"
    span: Span
    name_span: Span


def outline(document: Document) -> list[OutlineItem]:
    module = document.module
    if module is None:
        return []
    items = []
    for statement in module.statements:
        if isinstance(statement, sx.MaterialStatement):
            label = statement.label
            name = label.name if isinstance(label, sx.Name) else f"material {label.text}"
            items.append(OutlineItem(name, "material", "material", statement.span, label.span))
        elif isinstance(statement, sx.LightStatement):
            value = statement.value
            kind = value.callee if isinstance(value, sx.Call) else "light"
            where = value.callee_span if isinstance(value, sx.Call) else statement.span
            items.append(OutlineItem(f"light {kind}", "light", "light", statement.span, where))
        elif isinstance(statement, sx.SettingStatement):
            items.append(OutlineItem(statement.keyword, "settings", "setting", statement.span, statement.keyword_span))
        elif isinstance(statement, sx.Def):
            items.append(OutlineItem(statement.name, _def_signature(statement), "function", statement.span,
                                     statement.name_span))
        elif isinstance(statement, sx.Import):
            name = statement.alias if statement.alias is not None else f'"{statement.path}"'
            items.append(OutlineItem(name, f'import "{statement.path}"', "import", statement.span,
                                     statement.alias_span or statement.path_span))
        elif isinstance(statement, sx.SceneStatement):
            expression = statement.expression
            name = expression.callee if isinstance(expression, sx.Call) else "scene"
            items.append(OutlineItem(name, "the scene", "scene", statement.span,
                                     expression.callee_span if isinstance(expression, sx.Call) else statement.span))
        elif isinstance(getattr(statement, "name", None), str) and hasattr(statement, "name_span"):
            items.append(OutlineItem(statement.name, binding_keyword(statement), "binding", statement.span,
                                     statement.name_span))
    return items


# --- hover -----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class HoverText:
    markdown: str
    span: Span


def first_sentence(text: str) -> str:
    text = " ".join(text.split())
    match = re.match(r"(.+?[.!?])(\s|$)", text)
    return match[1] if match else text


def _param_line(param: cat.Param) -> str:
    parts = [f"`{param.name}`: {type_name(param)}"]
    if not param.required:
        parts.append(f"default {default_text(param)}")
    limits = range_text(param)
    if limits and limits != "any":
        parts.append(limits)
    return ", ".join(parts) + f": {param.doc}"


def _option_line(option: Option) -> str:
    text = f"`{option.name}`: {option.doc}"
    if option.symbols:
        text += f" ({' | '.join(option.symbols)})"
    return text


def _analysis_lines(nodes: list[dict]) -> list[str]:
    """Exactness, L and box of an analysed node, as ``check --json`` reports them."""
    lines = []
    distinct: dict[tuple, dict] = {}
    for node in nodes:
        key = (node["exactness"]["inside"], node["exactness"]["outside"], node["lipschitz"], str(node["bbox"]),
               node.get("marcher", ()))
        distinct.setdefault(key, node)
    for (inside, outside, lipschitz, _, _), node in distinct.items():
        lines.append(f"exactness: inside {inside}, outside {outside}")
        lines.append(f"Lipschitz bound: L = {_json_number(lipschitz)}")
        lines.append(f"box: {_box_text(node['bbox'])}")
        lines.extend(node.get("marcher", ()))
    if len(nodes) > 1 and len(distinct) > 1:
        lines.insert(0, f"used {len(nodes)} times:")
    return lines


def _json_number(value) -> str:
    """A number of ``check --json`` (rounded there to 6 decimals) as it reads there, without
    trailing zeros; None is an unbounded L."""
    if value is None:
        return "unbounded"
    return f"{value:.6f}".rstrip("0").rstrip(".")


def _box_text(box) -> str:
    """``check --json``'s box (None: empty; a None side: unbounded) in words."""
    if box is None:
        return "empty"
    low, high = box
    lows = ", ".join("-inf" if v is None else _number(v) for v in low)
    highs = ", ".join("inf" if v is None else _number(v) for v in high)
    return f"({lows}) to ({highs})"


def _number(value) -> str:
    return f"{value:g}" if abs(value) >= 1e-4 or value == 0 else f"{value:.6g}"


def _entry_markdown(entries: tuple[cat.Entry, ...], analysed: list[dict]) -> list[str]:
    lines = []
    for entry in entries:
        lines.append(f"```sdflang\n{entry.signature}\n```")
        lines.append(f"{entry.dim}D {entry.kind}: {first_sentence(entry.doc)}")
    entry = entries[-1]
    if entry.params:
        lines.append("\n".join(f"- {_param_line(p)}" for p in entry.params))
    return lines


def hover(document: Document, line: int, column: int) -> Optional[HoverText]:
    module = document.module
    if module is None:
        return None
    symbol = symbol_at(module, line, column)
    if symbol is None:
        return None
    parts: list[str] = []
    bound = resolve(document, symbol) if symbol.kind in ("call", "name", "binding", "member", "member_call") else None
    if bound is not None:
        parts = _bound_hover(document, symbol, bound)
    elif symbol.kind == "call":
        parts = _call_hover(document, symbol)
    elif symbol.kind in ("name", "binding"):
        parts = _name_hover(document, symbol)
    elif symbol.kind == "material":
        found = [m for m in materials(module) if m.label.name == symbol.name]
        if found:
            parts = [f"```sdflang\nmaterial {symbol.name} = {format_module_expression(found[0].value)}\n```"]
    elif symbol.kind == "argument":
        parts = _argument_hover(module, symbol)
    return HoverText("\n\n".join(parts), symbol.span) if parts else None


def _where(document: Document, bound: Bound, verb: str) -> str:
    line = bound.place.span.line
    if bound.imported is None:
        return f"{verb} at line {line}"
    return f"{verb} in {bound.imported.statement.path} at line {line}"


def _bound_hover(document: Document, symbol: Symbol, bound: Bound) -> list[str]:
    """A name bound in the file, in a file it imports, or as a def's parameter; at a call of a
    def, the analysis of the node the call made (``check --json``'s nodes at the call)."""
    node = bound.node
    if bound.owner is not None:
        return [f"```sdflang\n{_shorten(_parameter_text(node))}\n```", f"parameter of `{_def_signature(bound.owner)}`"]
    if isinstance(node, sx.Import):
        return [f'```sdflang\nimport "{node.path}" as {node.alias}\n```',
                f"the names `{node.path}` binds, as `{node.alias}.NAME`"]
    if isinstance(node, sx.Def):
        parts = [f"```sdflang\n{_def_signature(node)} = {_shorten(format_module_expression(node.body))}\n```",
                 _where(document, bound, "defined")]
        if symbol.kind in ("call", "member_call"):
            analysed = _call_analysis(document, symbol.node, node)
            if analysed:
                parts.append("\n".join(_analysis_lines(analysed)))
            elif document.report.analysis is None:
                parts.append("(no analysis while the file has errors)")
        return parts
    if bound.imported is None:
        return _name_hover(document, symbol)
    value = getattr(node, "value", None)
    keyword = binding_keyword(node)
    text = f"{keyword} {node.name} = {format_module_expression(value)}" if value is not None else f"{keyword} {node.name}"
    return [f"```sdflang\n{_shorten(text)}\n```", _where(document, bound, "bound")]


def _call_analysis(document: Document, call, definition_: sx.Def) -> list[dict]:
    """``check --json``'s nodes of a def's call: those at the call's position whose operator is
    that of the def's body (the inlined body's root), else all of them at that position."""
    at_call = document.analysed_nodes().get((call.span.line, call.span.column), [])
    body = definition_.body
    root = body.callee if isinstance(body, (sx.Call, sx.MemberCall)) else None
    rooted = [n for n in at_call if n["op"] == root]
    return rooted or at_call[:1] or _local_call_analysis(document, call, body)


def _local_call_analysis(document: Document, call, body) -> list[dict]:
    """The node a call of a def of this file made. Its nodes carry the def body's positions
    (so that the GLSL's source tags point into the def), not the call's, and every call of
    the def makes its own; so the call is checked on its own, as the scene of this file with
    its scene statements taken out (the lets, params, defs, imports and settings kept). The
    node of the whole file's analysis at the body's position with that exactness, L and box
    is the one (with its correction, which depends on the scene around it); without one,
    the call's own analysis, less the correction. A call inside a def's body reads that
    def's parameters and is not analysed alone."""
    module = document.module
    if module is None or document.report.analysis is None:
        return []
    if any(isinstance(s, sx.Def) and _within(call.span, s.span) for s in module.statements):
        return []
    source = document.source
    kept = source.text
    for statement in reversed(module.statements):
        if isinstance(statement, sx.SceneStatement):
            span = statement.span
            kept = kept[:_offset(source, span.line, span.column)] + kept[_offset(source, span.end_line, span.end_column):]
    call_text = source.text[_offset(source, call.span.line, call.span.column):
                            _offset(source, call.span.end_line, call.span.end_column)]
    alone = check_source(kept.rstrip() + "\n" + call_text + "\n", source.filename).to_json()
    if not alone.get("ok") or not alone.get("nodes"):
        return []
    made = dict(alone["nodes"][0], line=call.span.line, column=call.span.column)
    key = (made["exactness"], made["lipschitz"], made["bbox"])
    same = [n for n in document.analysed_nodes().get((body.span.line, body.span.column), [])
            if (n["exactness"], n["lipschitz"], n["bbox"]) == key]
    return same[:1] or [dict(made, correction=None)]


def _within(inner: Span, outer: Span) -> bool:
    return ((outer.line, outer.column) <= (inner.line, inner.column)
            and (inner.end_line, inner.end_column) <= (outer.end_line, outer.end_column))



def _call_hover(document: Document, symbol: Symbol) -> list[str]:
    node = symbol.node
    name = symbol.name
    entries = cat.variants(name)
    if entries:
        analysed = document.analysed_nodes().get((node.span.line, node.span.column), [])
        analysed = [n for n in analysed if n["op"] == name]
        dims = {document.report.scene.dim} if document.report.scene is not None else set()
        chosen = tuple(e for e in entries if e.dim in dims) or entries
        parts = _entry_markdown(chosen, analysed)
        if analysed:
            parts.append("\n".join(_analysis_lines(analysed)))
        elif document.report.analysis is None:
            parts.append("(no analysis while the file has errors)")
        return parts
    constructor = CONSTRUCTORS.get(name) if name in CONSTRUCTORS else None
    if constructor is not None:
        head = f"light {name}" if name in LIGHT_KINDS else name
        return [f"```sdflang\n{head}({', '.join(o.name + ': ...' for o in constructor.options)})\n```",
                "\n".join(f"- {_option_line(o)}" for o in constructor.options)]
    function = FUNCTIONS.get(name)
    if function is not None:
        arities = " or ".join(str(n) for n in function.arities)
        return [f"```sdflang\n{_function_signature(name)}\n```",
                f"math function of {arities} number{'s' if function.arities != (1,) else ''} (GLSL `{function.glsl}`)"]
    return []


def _function_signature(name: str) -> str:
    arity = max(FUNCTIONS[name].arities)
    letters = ["x", "y", "z"][:arity] if arity > 1 else ["x"]
    return f"{name}({', '.join(letters)})"


def _name_hover(document: Document, symbol: Symbol) -> list[str]:
    module = document.module
    found = [b for b in bindings(module) if b.name == symbol.name]
    if found:
        binding = found[0]
        value = getattr(binding, "value", None)
        keyword = binding_keyword(binding)
        text = f"{keyword} {binding.name} = {format_module_expression(value)}" if value is not None else f"{keyword} {binding.name}"
        parts = [f"```sdflang\n{_shorten(text)}\n```", f"bound at line {binding.name_span.line}"]
        if value is not None and isinstance(value, sx.Call):
            analysed = document.analysed_nodes().get((value.span.line, value.span.column), [])
            analysed = [n for n in analysed if n["op"] == value.callee]
            if analysed:
                parts.append("\n".join(_analysis_lines(analysed)))
        return parts
    if symbol.name in CONSTANTS:
        return [f"`{symbol.name}`: {CONSTANT_DOCS.get(symbol.name, 'a constant')}"]
    if symbol.name in COORDINATES:
        return [f"`{symbol.name}`: the point's coordinate, inside the map of `deform(s, map)`"]
    return []


def _argument_hover(module: sx.Module, symbol: Symbol) -> list[str]:
    call = _enclosing_call(module, symbol.node)
    if call is None:
        return []
    callee = _callee_of(call)
    for entry in cat.variants(callee):
        for param in entry.params:
            if param.name == symbol.name:
                return [_param_line(param)]
    constructor = CONSTRUCTORS.get(callee)
    if constructor is not None:
        for option in constructor.options:
            if option.name == symbol.name:
                return [_option_line(option)]
    return []


def format_module_expression(node) -> str:
    """An expression in the canonical layout, on one line (for hovers); "..." for one the
    parser could not read (a syntax error there)."""
    stack = [node]
    while stack:
        item = stack.pop()
        if isinstance(item, sx.Broken):
            return "..."
        stack.extend(sx.children(item))
    source = SourceFile("", "<hover>")
    text = format_module(sx.Module((sx.SceneStatement(node, node.span),), source))
    return re.sub(r"([(\[]) | ([)\]])", r"\1\2", " ".join(text.split()))


def _shorten(text: str, width: int = 200) -> str:
    return text if len(text) <= width else text[:width - 3] + "..."


# --- where the cursor is, in the text ----------------------------------------------------------------


@dataclass(frozen=True)
class OpenCall:
    """An unclosed '(' before the cursor, and what comes before it."""

    callee: Optional[str]  # the name right before '(' (None: a vector or a grouping)
    light: bool  # the callee follows 'light'
    argument_index: int  # top-level commas since the '('
    named: Optional[str]  # the name of the argument being written, 'NAME:' (None: positional)
    names_given: tuple[str, ...]  # named arguments already written in this call
    target: Optional[str] = None  # the name before a '.' before the callee (``s`` of ``s.ball(``)


_WORD_BEFORE = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\s*$")


def _code_before(text: str) -> str:
    """``text`` with comments blanked (same length), for scanning."""
    out = []
    index = 0
    while index < len(text):
        if text.startswith("//", index):
            end = text.find("\n", index)
            end = len(text) if end < 0 else end
            out.append(" " * (end - index))
            index = end
        elif text.startswith("/*", index):
            end = text.find("*/", index + 2)
            end = len(text) if end < 0 else end + 2
            out.append(re.sub(r"[^\n]", " ", text[index:end]))
            index = end
        else:
            out.append(text[index])
            index += 1
    return "".join(out)


def open_calls(text_before: str) -> list[OpenCall]:
    """The calls still open at the end of ``text_before``, innermost last."""
    code = _code_before(text_before)
    stack: list[int] = []
    for index, char in enumerate(code):
        if char == "(":
            stack.append(index)
        elif char == ")" and stack:
            stack.pop()
    calls = []
    for position, start in enumerate(stack):
        end = stack[position + 1] if position + 1 < len(stack) else len(code)
        word = _WORD_BEFORE.search(code[:start])
        callee = word[1] if word else None
        light = bool(word) and re.search(r"\blight\s*$", code[:word.start()]) is not None
        inside = code[start + 1:end]
        depth, commas, last_comma = 0, 0, -1
        for index, char in enumerate(inside):
            depth += (char == "(") - (char == ")")
            if char == "," and depth == 0:
                commas += 1
                last_comma = index
        current = inside[last_comma + 1:]
        named = re.match(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*:", current)
        given = tuple(re.findall(r"(?:^|,)\s*([A-Za-z_][A-Za-z0-9_]*)\s*:", _top_level(inside)))
        dotted = re.search(r"([A-Za-z_][A-Za-z0-9_]*)\s*\.\s*$", code[:word.start()]) if word else None
        calls.append(OpenCall(callee, light, commas, named[1] if named else None, given, dotted[1] if dotted else None))
    return calls


def _top_level(inside: str) -> str:
    """The text of a call's arguments with nested parentheses' contents dropped."""
    out, depth = [], 0
    for char in inside:
        if char == "(":
            depth += 1
        elif char == ")":
            depth -= 1
        elif depth == 0:
            out.append(char)
    return "".join(out)


def _offset(source: SourceFile, line: int, column: int) -> int:
    lines = source.text.split("\n")
    return sum(len(l) + 1 for l in lines[:line - 1]) + column - 1


# --- completion --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CompletionItem:
    label: str
    kind: str  # "function", "keyword", "variable", "constant", "property", "value", "module"
    detail: str
    documentation: str = ""
    snippet: Optional[str] = None  # LSP snippet syntax; None: insert the label


def _call_snippet(name: str, params) -> str:
    required = [p for p in params if getattr(p, "required", True) and not getattr(p, "named_only", False)]
    if not required:
        return f"{name}($1)"
    placeholders = [f"${{{i}:{_placeholder(p)}}}" for i, p in enumerate(required, 1)]
    return f"{name}({', '.join(placeholders)})"


def _placeholder(param: cat.Param) -> str:
    if param.type in cat.VARIADIC_TYPES:
        return "shapes..."
    return param.name


def entry_items() -> list[CompletionItem]:
    items = []
    for name in cat.names():
        entries = cat.variants(name)
        entry = entries[-1]
        detail = " / ".join(sorted({f"{e.signature} ({e.dim}D)" for e in entries}))
        items.append(CompletionItem(name, "function", detail, first_sentence(entry.doc), _call_snippet(name, entry.params)))
    for name, function in FUNCTIONS.items():
        arity = max(function.arities)
        placeholders = ", ".join(f"${{{i}:{'xyz'[i - 1]}}}" for i in range(1, arity + 1))
        items.append(CompletionItem(name, "function", _function_signature(name), f"math function (GLSL `{function.glsl}`)",
                                    f"{name}({placeholders})"))
    for name in CONSTANTS:
        items.append(CompletionItem(name, "constant", "constant", CONSTANT_DOCS.get(name, "")))
    return items


def statement_items() -> list[CompletionItem]:
    """The statements, each a snippet with its required options."""
    lights = []
    for kind in LIGHT_KINDS:
        required = ", ".join(f"{name}: (${{{3 * i + 1}:0}}, ${{{3 * i + 2}:1}}, ${{{3 * i + 3}:0}})"
                             for i, name in enumerate(CONSTRUCTORS[kind].required))
        lights.append(CompletionItem(f"light {kind}", "keyword", f"light {kind}(...)", f"a {kind} light",
                                     f"light {kind}({required})"))
    return [
        CompletionItem("let", "keyword", "let NAME = VALUE", "bind a name to a value or a shape", "let ${1:name} = $0"),
        CompletionItem("param", "keyword", "param NAME = VALUE in [LOW, HIGH] step STEP",
                       "a named number that a live preview turns into a slider",
                       "param ${1:name} = ${2:0.5} in [${3:0}, ${4:1}]"),
        CompletionItem("material", "keyword", "material NAME = material(...)", "a named material for `shape @ NAME`",
                       "material ${1:name} = material(color: (${2:1}, ${3:1}, ${4:1}))"),
        CompletionItem("def", "keyword", "def NAME(PARAMETERS) = EXPR", "a function, called like the catalogue's names",
                       "def ${1:name}(${2:r}) = $0"),
        CompletionItem("import", "keyword", 'import "FILE" as NAME', "the lets and defs of another file",
                       'import "${1:shapes.sdf}" as ${2:s}'),
        *lights,
        *[CompletionItem(name, "keyword", CONSTRUCTORS[name].signature, f"the scene's {name} settings", f"{name}($0)")
          for name in SETTING_CALLS],
    ]


def option_items(constructor_name: str, given: tuple[str, ...]) -> list[CompletionItem]:
    constructor = CONSTRUCTORS[constructor_name]
    items = []
    for option in constructor.options:
        if option.name in given:
            continue
        items.append(CompletionItem(option.name, "property", f"{option.name}: {option.kind}", _option_line(option),
                                    f"{option.name}: ${{1}}"))
    return items


def completion(document: Document, line: int, column: int) -> list[CompletionItem]:
    """What may be written at the position, filtered by the word being typed there."""
    source = document.source
    text_before = source.text[:_offset(source, line, column)]
    word = re.search(r"[A-Za-z_][A-Za-z0-9_]*$", text_before)
    prefix = word[0] if word else ""
    before_word = text_before[:len(text_before) - len(prefix)]
    calls = open_calls(before_word)
    innermost = calls[-1] if calls else None
    items: list[CompletionItem] = []
    member = re.search(r"([A-Za-z_][A-Za-z0-9_]*)\s*\.\s*$", _code_before(before_word))
    imported = _import_of(document, member[1]) if member else None
    if imported is not None:
        items = _module_items(imported.module, f"from {imported.statement.path}")
    elif member is not None:
        items = []
    elif re.search(r"@\s*$", _code_before(before_word)):
        module = document.module
        names = [m.label.name for m in materials(module)] if module else []
        items = [CompletionItem(n, "value", "material", "") for n in names] + [
            CompletionItem("id", "keyword", "@ id N", "material id N", "id ${1:1}")]
    elif innermost is not None and innermost.named is not None and _option_of(calls) is not None:
        option = _option_of(calls)
        items = [CompletionItem(s, "value", f"{option.name}: {s}", option.doc) for s in option.symbols]
    elif innermost is not None and innermost.callee in CONSTRUCTORS and innermost.named is None:
        items = option_items(innermost.callee, innermost.names_given)
    else:
        if innermost is None and not before_word.strip().endswith(("=", "+", "-", "*", "/", ",", ":")):
            items += statement_items()
        if innermost is not None and innermost.callee and innermost.named is None:
            for entry in cat.variants(innermost.callee)[-1:]:
                items += [CompletionItem(p.name, "property", f"{p.name}: {type_name(p)}", _param_line(p), f"{p.name}: ${{1}}")
                          for p in entry.params if p.named_only and p.name not in innermost.names_given]
        items += entry_items()
        items += _binding_items(document, line, column)
        if any(c.callee == "deform" for c in calls):
            items += [CompletionItem(c, "variable", "coordinate", "the point's coordinate in deform's map")
                      for c in COORDINATES]
    return [item for item in items if item.label.startswith(prefix)] if prefix else items


def _option_of(calls: list[OpenCall]) -> Optional[Option]:
    """The option whose value is being written (``shadow: |``), when it takes symbols."""
    innermost = calls[-1]
    constructor = CONSTRUCTORS.get(innermost.callee) if innermost.callee else None
    if constructor is None or innermost.named is None:
        return None
    for option in constructor.options:
        if option.name == innermost.named and option.symbols:
            return option
    return None


def _parameter_text(parameter: sx.Parameter) -> str:
    """A def's parameter as written: ``NAME``, ``NAME: TYPE``, ``NAME = DEFAULT`` or both."""
    return (parameter.name + (f": {parameter.type_name}" if parameter.type_name else "")
            + (f" = {format_module_expression(parameter.default)}" if parameter.default is not None else ""))


def _def_signature(definition) -> str:
    """``def NAME(PARAMETERS)`` with each parameter's type and default as written."""
    return f"def {definition.name}({', '.join(_parameter_text(p) for p in definition.parameters)})"


def _binding_item(binding, where: str) -> CompletionItem:
    if isinstance(binding, sx.Def):
        required = [p for p in binding.parameters if p.default is None]
        snippet = f"{binding.name}(" + ", ".join(f"${{{i}:{p.name}}}" for i, p in enumerate(required, 1)) + ")"
        return CompletionItem(binding.name, "function", _def_signature(binding), where, snippet)
    value = getattr(binding, "value", None)
    detail = _shorten(format_module_expression(value), 80) if value is not None else ""
    return CompletionItem(binding.name, "variable", f"{binding_keyword(binding)} {binding.name}",
                          f"{detail} ({where})" if detail else where)


_DEF_HEAD = re.compile(r"(?m)^[ \t]*def[ \t]+([A-Za-z_][A-Za-z0-9_]*)[ \t]*\(([^()]*)\)[^=\n]*=")


def _def_being_typed(text_before: str) -> Optional[tuple[str, list[str]]]:
    """The def whose body is being written at the end of ``text_before`` when the parser could
    not read it yet (its name and parameter names): the last def head, with the cursor on its
    line or inside parentheses its body opened and has not closed."""
    code = _code_before(text_before)
    heads = list(_DEF_HEAD.finditer(code))
    if not heads:
        return None
    head = heads[-1]
    body = code[head.end():]
    if "\n" in body and body.count("(") <= body.count(")"):
        return None
    names = [m[1] for m in (re.match(r"\s*([A-Za-z_][A-Za-z0-9_]*)", part) for part in head[2].split(",")) if m]
    return head[1], names


def _module_items(module: sx.Module, where: str) -> list[CompletionItem]:
    """What a file exports: its own lets, params and defs (a def with its parameters)."""
    return [_binding_item(b, where) for b in bindings(module)]


def _binding_items(document: Document, line: int, column: int) -> list[CompletionItem]:
    """The names bound by statements that end before the position, the parameters of the defs
    around it, the names the files imported without ``as`` bind and the imports' aliases."""
    module = document.module
    if module is None:
        return []
    items = []
    around = [d for d in _defs_around(path_at(module, line, column))
              if (line, column) >= (d.close_span.end_line, d.close_span.end_column)]
    for definition_ in around:
        for parameter in definition_.parameters:
            items.append(CompletionItem(parameter.name, "variable", f"parameter of {definition_.name}",
                                        _def_signature(definition_)))
    if not around:
        typed = _def_being_typed(document.source.text[:_offset(document.source, line, column)])
        if typed is not None:
            name, parameters = typed
            items += [CompletionItem(p, "variable", f"parameter of {name}", f"def {name}") for p in parameters]
    for binding in bindings(module):
        if (binding.span.end_line, binding.span.end_column) < (line, column):
            items.append(_binding_item(binding, "defined in this file"))
    for imported in document.imported:
        if imported.statement.span.end_line > line:
            continue
        if imported.alias is None:
            items += _module_items(imported.module, f"from {imported.statement.path}")
        else:
            items.append(CompletionItem(imported.alias, "module", f'import "{imported.statement.path}"',
                                        f"the names of {imported.statement.path} as {imported.alias}.NAME"))
    return items


# --- signature help ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Signature:
    label: str
    documentation: str
    parameters: tuple[str, ...]  # each a substring of the label


@dataclass(frozen=True)
class SignatureHelp:
    signatures: tuple[Signature, ...]
    active_signature: int
    active_parameter: int


def _called_def(document: Document, call: OpenCall) -> Optional[tuple[sx.Def, str]]:
    """The def an open call calls, and where it is defined: ``s.ball(`` in the file imported
    as ``s``, ``ball(`` in the document or a file imported without ``as``."""
    if call.callee is None:
        return None
    if call.target is not None:
        imported = _import_of(document, call.target)
        found = _bound_in(imported.module, call.callee, True) if imported else None
        return (found, f"defined in {imported.statement.path}") if found else None
    found = _bound_in(document.module, call.callee, True) if document.module else None
    if found is not None:
        return found, "defined in this file"
    for imported in document.imported:
        found = _bound_in(imported.module, call.callee, True) if imported.alias is None else None
        if found is not None:
            return found, f"defined in {imported.statement.path}"
    return None


def _def_signature_help(definition_: sx.Def, where: str, call: OpenCall) -> SignatureHelp:
    labels = tuple(_parameter_text(p) for p in definition_.parameters)
    names = [p.name for p in definition_.parameters]
    if call.named in names:
        active = names.index(call.named)
    else:
        active = min(call.argument_index, max(len(names) - 1, 0))
    return SignatureHelp((Signature(f"{definition_.name}({', '.join(labels)})", where, labels),), 0, active)


def signature_help(document: Document, line: int, column: int) -> Optional[SignatureHelp]:
    source = document.source
    calls = open_calls(source.text[:_offset(source, line, column)])
    for open_call in reversed(calls):
        called = _called_def(document, open_call)
        if called is not None:
            return _def_signature_help(*called, open_call)
        if open_call.callee and open_call.target is None and (
                cat.variants(open_call.callee) or open_call.callee in CONSTRUCTORS or open_call.callee in FUNCTIONS):
            call = open_call
            break
    else:
        return None
    entries = cat.variants(call.callee)
    if entries:
        dims = {document.report.scene.dim} if document.report.scene is not None else set()
        ordered = sorted(entries, key=lambda e: e.dim not in dims)
        signatures: list[Signature] = []
        for entry in ordered:
            labels = []
            for p in entry.params:
                text = p.name + ("..." if p.type in cat.VARIADIC_TYPES else "")
                labels.append(f"{p.name}: {type_name(p)}" if p.named_only else text)
            label = f"{entry.name}({', '.join(labels)})"
            same = next((i for i, s in enumerate(signatures) if s.label == label), None)
            if same is not None:  # the 2D and 3D variants read alike: one signature
                signatures[same] = Signature(label, f"2D and 3D {entry.kind}: {first_sentence(entry.doc)}", tuple(labels))
                continue
            signatures.append(Signature(label, f"{entry.dim}D {entry.kind}: {first_sentence(entry.doc)}", tuple(labels)))
        params = ordered[0].params
        return SignatureHelp(tuple(signatures), 0, _active(params, call))
    if call.callee in CONSTRUCTORS:
        constructor = CONSTRUCTORS[call.callee]
        labels = tuple(f"{o.name}: {o.kind}" for o in constructor.options)
        head = f"light {call.callee}" if call.callee in LIGHT_KINDS else call.callee
        names = [o.name for o in constructor.options]
        active = names.index(call.named) if call.named in names else 0
        return SignatureHelp((Signature(f"{head}({', '.join(labels)})", f"the {head} settings", labels),), 0, active)
    function = FUNCTIONS[call.callee]
    label = _function_signature(call.callee)
    labels = tuple(label[label.index("(") + 1:-1].split(", "))
    return SignatureHelp((Signature(label, f"math function (GLSL `{function.glsl}`)", labels),), 0,
                         min(call.argument_index, len(labels) - 1))


def _active(params, call: OpenCall) -> int:
    names = [p.name for p in params]
    if call.named in names:
        return names.index(call.named)
    variadic = next((i for i, p in enumerate(params) if p.type in cat.VARIADIC_TYPES), None)
    positional = [i for i, p in enumerate(params) if not p.named_only]
    if variadic is not None and call.argument_index >= variadic:
        return variadic
    return positional[min(call.argument_index, len(positional) - 1)] if positional else 0


# --- formatting ----------------------------------------------------------------------------------------


def formatted(document: Document) -> Optional[str]:
    """The file in the canonical layout (``sdflang fmt``), or None when it has syntax errors."""
    result = format_text(document.source.text, document.source.filename)
    return result.text

