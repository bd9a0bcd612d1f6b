"""``sdflang fmt``: one canonical layout of a scene file, its comments kept.

The layout is printed from the syntax tree (:mod:`sdflang.syntax`), never from the
original spacing: a statement per line, one space around binary operators and after
commas and colons, no parentheses but those the tree needs, and a call or vector that
does not fit in :data:`WIDTH` columns broken one argument per line, indented by
:data:`INDENT`. Numbers keep their spelling (``0.50`` stays ``0.50``). Blank lines
between statements are kept, at most one in a row; inside calls there are none.

Comments come from :func:`sdflang.parse.comments` and are attached to the nearest item
of the innermost list around them (a statement of the file, an argument of a call, an
item of a vector): after an item on the line where it ends, a comment stays after it;
otherwise it goes before the next item (on its own line, or inline for a one-line
``/* ... */`` written on the item's line), or before the list's closing parenthesis
when no item follows. A comment inside an item but outside any deeper list stays in its
gap between two parts of the item (``a /* c */ + b`` prints as ``a + /* c */ b``). No
comment is ever dropped, and their order is kept.

Only syntax errors stop the formatter (an unknown name is the checker's business, and
formatting such a file is fine). Every result is checked before it is returned: the
formatted text must parse to the same tree (spans aside) with the same comments, so a
layout bug cannot change what a scene means; such a bug raises :class:`AssertionError`.
"""

from __future__ import annotations

import bisect
import dataclasses
from dataclasses import dataclass, field
from typing import Optional, Union

from . import syntax as sx
from .compiler import deep_recursion
from .diagnostics import CompileError, Diagnostic, ERROR
from .parse import Comment, SyntaxErrors, comments, parse_source
from .source import SourceFile, Span

WIDTH = 100
INDENT = 2


# --- a small pretty-printing document (Wadler's, as Prettier runs it) ----------------------------


@dataclass(frozen=True)
class _Line:
    """A line break in a broken group; in a flat group a space (``soft``: nothing)."""

    soft: bool = False
    hard: bool = False  # always a break, and every group around it breaks
    blank: bool = False  # a break with an empty line before (hard only)


LINE = _Line()
SOFTLINE = _Line(soft=True)
HARDLINE = _Line(hard=True)
BLANKLINE = _Line(hard=True, blank=True)


@dataclass(frozen=True)
class _BreakParent:
    """Prints nothing; the groups around it break (after a ``//`` comment the line must end)."""


BREAK_PARENT = _BreakParent()

Doc = Union[str, _Line, _BreakParent, "_Group", "_Nest", tuple]


def _must_break(doc: Doc) -> bool:
    stack = [doc]
    while stack:
        item = stack.pop()
        if isinstance(item, tuple):
            stack.extend(item)
        elif isinstance(item, (_Group, _Nest)):
            if item.breaks:
                return True
        elif isinstance(item, _BreakParent) or (isinstance(item, _Line) and item.hard):
            return True
        elif isinstance(item, str) and "\n" in item:
            return True
    return False


@dataclass(frozen=True)
class _Group:
    """Printed flat (its lines as spaces) if it fits in the rest of the line, else broken."""

    parts: tuple
    breaks: bool = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "breaks", _must_break(self.parts))


@dataclass(frozen=True)
class _Nest:
    """Its line breaks indent by :data:`INDENT` more."""

    parts: tuple
    breaks: bool = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "breaks", _must_break(self.parts))


_FLAT, _BREAK = 0, 1


def _fits(remaining: int, group: _Group, rest: list) -> bool:
    """Whether ``group`` printed flat, and what follows it up to the next line break, fit."""
    pending = [(_FLAT, group.parts)]
    rest_index = len(rest)
    while remaining >= 0:
        if not pending:
            if rest_index == 0:
                return True
            rest_index -= 1
            _, mode, doc = rest[rest_index]
            pending.append((mode, doc))
            continue
        mode, doc = pending.pop()
        if isinstance(doc, str):
            remaining -= len(doc)
        elif isinstance(doc, tuple):
            pending.extend((mode, part) for part in reversed(doc))
        elif isinstance(doc, _Nest):
            pending.append((mode, doc.parts))
        elif isinstance(doc, _Group):
            pending.append((_BREAK if doc.breaks else mode, doc.parts))
        elif isinstance(doc, _Line):
            if mode == _BREAK or doc.hard:
                return True
            remaining -= 0 if doc.soft else 1
    return False


def _render(doc: Doc) -> str:
    out: list[str] = []
    column = 0
    stack = [(0, _BREAK, doc)]
    while stack:
        indent, mode, item = stack.pop()
        if isinstance(item, str):
            out.append(item)
            column = len(item) - item.rindex("\n") - 1 if "\n" in item else column + len(item)
        elif isinstance(item, tuple):
            stack.extend((indent, mode, part) for part in reversed(item))
        elif isinstance(item, _Nest):
            stack.append((indent + INDENT, mode, item.parts))
        elif isinstance(item, _Group):
            flat = not item.breaks and (mode == _FLAT or _fits(WIDTH - column, item, stack))
            stack.append((indent, _FLAT if flat else _BREAK, item.parts))
        elif isinstance(item, _Line):
            if mode == _FLAT and not item.hard:
                if not item.soft:
                    out.append(" ")
                    column += 1
            else:
                out.append(("\n\n" if item.blank else "\n") + " " * indent)
                column = indent
    lines = "".join(out).split("\n")
    return "\n".join(line.rstrip() for line in lines)


# --- where each comment goes ---------------------------------------------------------------------


def _start(span: Span) -> tuple[int, int]:
    return (span.line, span.column)


def _end(span: Span) -> tuple[int, int]:
    return (span.end_line, span.end_column)


@dataclass
class _Attached:
    """The comments of one item: before it (on their own lines, or inline) and after it."""

    before: list = field(default_factory=list)  # (Comment, inline)
    after: list = field(default_factory=list)


@dataclass(frozen=True)
class _Container:
    """A list of items between two points of the text: the file's statements, a call's
    arguments, a vector's items."""

    node: object
    items: tuple
    start: tuple[int, int]
    end: tuple[int, int]


def _containers_in(node) -> list[_Container]:
    """The lists directly inside ``node`` (not inside its lists' items), outermost first."""
    found = []
    stack = [node]
    while stack:
        item = stack.pop()
        if isinstance(item, sx.Call):
            found.append(_Container(item, item.arguments, _end(item.callee_span), _end(item.span)))
        elif isinstance(item, sx.SettingStatement):
            found.append(_Container(item, item.arguments, _end(item.keyword_span), _end(item.span)))
        elif isinstance(item, sx.MemberCall):
            found.append(_Container(item, item.arguments, _end(item.callee_span), _end(item.span)))
            stack.append(item.target)
        elif isinstance(item, sx.Def):
            found.append(_Container(item, item.parameters, _end(item.name_span), _end(item.close_span)))
            stack.append(item.body)
        elif isinstance(item, sx.VectorLiteral):
            found.append(_Container(item, item.items, _start(item.span), _end(item.span)))
        else:
            stack.extend(child for child in reversed(sx.children(item)))
    return found


class _Placement:
    """Every comment of a file assigned to an item of a list (or to the list's end)."""

    def __init__(self, module: sx.Module, found: tuple[Comment, ...]):
        self.items: dict[int, _Attached] = {}
        self.dangling: dict[int, list[Comment]] = {}
        self.gaps: dict[tuple[int, int], list[Comment]] = {}
        self._starts: dict[int, list] = {}
        end = (len(module.source.lines()) + 1, 1)
        root = _Container(module, module.statements, (1, 1), end)
        for comment in found:
            self._place(root, comment)

    def of(self, item) -> _Attached:
        return self.items.get(id(item)) or _Attached()

    def dangling_in(self, node) -> list[Comment]:
        return self.dangling.get(id(node), [])

    def gap(self, node, index: int) -> Doc:
        """The comments in gap ``index`` of ``node`` (before its child ``index``), each followed by a
        space, or by a line break (indented one step more) after a ``//`` comment; '' if none."""
        parts: list = []
        for comment in self.gaps.get((id(node), index), ()):
            parts += [_comment_doc(comment), _Nest((HARDLINE,)) if comment.text.startswith("//") else " "]
        return tuple(parts) if parts else ""

    def _attached(self, item) -> _Attached:
        return self.items.setdefault(id(item), _Attached())

    def _place(self, container: _Container, comment: Comment) -> None:
        where = _start(comment.span)
        while True:
            items = container.items
            starts = self._starts.get(id(container.node))
            if starts is None:
                starts = self._starts[id(container.node)] = [_start(i.span) for i in items]
            index = bisect.bisect_right(starts, where)
            if index == 0:
                if items:
                    self._attached(items[0]).before.append((comment, _inline_before(comment, items[0].span)))
                else:
                    self.dangling.setdefault(id(container.node), []).append(comment)
                return
            previous = items[index - 1]
            if where >= _end(previous.span):
                if comment.span.line == previous.span.end_line:
                    self._attached(previous).after.append(comment)
                elif index < len(items):
                    following = items[index]
                    self._attached(following).before.append((comment, _inline_before(comment, following.span)))
                else:
                    self.dangling.setdefault(id(container.node), []).append(comment)
                return
            inner = next((c for c in _containers_in(previous) if c.start <= where < c.end), None)
            if inner is None:
                self._place_in_gap(previous, comment)
                return
            container = inner

    def _place_in_gap(self, node, comment: Comment) -> None:
        """A comment inside an item and outside its lists: in the gap between two children of
        the deepest node around it (``a /* c */ + b``: between ``a`` and ``b``)."""
        where = _start(comment.span)
        while True:
            children = sx.children(node)
            inside = next((c for c in children if _start(c.span) <= where < _end(c.span)), None)
            if inside is None:
                gap = sum(1 for c in children if _end(c.span) <= where)
                self.gaps.setdefault((id(node), gap), []).append(comment)
                return
            node = inside


def _inline_before(comment: Comment, item: Span) -> bool:
    """A one-line ``/* ... */`` that ends on the line where its item starts stays in front of it on that line."""
    return comment.text.startswith("/*") and "\n" not in comment.text and comment.span.end_line == item.line


def _comment_doc(comment: Comment) -> Doc:
    text = _comment_text(comment)
    return (text, BREAK_PARENT) if text.startswith("//") else text


def _comment_text(comment: Comment) -> str:
    return comment.text.rstrip("\r") if comment.text.startswith("//") else comment.text.replace("\r\n", "\n")


# --- the layout of the syntax tree ---------------------------------------------------------------

_TAG, _SUM, _PRODUCT, _UNARY, _ATOM = range(5)
_LEVEL_OF_OP = {"+": _SUM, "-": _SUM, "*": _PRODUCT, "/": _PRODUCT}


def _level(node) -> int:
    if isinstance(node, (sx.TagId, sx.TagMaterial)):
        return _TAG
    if isinstance(node, sx.Binary):
        return _LEVEL_OF_OP[node.op]
    if isinstance(node, sx.Unary):
        return _UNARY
    return _ATOM


class _Layout:
    def __init__(self, placement: _Placement):
        self.placement = placement

    def module(self, module: sx.Module) -> Doc:
        parts: list = []
        previous_end: Optional[int] = None
        lines = module.source.lines()

        def separate(line: int) -> None:
            # A blank line of the source, not a line between: a statement's span ends at its
            # expression, before the parentheses that only group it (``let a = (0.1`` and ``)``).
            if previous_end is not None:
                blank = any(not lines[index].strip() for index in range(previous_end, line - 1))
                parts.append(BLANKLINE if blank else HARDLINE)

        for statement in module.statements:
            attached = self.placement.of(statement)
            for comment, inline in attached.before:
                separate(comment.span.line)
                parts.append(_comment_doc(comment))
                if inline:
                    parts.append(" ")
                    previous_end = None
                else:
                    previous_end = comment.span.end_line
            separate(statement.span.line)
            parts.append(self.statement(statement))
            previous_end = statement.span.end_line
            for comment in attached.after:
                parts += [" ", _comment_doc(comment)]
                previous_end = comment.span.end_line
        for comment in self.placement.dangling_in(module):
            separate(comment.span.line)
            parts.append(_comment_doc(comment))
            previous_end = comment.span.end_line
        return tuple(parts)

    def statement(self, node) -> Doc:
        gap = self.placement.gap
        if isinstance(node, sx.Let):
            return ("let ", node.name, " = ", gap(node, 0), self.expression(node.value))
        if isinstance(node, sx.ParamStatement):
            head = ("param ", node.name, " = ", gap(node, 0), self.expression(node.value),
                    " in [", gap(node, 1), self.expression(node.low), ", ", gap(node, 2), self.expression(node.high))
            if node.step is not None:
                return (*head, "] step ", gap(node, 3), self.expression(node.step))
            after_high = gap(node, 3)
            return (*head, " ", after_high, "]") if after_high else (*head, "]")
        if isinstance(node, sx.Def):
            body = (" = ", gap(node, len(node.parameters)), self.expression(node.body))
            # With parameters, gap 0 is before the name (a comment in the parentheses is a parameter's).
            before_name = gap(node, 0) if node.parameters else ""
            return ("def ", before_name, node.name, self.listing(node, node.parameters, self.parameter), *body)
        if isinstance(node, sx.Import):
            alias = (" as ", node.alias) if node.alias is not None else ""
            return ("import ", gap(node, 0), f'"{node.path}"', alias)
        if isinstance(node, sx.SceneStatement):
            return self.expression(node.expression)
        if isinstance(node, sx.MaterialStatement):
            label = node.label.text if isinstance(node.label, sx.Number) else node.label.name
            return ("material ", gap(node, 0), label, " = ", gap(node, 1), self.expression(node.value))
        if isinstance(node, sx.LightStatement):
            return ("light ", gap(node, 0), self.expression(node.value))
        if isinstance(node, sx.SettingStatement):
            return (node.keyword, self.listing(node, node.arguments, self.argument))
        raise AssertionError(f"fmt has no layout for the statement {type(node).__name__}")

    def parameter(self, node: sx.Parameter) -> Doc:
        kind = (": ", node.type_name) if node.type_name is not None else ""
        if node.default is None:  # a comment inside it (r /* c */ : number) goes before it
            return (self.placement.gap(node, 0), node.name, kind)
        return (node.name, kind, " = ", self.placement.gap(node, 0), self.expression(node.default))

    def argument(self, node: sx.Argument) -> Doc:
        value = self.expression(node.value)
        return value if node.name is None else (node.name, ": ", self.placement.gap(node, 0), value)

    def listing(self, container, items, layout) -> Doc:
        """``( item, item, ... )``: flat if it fits, else one item per line."""
        parts: list = []
        for index, item in enumerate(items):
            attached = self.placement.of(item)
            if index:
                parts.append(LINE)
            for comment, inline in attached.before:
                parts += [_comment_doc(comment), " " if inline else HARDLINE]
            parts.append(layout(item))
            if index < len(items) - 1:
                parts.append(",")
            for comment in attached.after:
                parts += [" ", _comment_doc(comment)]
        for comment in self.placement.dangling_in(container):
            if parts:
                parts.append(LINE)
            parts.append(_comment_doc(comment))
        if not parts:
            return "()"
        return _Group(("(", _Nest((SOFTLINE, *parts)), SOFTLINE, ")"))

    def operand(self, node, level: int) -> Doc:
        doc = self.expression(node)
        return ("(", doc, ")") if _level(node) < level else doc

    def expression(self, node) -> Doc:
        if isinstance(node, sx.Number):
            return node.text
        if isinstance(node, sx.Name):
            return node.name
        if isinstance(node, sx.Call):
            return (node.callee, self.listing(node, node.arguments, self.argument))
        if isinstance(node, sx.VectorLiteral):
            return self.listing(node, node.items, self.expression)
        if isinstance(node, sx.Binary):
            return self.binary(node)
        gap = self.placement.gap
        if isinstance(node, sx.Unary):
            operand = node.operand
            doc = self.operand(operand, _UNARY)
            comments = gap(node, 0)
            return (node.op, (" ", comments) if comments else "", ("(", doc, ")") if isinstance(operand, sx.Unary) else doc)
        if isinstance(node, sx.Member):
            return (self.operand(node.target, _ATOM), ".", gap(node, 1), node.name)
        if isinstance(node, sx.MemberCall):
            return (self.operand(node.target, _ATOM), ".", gap(node, 1), node.callee,
                    self.listing(node, node.arguments, self.argument))
        if isinstance(node, sx.TagId):
            return (self.operand(node.shape, _TAG), " @ id ", gap(node, 1), self.operand(node.material_id, _UNARY))
        if isinstance(node, sx.TagMaterial):
            return (self.operand(node.shape, _TAG), " @ ", gap(node, 1), node.material)
        raise AssertionError(f"fmt has no layout for the expression {type(node).__name__}")

    def binary(self, node: sx.Binary) -> Doc:
        # A long sum is a deep left spine: walked in a loop, not by recursion.
        level = _level(node)
        chain = []
        leftmost = node
        while isinstance(leftmost, sx.Binary) and _level(leftmost) == level:
            chain.append(leftmost)
            leftmost = leftmost.left
        parts = [self.operand(leftmost, level)]
        for step in reversed(chain):
            parts += [" ", step.op, " ", self.placement.gap(step, 1), self.operand(step.right, level + 1)]
        return tuple(parts)


# --- formatting a file ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Formatted:
    """The formatted text of a file (None when it has syntax errors) and those errors."""

    source: SourceFile
    text: Optional[str]
    diagnostics: tuple[Diagnostic, ...] = ()

    @property
    def ok(self) -> bool:
        return self.text is not None

    @property
    def changed(self) -> bool:
        return self.text is not None and self.text != self.source.text


def format_module(module: sx.Module) -> str:
    """The canonical text of a parsed file (with the comments of ``module.source``)."""
    found = comments(module.source)
    with deep_recursion():
        placement = _Placement(module, found)
        text = _render(_Layout(placement).module(module))
    return text + "\n" if text else ""


def format_source(source: SourceFile) -> Formatted:
    """Format a file: its canonical text, or its syntax errors (nothing raised for bad input)."""
    try:
        with deep_recursion():
            module = parse_source(source)
    except SyntaxErrors as error:
        return Formatted(source, None, tuple(error.diagnostics))
    except CompileError as error:  # a NUL byte
        return Formatted(source, None, tuple(error.diagnostics))
    try:
        text = format_module(module)
    except RecursionError:
        message = "the file is nested too deeply to format"
        return Formatted(source, None, (Diagnostic(ERROR, message, Span(1, 1, 1, 2)),))
    _check_same_meaning(module, text)
    return Formatted(source, text)


def format_text(text: str, filename: str = "<input>") -> Formatted:
    return format_source(SourceFile(text, filename))


def _check_same_meaning(module: sx.Module, text: str) -> None:
    """The formatted text parses to the same tree, spans aside, and keeps every comment in its order."""
    again = SourceFile(text, module.source.filename)
    try:
        with deep_recursion():
            reparsed = parse_source(again)
    except CompileError as error:
        raise AssertionError(f"fmt wrote a text that does not parse: {error}") from None
    if tree_shape(reparsed) != tree_shape(module):
        raise AssertionError("fmt changed the syntax tree of the file")
    before = [_comment_text(c) for c in comments(module.source)]
    after = [c.text for c in comments(again)]
    if before != after:
        raise AssertionError("fmt lost, changed or reordered a comment")


def tree_shape(module: sx.Module) -> list:
    """The syntax tree without its spans, as a flat list in preorder (no recursion: a
    10,000-term sum is a 10,000-deep tree)."""
    out: list = []
    stack: list = list(reversed(module.statements))
    while stack:
        node = stack.pop()
        if not sx.is_node(node):
            out.append(node)
            continue
        out.append(type(node).__name__)
        children = []
        for f in dataclasses.fields(node):
            value = getattr(node, f.name)
            if isinstance(value, (Span, SourceFile)):
                continue
            if isinstance(value, tuple):
                children.append(len(value))
                children.extend(value)
            else:
                children.append(value)
        stack.extend(reversed(children))
    return out
