"""Parsing: scene text -> :class:`sdflang.syntax.Module`.

The grammar lives in ``grammar/sdflang.lark`` (shipped as ``sdflang.grammar``). lark
builds its LALR tables, and :mod:`sdflang.table_parser` runs them with the tuple-token
builders of :data:`_BUILDERS`: the fast path, for a text without syntax errors. A text
with an error is parsed again by lark itself, running the :class:`_ToSyntax` transformer
inline, whose exceptions and value stack give the diagnostics and the recovered
statements. Either way the tree is built bottom-up without recursion (thousands of
nested calls parse fine) and no lark object ever leaves this module; the two builders
give equal trees (tests/test_table_parser.py). The parser recovers from an unexpected
token where it can, so one run reports several independent errors.
"""

from __future__ import annotations

import bisect
import functools
import itertools
import math
import re
from dataclasses import dataclass
from typing import Optional

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from . import catalogue as cat
from . import syntax as sx
from .data_files import data_folder
from .diagnostics import CompileError, Diagnostic, ERROR
from .hints import BINDING_WORDS, parameter_meant
from .source import SourceFile, Span
from .table_parser import TableParser

MAX_SYNTAX_ERRORS = 20

_TOKEN_DESCRIPTIONS = {
    "LPAR": "'('", "RPAR": "')'", "COMMA": "','", "COLON": "':'", "EQUAL": "'='",
    "PLUS": "'+'", "MINUS": "'-'", "STAR": "'*'", "SLASH": "'/'", "AT": "'@'",
    "NAME": "a name", "NUMBER": "a number", "LET": "'let'", "ID": "'id'",
    "PARAM": "'param'", "IN": "'in'", "STEP": "'step'", "LSQB": "'['", "RSQB": "']'",
    "MATERIAL": "'material'", "LIGHT": "'light'", "CAMERA": "'camera'", "MARCHER": "'marcher'", "LOOK": "'look'",
    "DEF": "'def'", "IMPORT": "'import'", "AS": "'as'", "DOT": "'.'", "STRING": "a file name in quotes",
    "$END": "the end of the file",
}


@functools.lru_cache(maxsize=None)
def _parser() -> Lark:
    grammar = (data_folder("grammar") / "sdflang.lark").read_text(encoding="utf-8")
    return Lark(
        grammar,
        parser="lalr",
        maybe_placeholders=True,
        keep_all_tokens=True,
        transformer=_ToSyntax(),
    )


def _token_span(token: Token) -> Span:
    return Span(token.line, token.column, token.end_line, token.end_column)


def _span_of(item) -> Span:
    if isinstance(item, Token):
        return _token_span(item)
    if isinstance(item, (tuple, list)):
        return _span_of(item[0]).to(_span_of(item[-1]))
    return item.span


def _whole(children) -> Span:
    present = [c for c in children if c is not None and not (isinstance(c, (tuple, list)) and not c)]
    return _span_of(present[0]).to(_span_of(present[-1]))


def _extend(children) -> list:
    """One step of a left-recursive list rule: ``item`` or ``list SEP? item``; the list grows
    in place (a list of n items costs n appends, not n copies)."""
    if len(children) == 1:
        return [children[0]]
    items = children[0]
    items.append(children[-1])
    return items


class _ToSyntax(Transformer):
    """Builds syntax nodes from grammar rules, one method per rule or alias.

    It runs inside the LALR parser with ``keep_all_tokens``, so that every rule sees
    its punctuation and can compute its full span.
    """

    def start(self, children):
        return tuple(children[0] or ())

    def statements(self, children):
        return _extend(children)

    def vector_items(self, children):
        return _extend(children)

    def let_stmt(self, children):
        _, name, _, value = children
        return sx.Let(str(name), _token_span(name), value, _whole(children))

    def param_stmt(self, children):
        name, value, low, high = children[1], children[3], children[6], children[8]
        step = children[11] if len(children) > 10 else None
        return sx.ParamStatement(str(name), _token_span(name), value, low, high, step, _whole(children))

    def def_stmt(self, children):
        parameters = children[3] if isinstance(children[3], list) else ()
        return sx.Def(str(children[1]), _token_span(children[1]), tuple(parameters), children[-1], _whole(children),
                      _token_span(children[-3]))

    def parameters(self, children):
        return _extend(children)

    def parameter_plain(self, children):
        return _parameter(str(children[0]), _token_span(children[0]), None, None, _whole(children))

    def parameter_typed(self, children):
        name, _, kind = children
        return _parameter(str(name), _token_span(name), kind, None, _whole(children))

    def parameter_default(self, children):
        name, _, default = children
        return _parameter(str(name), _token_span(name), None, default, _whole(children))

    def parameter_typed_default(self, children):
        name, _, kind, _, default = children
        return _parameter(str(name), _token_span(name), kind, default, _whole(children))

    def import_stmt(self, children):
        path = children[1]
        alias = children[3] if len(children) > 3 and children[3] is not None else None
        return sx.Import(str(path)[1:-1], _token_span(path), None if alias is None else str(alias),
                         None if alias is None else _token_span(alias), _whole(children))

    def member(self, children):
        target, _, name = children
        return sx.Member(target, str(name), _token_span(name), _whole(children))

    def member_call(self, children):
        target, name = children[0], children[2]
        arguments = children[4] if len(children) > 5 else None
        return sx.MemberCall(target, str(name), _token_span(name), tuple(arguments or ()), _whole(children))

    def material_stmt(self, children):
        _, label, _, value = children
        node = self.number([label]) if label.type == "NUMBER" else sx.Name(str(label), _token_span(label))
        return sx.MaterialStatement(node, value, _whole(children))

    def light_stmt(self, children):
        return sx.LightStatement(children[1], _whole(children))

    def setting_keyword(self, children):
        return children[0]

    def setting_stmt(self, children):
        keyword = children[0]
        arguments = children[2] if len(children) > 3 else None
        return sx.SettingStatement(str(keyword), _token_span(keyword), tuple(arguments or ()), _whole(children))

    def scene_stmt(self, children):
        return sx.SceneStatement(children[0], _whole(children))

    def tag_id(self, children):
        shape, _, _, material_id = children
        return sx.TagId(shape, material_id, _whole(children))

    def tag_material(self, children):
        shape, _, name = children
        return sx.TagMaterial(shape, str(name), _token_span(name), _whole(children))

    def _binary(op):
        def build(self, children):
            left, _, right = children
            return sx.Binary(op, left, right, _whole(children))
        return build

    add = _binary("+")
    sub = _binary("-")
    mul = _binary("*")
    div = _binary("/")

    def neg(self, children):
        return sx.Unary("-", children[1], _whole(children))

    def pos(self, children):
        return sx.Unary("+", children[1], _whole(children))

    def number(self, children):
        token = children[0]
        try:
            value = float(str(token))
        except OverflowError:
            value = math.inf
        return sx.Number(value, str(token), _token_span(token))

    def name(self, children):
        token = children[0]
        return sx.Name(str(token), _token_span(token))

    def call(self, children):
        callee = children[0]
        arguments = children[2] if len(children) > 3 else None
        return sx.Call(str(callee), _token_span(callee), tuple(arguments or ()), _whole(children))

    def vector(self, children):
        first, rest = children[1], children[3]
        return sx.VectorLiteral((first, *rest), _whole(children))

    def arguments(self, children):
        items = _extend(children)
        last = items[-1]
        if not isinstance(last, sx.Argument):
            items[-1] = sx.Argument(None, last, last.span)
        return items

    def named_argument(self, children):
        name, _, value = children
        return sx.Argument(str(name), value, _whole(children))

    def paren(self, children):
        # "(" expr ")": the parentheses only group; the node keeps the inner expression's span.
        return children[1]


def _parameter(name: str, name_span: Span, kind, default, span: Span) -> sx.Parameter:
    """A def's parameter; ``kind`` is the type's token (lark's or a tuple token) or None."""
    if kind is None:
        return sx.Parameter(name, name_span, None, None, default, span)
    if isinstance(kind, tuple):
        return sx.Parameter(name, name_span, kind[1], _fast_span(kind), default, span)
    return sx.Parameter(name, name_span, str(kind), _token_span(kind), default, span)


@functools.lru_cache(maxsize=None)
def _table_parser() -> TableParser:
    return TableParser(_parser(), _BUILDERS)


# --- building the syntax tree ----------------------------------------------------------------
#
# The fast path's builders: one per rule or alias of the grammar, called by the table parser
# with the rule's children: tokens as tuples (type, text, line, column, end_line, end_column),
# syntax nodes, and the lists of the left-recursive list rules, which grow in place. A node's
# span runs from its first child to its last. They build what _ToSyntax builds from lark's
# tokens (tested), without a lark Token object per token.


def _fast_span(token: tuple) -> Span:
    return Span(token[2], token[3], token[4], token[5])


def _fast_whole(children) -> Span:
    """The span from the first child's start to the last child's end (one Span built)."""
    first, last = children[0], children[-1]
    while type(first) is list:
        first = first[0]
    while type(last) is list:
        last = last[-1]
    if type(first) is tuple:
        line, column = first[2], first[3]
    else:
        line, column = first.span.line, first.span.column
    if type(last) is tuple:
        return Span(line, column, last[4], last[5])
    return Span(line, column, last.span.end_line, last.span.end_column)


def _fast_append_last(children) -> list:
    """``list SEP item`` (or ``list item``): the item appended to the list, in place."""
    items = children[0]
    items.append(children[-1])
    return items


def _fast_arguments(children) -> list:
    value = children[-1]
    if type(value) is not sx.Argument:
        value = sx.Argument(None, value, value.span)
    if len(children) == 1:
        return [value]
    items = children[0]
    items.append(value)
    return items


def _fast_number(token: tuple) -> sx.Number:
    text = token[1]
    try:
        value = float(text)
    except OverflowError:
        value = math.inf
    return sx.Number(value, text, Span(token[2], token[3], token[4], token[5]))


def _fast_number_rule(children) -> sx.Number:
    return _fast_number(children[0])


def _fast_material_stmt(children):
    _, label, _, value = children
    node = _fast_number(label) if label[0] == "NUMBER" else sx.Name(label[1], _fast_span(label))
    return sx.MaterialStatement(node, value, _fast_whole(children))


def _fast_param_stmt(children):
    name = children[1]
    step = children[11] if len(children) > 10 else None
    return sx.ParamStatement(name[1], _fast_span(name), children[3], children[6], children[8], step,
                             _fast_whole(children))


def _fast_def(children):
    parameters = children[3] if isinstance(children[3], list) else ()
    name = children[1]
    return sx.Def(name[1], _fast_span(name), tuple(parameters), children[-1], _fast_span(children[0]).to(children[-1].span),
                  _fast_span(children[-3]))


def _fast_import(children):
    path = children[1]
    alias = children[3] if len(children) > 3 else None
    return sx.Import(path[1][1:-1], _fast_span(path), None if alias is None else alias[1],
                     None if alias is None else _fast_span(alias), _fast_whole(children))


def _fast_member_call(children):
    target, name = children[0], children[2]
    arguments = children[4] if len(children) > 5 else ()
    return sx.MemberCall(target, name[1], _fast_span(name), tuple(arguments), _fast_whole(children))


def _fast_setting_stmt(children):
    keyword = children[0]
    arguments = children[2] if len(children) > 3 else ()
    return sx.SettingStatement(keyword[1], _fast_span(keyword), tuple(arguments), _fast_whole(children))


def _fast_call(children):
    # NAME "(" [arguments [","]] ")": the call's span runs from its name to its ")".
    callee, closing = children[0], children[-1]
    arguments = children[2] if len(children) > 3 else ()
    line, column = callee[2], callee[3]
    return sx.Call(callee[1], Span(line, column, callee[4], callee[5]), tuple(arguments),
                   Span(line, column, closing[4], closing[5]))


def _fast_vector(children):
    # "(" expr "," vector_items [","] ")"
    opening, closing = children[0], children[-1]
    return sx.VectorLiteral((children[1], *children[3]), Span(opening[2], opening[3], closing[4], closing[5]))


def _fast_sign(op):
    def build(children):
        sign, operand = children
        end = operand.span
        return sx.Unary(op, operand, Span(sign[2], sign[3], end.end_line, end.end_column))
    return build


def _fast_binary(op):
    return lambda children: sx.Binary(op, children[0], children[2], children[0].span.to(children[2].span))


_BUILDERS = {
    "start": lambda children: tuple(children[0]) if children else (),
    "statements": lambda children: [children[0]] if len(children) == 1 else _fast_append_last(children),
    "vector_items": lambda children: [children[0]] if len(children) == 1 else _fast_append_last(children),
    "arguments": _fast_arguments,
    "let_stmt": lambda c: sx.Let(c[1][1], _fast_span(c[1]), c[3], _fast_span(c[0]).to(c[3].span)),
    "param_stmt": _fast_param_stmt,
    "scene_stmt": lambda c: sx.SceneStatement(c[0], c[0].span),
    "def_stmt": _fast_def,
    "parameters": lambda children: [children[0]] if len(children) == 1 else _fast_append_last(children),
    "parameter_plain": lambda c: _parameter(c[0][1], _fast_span(c[0]), None, None, _fast_span(c[0])),
    "parameter_typed": lambda c: _parameter(c[0][1], _fast_span(c[0]), c[2], None, _fast_whole(c)),
    "parameter_default": lambda c: _parameter(c[0][1], _fast_span(c[0]), None, c[2], _fast_whole(c)),
    "parameter_typed_default": lambda c: _parameter(c[0][1], _fast_span(c[0]), c[2], c[4], _fast_whole(c)),
    "import_stmt": _fast_import,
    "member": lambda c: sx.Member(c[0], c[2][1], _fast_span(c[2]), c[0].span.to(_fast_span(c[2]))),
    "member_call": _fast_member_call,
    "material_stmt": _fast_material_stmt,
    "light_stmt": lambda c: sx.LightStatement(c[1], _fast_span(c[0]).to(c[1].span)),
    "setting_keyword": lambda c: c[0],
    "setting_stmt": _fast_setting_stmt,
    "tag_id": lambda c: sx.TagId(c[0], c[3], c[0].span.to(c[3].span)),
    "tag_material": lambda c: sx.TagMaterial(c[0], c[2][1], _fast_span(c[2]), c[0].span.to(_fast_span(c[2]))),
    "add": _fast_binary("+"),
    "sub": _fast_binary("-"),
    "mul": _fast_binary("*"),
    "div": _fast_binary("/"),
    "neg": _fast_sign("-"),
    "pos": _fast_sign("+"),
    "number": _fast_number_rule,
    "name": lambda c: sx.Name(c[0][1], _fast_span(c[0])),
    "call": _fast_call,
    # "(" expr ")": the parentheses only group; the node keeps the inner expression's span.
    "paren": lambda c: c[1],
    "vector": _fast_vector,
    "named_argument": lambda c: sx.Argument(c[0][1], c[2], _fast_span(c[0]).to(c[2].span)),
}


# Tokens that may follow any complete expression; listing them in "expected ..." only adds noise.
_AFTER_EXPRESSION = {"PLUS", "MINUS", "STAR", "SLASH", "AT"}
_EXPRESSION_START = {"NAME", "NUMBER", "LPAR"}


def _describe_expected(expected: set[str]) -> str:
    expected = {e for e in expected if not e.startswith("__")}
    if expected - _AFTER_EXPRESSION:
        expected -= _AFTER_EXPRESSION
    names = set()
    if _EXPRESSION_START <= expected:
        expected -= _EXPRESSION_START | {"PLUS", "MINUS"}
        names.add("an expression")
    names |= {_TOKEN_DESCRIPTIONS.get(e, f"'{e.lower()}'") for e in expected}
    if not names or len(names) > 6:
        return ""
    names = sorted(names)
    return "; expected " + (names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1])


def _token_text(token: Token) -> str:
    if token.type == "$END":
        return "end of file"
    text = str(token)
    return f"'{text}'" if len(text) <= 30 else f"'{text[:27]}...'"


def _open_parentheses(text: str, end: int) -> list[int]:
    """Offsets of the '(' still open at offset ``end`` (comments skipped; ')' without '(' ignored)."""
    stack: list[int] = []
    index = 0
    while index < end:
        if text.startswith("//", index):
            newline = text.find("\n", index)
            index = end if newline < 0 else newline
        elif text.startswith("/*", index):
            close = text.find("*/", index + 2)
            index = end if close < 0 else close + 2
        else:
            char = text[index]
            if char == "(":
                stack.append(index)
            elif char == ")" and stack:
                stack.pop()
            index += 1
    return stack


def _unterminated_comment(text: str) -> int | None:
    """The offset of a '/*' that has no '*/' after it (outside line comments), or None."""
    index = 0
    while True:
        line_comment, block_comment = text.find("//", index), text.find("/*", index)
        if block_comment < 0:
            return None
        if 0 <= line_comment < block_comment:
            newline = text.find("\n", line_comment)
            if newline < 0:
                return None
            index = newline
            continue
        close = text.find("*/", block_comment + 2)
        if close < 0:
            return block_comment
        index = close + 2


def _position(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


def _unclosed(text: str, end: int) -> str:
    """'the '(' at L:C is not closed' for the parentheses open at ``end``, or ''."""
    stack = _open_parentheses(text, end)
    if not stack:
        return ""
    line, column = _position(text, stack[-1])
    if len(stack) == 1:
        return f"the '(' at {line}:{column} is not closed"
    return f"{len(stack)} '(' are not closed (the last at {line}:{column})"


@dataclass(frozen=True)
class _Patch:
    """A same-length rewrite of the text at a habit from another tool (``;`` -> `` ``,
    ``=`` -> ``:``), so that parsing goes on past it and later errors are still found."""

    line: int
    column: int
    replacement: str


def _apply(text: str, patch: _Patch) -> str:
    lines = text.split("\n")
    line = lines[patch.line - 1]
    start = patch.column - 1
    lines[patch.line - 1] = line[:start] + patch.replacement + line[start + len(patch.replacement):]
    return "\n".join(lines)


# A colour as CSS and design tools write it: #f80 or #ff8800 (where a value stands: see _habit_character).
_HEX_COLOUR = re.compile(r"#([0-9a-fA-F]{6}|[0-9a-fA-F]{3})(?![0-9A-Za-z_])")


def _habit_character(error: UnexpectedCharacters, text: str) -> Optional[tuple[Diagnostic, Optional[_Patch]]]:
    """A character other tools use where this language has something else: ``#`` and ``;``."""
    offset = error.pos_in_stream
    char = text[offset] if offset < len(text) else ""
    where = Span.point(error.line, error.column)
    hex_colour = _HEX_COLOUR.match(text, offset)
    if hex_colour and text[:offset].rstrip(" \t")[-1:] in (":", "(", ","):
        digits = hex_colour[1] if len(hex_colour[1]) == 6 else "".join(2 * d for d in hex_colour[1])
        rgb = ", ".join(f"{int(digits[i:i + 2], 16) / 255:.3g}" for i in (0, 2, 4))
        message = (f"'{hex_colour[0]}' is not a colour in sdflang: a colour is (r, g, b) with components from 0 to 1; "
                   f"write ({rgb})")
        # A number of the same length in its place, so that the statement still parses (and the
        # checker's error there, a number where a colour is needed, repeats this one and is dropped).
        return Diagnostic(ERROR, message, Span(error.line, error.column, error.line, error.column + len(hex_colour[0]))), \
            _Patch(error.line, error.column, "0".ljust(len(hex_colour[0])))
    if char in "^%":
        message = ("a power is written pow(a, b), not a ^ b" if char == "^" else
                   "there is no '%' operator: the remainder of a by b is a - b * floor(a / b)")
        # Read as '*', so that the rest is parsed (the value's type is the same).
        return Diagnostic(ERROR, message, where), _Patch(error.line, error.column, "*")
    if char == "'":
        end = text.find("\n", offset)
        closing = text.find("'", offset + 1, len(text) if end < 0 else end)
        if closing > offset:
            quoted = text[offset + 1:closing]
            message = f"a file name is written in double quotes: \"{quoted}\""
            return Diagnostic(ERROR, message, Span(error.line, error.column, error.line, error.column + closing - offset + 1)), \
                _Patch(error.line, error.column, f'"{quoted}"')
    if char == "#":
        end = text.find("\n", offset)
        length = (len(text) if end < 0 else end) - offset
        if end > 0 and text[end - 1] == "\r":
            length -= 1
        message = "'#' does not start a comment: comments are '// ...' to the end of the line, or '/* ... */'"
        return Diagnostic(ERROR, message, where), _Patch(error.line, error.column, " " * length)
    if char == ";":
        after = text[offset + 1:].lstrip(" \t")
        inside = bool(_open_parentheses(text, offset))
        if inside and after[:1] not in (")", "\n", "\r", ""):
            # Inside a call or a vector, between two values: a separator of another language.
            message = "arguments and components are separated by ',', not ';'"
            return Diagnostic(ERROR, message, where), _Patch(error.line, error.column, ",")
        message = "no ';' is needed before ')'; delete it" if inside and after[:1] == ")" else \
            "statements need no ';' separator; delete it"
        return Diagnostic(ERROR, message, where), _Patch(error.line, error.column, " ")
    return None


def _value_stack(error: UnexpectedInput) -> list:
    """What the parser had built when it stopped: tokens and the transformer's values, oldest first."""
    interactive = getattr(error, "interactive_parser", None)
    return list(interactive.parser_state.value_stack) if interactive is not None else []


def _habit_equals(error: UnexpectedToken, text: str) -> Optional[tuple[Diagnostic, Optional[_Patch]]]:
    """``name=value`` for an argument (Python, OpenSCAD, Shader Park): this language writes ``name: value``."""
    if error.token.type != "EQUAL" or "COLON" not in set(error.accepts or error.expected):
        return None
    stack = _value_stack(error)
    if not stack or not isinstance(stack[-1], Token) or stack[-1].type != "NAME":
        return None
    argument = stack[-1]
    callee = None
    index = len(stack) - 2
    while index >= 0 and (isinstance(stack[index], list) or (isinstance(stack[index], Token) and stack[index].type == "COMMA")):
        index -= 1
    if index >= 1 and isinstance(stack[index], Token) and stack[index].type == "LPAR" and isinstance(stack[index - 1], Token):
        callee = stack[index - 1]
    rewrite = _named_argument_rewrite(text, callee, stack[index] if callee is not None else None, str(argument))
    message = "named arguments are written 'name: value', not 'name=value'"
    if rewrite:
        message += f": write {rewrite}"
    return Diagnostic(ERROR, message, _token_span(error.token)), _Patch(error.token.line, error.token.column, ":")


def _named_argument_rewrite(text: str, callee: Optional[Token], opening: Optional[Token], argument: str) -> str:
    """The call rewritten with ':' (and the catalogue's parameter names), or just the argument,
    e.g. ``sphere(r: 0.2), or sphere(0.2) by position`` for ``sphere(radius=0.2)``."""
    entries = cat.variants(str(callee)) if callee is not None else ()
    parameters = [p.name for e in entries for p in e.params]

    def corrected(name: str) -> str:
        if not entries or name in parameters:
            return name
        return parameter_meant(name, parameters) or name

    if opening is None:
        return f"{argument}: ..."
    start = opening.start_pos
    depth, end = 0, None
    for index in range(start, len(text)):
        char = text[index]
        if char == "\n":
            break
        depth += (char == "(") - (char == ")")
        if depth == 0:
            end = index + 1
            break
    if end is None:
        return f"{corrected(argument)}: ..."
    inside = text[start + 1:end - 1]
    pieces, depth, current = [], 0, ""
    for char in inside:
        if char == "," and depth == 0:
            pieces.append(current)
            current = ""
            continue
        depth += (char == "(") - (char == ")")
        current += char
    pieces.append(current)
    rewritten, values = [], []
    for piece in pieces:
        match = _NAMED_WITH_EQUALS.fullmatch(piece.strip())
        if match:
            rewritten.append(f"{corrected(match[1])}: {match[2].strip()}")
            values.append((corrected(match[1]), match[2].strip()))
        else:
            rewritten.append(piece.strip())
            values.append((None, piece.strip()))
    call = f"{callee}({', '.join(rewritten)})"
    if len(call) > 80:
        return f"{corrected(argument)}: ..."
    if entries and len(values) == 1 and values[0][0] is not None:
        positional = [p.name for p in entries[0].params if not p.named_only]
        if positional and positional[0] == values[0][0]:
            call += f", or {callee}({values[0][1]}) by position"
    return call


# An argument written "name=value" (or "name: value", or one this recovery already rewrote to "name:value").
_NAMED_WITH_EQUALS = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\s*(?:=(?!=)|:)(.*)", re.S)


def _habit_binding(error: UnexpectedToken, text: str) -> Optional[tuple[Diagnostic, Optional[_Patch]]]:
    """A binding written as other languages do: ``var a = ...`` (patched to ``let``), or ``a = ...``."""
    if error.token.type != "EQUAL":
        return None
    stack = _value_stack(error)
    if not stack or not isinstance(stack[-1], Token) or stack[-1].type != "NAME":
        return None
    name = stack[-1]
    before = stack[-2] if len(stack) > 1 else []
    last = before[-1] if isinstance(before, list) and before else None
    if (isinstance(last, sx.SceneStatement) and isinstance(last.expression, sx.Name)
            and last.expression.name in BINDING_WORDS and last.span.end_line == name.line):
        word = last.expression
        message = f"bindings are written 'let {name} = ...', not '{word.name} {name} = ...'; write let instead of '{word.name}'"
        patch = _Patch(word.span.line, word.span.column, "let".ljust(len(word.name)))
        return Diagnostic(ERROR, message, word.span), patch
    if len(stack) == 1 or isinstance(before, list):
        message = f"a binding is written with let: write let {name} = ..."
        return Diagnostic(ERROR, message, _token_span(name)), None
    return None


# Words that other languages put where this one writes ``def`` (JavaScript, Go, Kotlin, Lisp), as
# long as 'def' at least, so that 'def' takes their place.
DEF_WORDS = ("function", "func", "fun", "define", "defun")


def _habit_def_word(error: UnexpectedToken, text: str) -> Optional[tuple[Diagnostic, Optional[_Patch]]]:
    """A def written as other languages do, ``function ball(r) = ...``: read as ``def``."""
    if error.token.type != "EQUAL":
        return None
    stack = _value_stack(error)
    if len(stack) < 2 or not isinstance(stack[1], Token) or stack[1].type != "NAME":
        return None
    last = stack[0][-1] if isinstance(stack[0], list) and stack[0] else None
    if not (isinstance(last, sx.SceneStatement) and isinstance(last.expression, sx.Name)
            and last.expression.name in DEF_WORDS and last.span.end_line == stack[1].line):
        return None
    word, name = last.expression, stack[1]
    message = (f"functions are written 'def {name}(...) = ...', not '{word.name} {name}(...) = ...'; "
               f"write def instead of '{word.name}'")
    return Diagnostic(ERROR, message, word.span), _Patch(word.span.line, word.span.column, "def".ljust(len(word.name)))


def _habit_def_value(error: UnexpectedToken, text: str) -> Optional[tuple[Diagnostic, Optional[_Patch]]]:
    """``def a = ...`` without parentheses (Python's def, or a binding): read as ``let a = ...``."""
    if error.token.type != "EQUAL":
        return None
    stack = _value_stack(error)
    if len(stack) < 2 or not isinstance(stack[-1], Token) or stack[-1].type != "NAME":
        return None
    word = stack[-2]
    if not isinstance(word, Token) or word.type != "DEF":
        return None
    name = stack[-1]
    message = f"a def takes its parameters in parentheses, def {name}(...) = ...; a value is bound with let {name} = ..."
    return Diagnostic(ERROR, message, _token_span(word)), _Patch(word.line, word.column, "let")


_ANGLE_UNITS = ("deg", "degs", "degree", "degrees", "rad", "rads", "radians")
_COMPONENTS = "xyzw"


def _habit_notation(error: UnexpectedToken, text: str) -> Optional[tuple[Diagnostic, Optional[_Patch]]]:
    """Notations of other languages at an unexpected token: ``a == b`` (a comparison), ``v[0]``
    (an index), ``45deg`` (a unit after a number)."""
    token = error.token
    stack = _value_stack(error)
    before = stack[-1] if stack else None
    if token.type == "EQUAL" and text[token.end_pos:token.end_pos + 1] == "=":
        message = "sdflang has no comparisons ('=='): its values are numbers, vectors and shapes"
        return Diagnostic(ERROR, message, Span(token.line, token.column, token.line, token.column + 2)), None
    value_before = isinstance(before, Token) and before.type in ("NAME", "RPAR", "NUMBER") or (
        before is not None and not isinstance(before, (Token, list, *_STATEMENT_TYPES)))
    if token.type == "LSQB" and value_before:
        index = re.match(r"\[\s*([0-3])\s*\]", text[token.start_pos:])
        shown = str(before) if isinstance(before, Token) and before.type == "NAME" else \
            "" if isinstance(before, Token) else _text_of(text, _span_of(before))
        write = f"; write {shown}.{_COMPONENTS[int(index[1])]}" if index and shown else ""
        message = f"a vector's components are read as v.x, v.y, v.z (or v.xz, ...), not by index{write}"
        # '[0]' is read as '.x ' (as long), so that the rest is parsed; a longer index is not.
        patch = _Patch(token.line, token.column, "." + _COMPONENTS[int(index[1])] + " ") \
            if index and len(index[0]) == 3 else None
        return Diagnostic(ERROR, message, _token_span(token)), patch
    if token.type == "NAME" and str(token) in _ANGLE_UNITS and isinstance(before, sx.Number) \
            and before.span.end_column == token.column and before.span.end_line == token.line:
        if str(token).startswith("rad"):
            message = f"a number takes no unit: angles are in radians, write {before.text}"
        else:
            message = f"a number takes no unit: angles are in radians, write {before.text} * pi / 180"
        # The unit blanked: the number is read as it stands (in radians).
        return Diagnostic(ERROR, message, _token_span(token)), _Patch(token.line, token.column, " " * len(str(token)))
    return None


def _habit_tag(error: UnexpectedToken, text: str) -> Optional[tuple[Diagnostic, Optional[_Patch]]]:
    """A tag after '@' as other tools write it: a bare number (``@ 1``) or a name in quotes."""
    token = error.token
    stack = _value_stack(error)
    if not stack or not isinstance(stack[-1], Token) or stack[-1].type != "AT":
        return None
    if token.type == "NUMBER":
        message = f"a material id is tagged with 'id': write @ id {token}"
    elif token.type == "STRING":
        message = f"a named material is tagged by its name, without quotes: write @ {str(token)[1:-1]}"
    else:
        return None
    return Diagnostic(ERROR, message, _token_span(token)), None


def _after_let_value(error: UnexpectedToken, token_type: str) -> Optional[Token]:
    """The unexpected token when it is of ``token_type`` and right after a let's whole value."""
    token = error.token
    stack = _value_stack(error)
    if token.type != token_type or len(stack) < 4 or not isinstance(stack[-4], Token) or stack[-4].type != "LET" \
            or isinstance(stack[-1], (Token, list)):
        return None
    return token


# ', b = ...' after a let's value: the names a comma-separated let goes on to bind.
_MORE_BINDINGS = re.compile(r"[ \t]*,[ \t]*([A-Za-z_][A-Za-z0-9_]*)[ \t]*=(?!=)")


def _let_list(error: UnexpectedToken, text: str) -> Optional[tuple[Diagnostic, Optional[_Patch]]]:
    """``let a = 1, b = 2`` (JavaScript, Lua): a let binds one name; the recovery binds each."""
    token = _after_let_value(error, "COMMA")
    if token is None:
        return None
    more = _MORE_BINDINGS.match(text, token.start_pos)
    if more is None:
        return None
    message = f"a let binds one name: write let {more[1]} = ... on a line of its own"
    return Diagnostic(ERROR, message, _token_span(token)), None


def _let_in(error: UnexpectedToken, text: str) -> Optional[tuple[Diagnostic, Optional[_Patch]]]:
    """``let r = 1 in sphere(r)`` (ML, Haskell): a let is a statement; 'in' is read as a space."""
    token = _after_let_value(error, "IN")
    if token is None:
        return None
    message = "a let is a statement of its own, not 'let ... in ...': delete 'in'"
    return Diagnostic(ERROR, message, _token_span(token)), _Patch(token.line, token.column, "  ")


def _param_without_range(error: UnexpectedToken, text: str) -> Optional[tuple[Diagnostic, Optional[_Patch]]]:
    """``param r = 0.2`` with no ``in [low, high]`` after it (a let's habit): the error just after
    its value, where the range goes, not at the next statement's first word."""
    expected = set(error.accepts or error.expected) - _AFTER_EXPRESSION - {"DOT"}
    stack = _value_stack(error)
    if expected != {"IN"} or len(stack) < 4 or not isinstance(stack[-4], Token) or stack[-4].type != "PARAM":
        return None
    name, value = stack[-3], stack[-1]
    end = _span_of(value)
    shown = _text_of(text, end)
    message = f"a param needs a range: param {name} = {shown or '...'} in [low, high]"
    return Diagnostic(ERROR, message, Span.point(end.end_line, end.end_column)), None


def _text_of(text: str, span: Span) -> str:
    """The text of a one-line span of ``text`` ('' for a longer one, or one over 30 characters)."""
    if span.line != span.end_line:
        return ""
    line = text.split("\n")[span.line - 1]
    piece = line[span.column - 1:span.end_column - 1]
    return piece if len(piece) <= 30 else ""


def _habit(error: UnexpectedInput, text: str) -> Optional[tuple[Diagnostic, Optional[_Patch]]]:
    """The message for a habit from another tool and the patch that reads past it (None where
    the parser must start again at a later statement instead), or None for any other error."""
    comment = _unterminated_comment(text)
    if comment is not None:
        return None
    if isinstance(error, UnexpectedCharacters):
        return _habit_character(error, text)
    if isinstance(error, UnexpectedToken) and not isinstance(error, UnexpectedEOF):
        return (_habit_notation(error, text) or _habit_tag(error, text) or _habit_equals(error, text)
                or _habit_def_value(error, text) or _habit_def_word(error, text)
                or _habit_binding(error, text) or _param_without_range(error, text) or _let_list(error, text)
                or _let_in(error, text))
    return None


def _syntax_error(error: UnexpectedInput, text: str) -> Diagnostic:
    """The diagnostic for lark's error; ``text`` is what the parser read (offsets refer to it)."""
    comment = _unterminated_comment(text)
    if isinstance(error, UnexpectedCharacters):
        offset = error.pos_in_stream
    else:
        token = getattr(error, "token", None)
        offset = token.start_pos if token is not None and token.start_pos is not None else len(text)
    if comment is not None and offset >= comment:
        # Without its '*/' the comment is read as '/' and '*': whatever error follows is this one.
        line, column = _position(text, comment)
        return Diagnostic(ERROR, "unterminated block comment: this '/*' is never closed", Span(line, column, line, column + 2))
    if isinstance(error, UnexpectedCharacters):
        char = text[error.pos_in_stream] if error.pos_in_stream < len(text) else ""
        if char.isdigit() and not char.isascii():
            message = f"unexpected character '{char}' (numbers use only the ASCII digits 0-9)"
        elif char.isalpha() and not char.isascii():
            message = f"unexpected character '{char}' (names use only ASCII letters, digits and '_')"
        elif char.isprintable() and not char.isspace():
            message = f"unexpected character '{char}'"
        else:
            message = f"unexpected character {char!r}"
        return Diagnostic(ERROR, message, Span.point(error.line, error.column))
    if isinstance(error, UnexpectedEOF) or (isinstance(error, UnexpectedToken) and error.token.type == "$END"):
        unclosed = _unclosed(text, len(text))
        if unclosed:
            message = f"unexpected end of file: {unclosed}"
        else:
            expected = getattr(error, "expected", None) or getattr(error, "accepts", None) or set()
            message = "unexpected end of file" + _describe_expected(set(expected))
        token = getattr(error, "token", None)
        if token is not None and token.end_line is not None:  # lark's $END sits on the last token
            where = Span.point(token.end_line, token.end_column)
        else:
            where = SourceFile(text).end()
        return Diagnostic(ERROR, message, where)
    assert isinstance(error, UnexpectedToken)
    token = error.token
    expected = set(error.accepts or error.expected)
    stack = _open_parentheses(text, token.start_pos)
    if token.type == "RPAR" and not stack:
        message = "unexpected ')': there is no '(' to close"
    elif "RPAR" in expected and stack and _position(text, stack[-1])[0] < token.line:
        message = f"unexpected {_token_text(token)}: {_unclosed(text, token.start_pos)}"
    else:
        message = f"unexpected {_token_text(token)}" + _describe_expected(expected)
    return Diagnostic(ERROR, message, _token_span(token))


_COMMENTS = re.compile(r"/\*.*?\*/|//[^\n]*", re.S)
_STATEMENT_KEYWORDS = ("let", "param", "def", "import", "material", "light", "camera", "marcher", "look")
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_STATEMENT_TYPES = (sx.Let, sx.ParamStatement, sx.Def, sx.Import, sx.SceneStatement, sx.MaterialStatement,
                    sx.LightStatement, sx.SettingStatement)


def _starts_statement(line: str) -> bool:
    """Whether a new statement plausibly starts at this line (after a syntax error the parser
    starts again there): a statement keyword, or a name or '(' at column 1 on a line that closes
    no parenthesis it did not open (such a line continues a call left open above it)."""
    stripped = line.lstrip()
    word = _WORD.match(stripped)
    if word is None and not stripped.startswith("("):
        return False
    rest = stripped[word.end():].lstrip() if word else stripped
    if word and word[0] in _STATEMENT_KEYWORDS and not (word[0] == "material" and rest.startswith("(")):
        return True
    if stripped != line:
        return False
    code = line.split("//", 1)[0]
    depth = 0
    for char in code:
        depth += (char == "(") - (char == ")")
        if depth < 0:
            return False
    return True


def _resync_line(source: SourceFile, error: Span, first_line: int) -> int | None:
    """The line where parsing starts again after a syntax error at ``error``.

    An error at the first token of a line below the statement's start means that the
    statement ran into that line (an unclosed '(' or a missing value): the parser starts
    again at that very line, so that the statement there is read and its own errors found.
    Otherwise it starts at the next line where a statement plausibly starts, so that an
    error in one statement does not hide the errors of the statements after it.
    """
    lines = source.lines()
    at_line_start = not lines[error.line - 1][:error.column - 1].strip() if error.line <= len(lines) else False
    if at_line_start and error.line > first_line and _starts_statement(lines[error.line - 1]):
        return error.line
    for number in range(error.line + 1, len(lines) + 1):
        if _starts_statement(lines[number - 1]):
            return number
    return None


# A line that begins a statement: its keyword and what must follow it (``material(...)`` on a
# line of its own, or a bare ``look`` in a list of arguments, begins none).
_KEYWORD_LINE = re.compile(r"^[ \t]*(?:(let|param|def|material|light)[ \t]+[A-Za-z_]|(import)[ \t]*\"|"
                           r"(camera|marcher|look)[ \t]*\()", re.M)


def _unfinished_before(text: str, offset: int, line: int, column: int,
                       keyword: str) -> Optional[tuple[Diagnostic, UnexpectedInput]]:
    """Where lark read a statement keyword at the start of ``line`` as a name (where a value may
    stand), the statement above was left unfinished (an unclosed '(', an operator with nothing
    after it) and ran into this line's statement: the error is at the keyword. (Its diagnostic,
    the error of the text before the line), or None where that text is whole statements."""
    before_text = text[:offset - column + 1]
    if _unterminated_comment(before_text) is not None:
        return None  # the line is inside a block comment
    try:
        _parser().parse(before_text)
    except UnexpectedInput as before:
        if not isinstance(before, UnexpectedEOF) and getattr(getattr(before, "token", None), "type", None) != "$END":
            return None
        unclosed = _unclosed(text, len(before_text))
        expected = set(getattr(before, "expected", None) or getattr(before, "accepts", None) or ())
        message = f"unexpected '{keyword}': {unclosed}" if unclosed else \
            f"unexpected '{keyword}'" + _describe_expected(expected)
        return Diagnostic(ERROR, message, Span(line, column, line, column + len(keyword))), before
    return None


def _ran_into_keyword(error: UnexpectedInput, text: str,
                      first_line: int) -> Optional[tuple[Diagnostic, UnexpectedInput, int]]:
    """A syntax error that lark found after it had read a statement keyword as a name (at ``let
    r = 0.1``'s 'r', or at its '=', read as a scene ``r``): the error at that keyword instead."""
    if not isinstance(error, (UnexpectedToken, UnexpectedEOF)) or _unterminated_comment(text) is not None:
        return None
    token = getattr(error, "token", None)
    stopped = token.start_pos if isinstance(token, Token) and token.type != "$END" and token.start_pos is not None \
        else len(text)
    stack = _value_stack(error)
    starts = [s.span for item in stack for s in (item if isinstance(item, list) else [item])
              if isinstance(s, _STATEMENT_TYPES)]
    rest = [item for item in stack if not isinstance(item, (list, *_STATEMENT_TYPES))]
    if rest:
        starts.append(_span_of(rest[0]))
    return _keyword_read_as_name(starts, text, first_line, stopped)


def _keyword_read_as_name(starts, text: str, first_line: int,
                          stop: Optional[int] = None) -> Optional[tuple[Diagnostic, UnexpectedInput, int]]:
    """A line from ``first_line`` on (up to offset ``stop``) that begins a statement where none of
    the statements read (the spans ``starts``) starts: lark read its keyword as a name, as in
    ``let size = 2 *`` above ``light point(...)`` (``2 * light`` and a scene ``point(...)``).
    (The diagnostic at that keyword, the error of the text before it, its line) or None."""
    line_starts = [0, *itertools.accumulate(len(piece) + 1 for piece in text.split("\n"))]
    statement_offsets = {line_starts[span.line - 1] + span.column - 1 for span in starts}
    end = len(text) if stop is None else stop
    for match in _KEYWORD_LINE.finditer(text, line_starts[first_line - 1]):
        offset = match.start(match.lastindex)
        if offset >= end:
            break
        if offset not in statement_offsets:
            line = bisect.bisect_right(line_starts, offset)
            found = _unfinished_before(text, offset, line, offset - line_starts[line - 1] + 1, match[match.lastindex])
            if found is not None:
                return (*found, line)
    return None


def _blank_comments(text: str) -> str:
    """``text`` with its comments blanked to spaces (line ends kept): offsets and lines stay."""
    return _COMMENTS.sub(lambda comment: re.sub(r"[^\n]", " ", comment[0]), text)


def _alias_from_next_line(statements, text: str,
                          scene_elsewhere: bool = True) -> Optional[tuple[Diagnostic, int, int]]:
    """An ``import "..." as`` that ends its line, whose alias lark took from a later line that
    goes on after it (``sphere(1)`` below: the alias 'sphere', then a scene ``(1)``) or that holds
    the file's only scene (no statement read is a scene and ``scene_elsewhere`` is False): the
    alias was left out, and that line is a statement of its own. (The diagnostic just after the
    'as', the import's index in ``statements``, the alias's line), or None. An alias alone on a
    line of its own below a file with a scene (``as`` then ``shapes``) is still an alias."""
    line_starts = None
    has_scene = scene_elsewhere or any(isinstance(s, sx.SceneStatement) for s in statements)
    for index, statement in enumerate(statements):
        if not isinstance(statement, sx.Import) or statement.alias_span is None \
                or statement.alias_span.line == statement.path_span.end_line:
            continue
        if line_starts is None:
            line_starts = [0, *itertools.accumulate(len(piece) + 1 for piece in text.split("\n"))]
        path, alias = statement.path_span, statement.alias_span
        path_end = line_starts[path.end_line - 1] + path.end_column - 1
        alias_start = line_starts[alias.line - 1] + alias.column - 1
        keyword = _blank_comments(text[path_end:alias_start]).find("as")
        if keyword < 0:
            continue
        as_line, as_column = _position(text, path_end + keyword)
        if as_line == alias.line:
            continue
        line_end = text.find("\n", alias_start)
        rest = text[alias_start + len(statement.alias):len(text) if line_end < 0 else line_end]
        if _blank_comments(rest).strip() or not has_scene:
            return Diagnostic(ERROR, "expected a name after 'as'", Span.point(as_line, as_column + 2)), index, alias.line
    return None


def _completed(error: UnexpectedInput) -> list:
    """The statements the parser had completed when it stopped at ``error``."""
    return _completed_prefix(_value_stack(error))[0]


def _completed_prefix(stack: list) -> tuple[list, int]:
    """The completed statements at the bottom of the parser's value stack, and how many of the
    stack's items hold them."""
    statements: list = []
    index = 0
    while index < len(stack):
        item = stack[index]
        if isinstance(item, list) and all(isinstance(s, _STATEMENT_TYPES) for s in item):
            statements.extend(item)
        elif isinstance(item, _STATEMENT_TYPES):
            statements.append(item)
        else:
            break
        index += 1
    return statements, index


# '@ NAME(' on one line: a tag given arguments (``@ material(color: ...)``, a material written
# inline); '@ id (1)' is a tag by id, its number in parentheses.
_TAG_CALL = re.compile(r"@[ \t]*(?!id\b)([A-Za-z_][A-Za-z0-9_]*)[ \t]*\(")


def _tag_calls(text: str) -> list[tuple[Diagnostic, _Patch]]:
    """Each ``shape @ NAME(...)`` of the text: its error, and a patch that blanks the
    parenthesised part (line ends kept), so that ``shape @ NAME`` is read and what follows."""
    blanked = _blank_comments(text)
    found = []
    for match in _TAG_CALL.finditer(blanked):
        opening = match.end() - 1
        depth, closing = 0, None
        for index in range(opening, len(blanked)):
            depth += (blanked[index] == "(") - (blanked[index] == ")")
            if depth == 0:
                closing = index
                break
        if closing is None:
            continue  # never closed: that error is the parser's
        name = match[1]
        line, column = _position(text, match.start(1))
        end_line, end_column = _position(text, closing + 1)
        if name == "material":
            message = ("'@' takes the name of a material, not material(...): declare it on a line of its own, "
                       "material gold = material(...), and write @ gold")
        else:
            message = f"'@ {name}' takes no arguments: it names a material, declared with material {name} = material(...)"
        # (One patch per line of the parentheses: each blanks its part, line ends kept.)
        found.append((Diagnostic(ERROR, message, Span(line, column, end_line, end_column)),
                      [(*_position(text, start), re.sub(r"[^\n]", " ", text[start:stop]))
                       for start, stop in _line_pieces(text, opening, closing + 1)]))
    return found


def _line_pieces(text: str, start: int, stop: int) -> list[tuple[int, int]]:
    """The offsets [start, stop) split at line ends (each piece within one line)."""
    pieces = []
    while start < stop:
        newline = text.find("\n", start, stop)
        end = stop if newline < 0 else newline
        if end > start:
            pieces.append((start, end))
        start = end + 1 if newline >= 0 else stop
    return pieces


def _recovered(error: UnexpectedInput, where: Span, text: str = "") -> list:
    """The statements the parser completed before ``error``, and a placeholder (with a
    :class:`sx.Broken` value) for the one it was reading: a ``let`` or a material keeps its
    name, so that uses of the name are not reported as unknown."""
    stack = _value_stack(error)
    statements, index = _completed_prefix(stack)
    rest = stack[index:]
    if not rest:
        return statements
    span = _span_of(rest[0]).to(where)
    first, second = rest[0], rest[1] if len(rest) > 1 else None
    named = isinstance(second, Token) and second.type == "NAME"
    token = getattr(error, "token", None)
    if len(rest) == 1 and isinstance(first, Token) and first.type == "NAME" and token is not None and token.type == "EQUAL":
        statements.append(sx.Let(str(first), _token_span(first), sx.Broken(span), span))  # 'a = ...': let left out
    elif isinstance(first, Token) and first.type == "LET" and named and len(rest) == 4 and token is not None \
            and token.type == "COMMA" and not isinstance(rest[3], (Token, list)) and text:
        # 'let a = 1, b = 2': a is bound to its value, and each name after a comma as a broken let.
        statements.append(sx.Let(str(second), _token_span(second), rest[3], _span_of(first).to(rest[3].span)))
        offset = token.start_pos
        while (more := _MORE_BINDINGS.match(text, offset)) is not None:
            line, column = _position(text, more.start(1))
            name_span = Span(line, column, line, column + len(more[1]))
            statements.append(sx.Let(more[1], name_span, sx.Broken(name_span), name_span))
            offset = _skip_value(text, more.end())
    elif isinstance(first, Token) and first.type in ("LET", "PARAM", "DEF"):
        if named:  # (a broken def's calls are then quiet, as the uses of a broken let are)
            statements.append(sx.Let(str(second), _token_span(second), sx.Broken(span), span))
    elif isinstance(first, Token) and first.type == "MATERIAL":
        if named:
            statements.append(sx.MaterialStatement(sx.Name(str(second), _token_span(second)), sx.Broken(span), span))
    elif not (isinstance(first, Token) and first.type in ("LIGHT", "CAMERA", "MARCHER", "LOOK", "DEF", "IMPORT")):
        statements.append(sx.SceneStatement(sx.Broken(span), span))
    return statements


def _skip_value(text: str, offset: int) -> int:
    """The offset of the next ',' outside parentheses on the line from ``offset`` (or the line's end)."""
    depth = 0
    while offset < len(text) and text[offset] != "\n":
        char = text[offset]
        if char == "," and depth == 0:
            return offset
        depth += (char == "(") - (char == ")")
        offset += 1
    return offset


class SyntaxErrors(CompileError):
    """Syntax errors, with the module recovered around them.

    ``recovered`` holds the statements that parsed (and placeholders for those that did
    not), so that the checker can report their errors too; it is None where the parser
    gave up early (too many errors). ``patched`` are the places the recovery rewrote (a
    habit such as ``name=value``): a checker's error there would repeat the syntax error.
    """

    def __init__(self, diagnostics, recovered: Optional[sx.Module], patched: tuple[Span, ...]):
        super().__init__(diagnostics)
        self.recovered = recovered
        self.patched = patched


def _text_from(source: SourceFile, first_line: int) -> str:
    """The text from ``first_line`` on, with earlier lines blanked so line numbers stay as in the file."""
    if first_line == 1:
        return source.text
    return "\n" * (first_line - 1) + "\n".join(source.text.split("\n")[first_line - 1:])


def parse_source(source: SourceFile) -> sx.Module:
    """Parse a file; raise :class:`CompileError` with every syntax error found."""
    if "\x00" in source.text:
        index = source.text.index("\x00")
        line = source.text.count("\n", 0, index) + 1
        column = index - (source.text.rfind("\n", 0, index) + 1) + 1
        raise CompileError([Diagnostic(ERROR, "the file contains a NUL byte (is it a text file?)", Span.point(line, column))])
    fast = _table_parser().parse(source.text)
    tags = _tag_calls(source.text) if "@" in source.text else []
    if fast is not None and not tags and _keyword_read_as_name([s.span for s in fast], source.text, 1) is None \
            and _alias_from_next_line(fast, source.text, scene_elsewhere=False) is None:
        return sx.Module(fast, source)

    diagnostics: list[Diagnostic] = []
    statements: list = []
    patched: list[Span] = []
    original = source
    for diagnostic, pieces in tags:
        diagnostics.append(diagnostic)
        patched.append(diagnostic.span)
        for line, column, blank in pieces:
            source = SourceFile(_apply(source.text, _Patch(line, column, blank)), source.filename)
    lost_text = False  # lines skipped after an error, where the scene may have been
    first_line: int | None = 1
    while first_line is not None:
        if len(diagnostics) >= MAX_SYNTAX_ERRORS:
            raise SyntaxErrors(diagnostics, None, tuple(patched))
        text = _text_from(source, first_line)
        try:
            parsed = _parser().parse(text)
        except UnexpectedInput as error:
            completed = _completed(error)
            alias = _alias_from_next_line(completed, text)
            if alias is not None:  # (the import's statement is dropped, as a broken import's is)
                diagnostic, index, first_line = alias
                diagnostics.append(diagnostic)
                statements.extend(completed[:index])
                continue
            ran_into = _ran_into_keyword(error, text, first_line)
            if ran_into is not None:
                diagnostic, before, first_line = ran_into
                diagnostics.append(diagnostic)
                statements.extend(_recovered(before, diagnostic.span))
                continue
            habit = _habit(error, text)
            if habit is not None and habit[1] is not None:
                diagnostic, patch = habit
                diagnostics.append(diagnostic)
                patched.append(diagnostic.span)
                if patch.replacement.startswith("."):  # v[0] read as v.x: the member's name is patched too
                    patched.append(Span.point(patch.line, patch.column + 1))
                source = SourceFile(_apply(source.text, patch), source.filename)
                continue
            diagnostic = habit[0] if habit is not None else _syntax_error(error, text)
            diagnostics.append(diagnostic)
            token = getattr(error, "token", None)  # where the parser stopped, which a habit's message may not name
            where = _token_span(token) if isinstance(token, Token) and token.line is not None else diagnostic.span
            statements.extend(_recovered(error, diagnostic.span, text))
            first_line = _resync_line(source, where, first_line)
            lines = source.lines()
            skipped = lines[diagnostic.span.line:len(lines) if first_line is None else first_line - 1]
            lost_text = lost_text or bool(_COMMENTS.sub("", "\n".join(skipped)).strip())
            continue
        alias = _alias_from_next_line(parsed, text, scene_elsewhere=any(
            isinstance(s, sx.SceneStatement) for s in statements))
        if alias is not None:
            diagnostic, index, first_line = alias
            diagnostics.append(diagnostic)
            statements.extend(parsed[:index])
            continue
        ran_into = _keyword_read_as_name([s.span for s in parsed], text, first_line)
        if ran_into is not None:
            diagnostic, before, first_line = ran_into
            diagnostics.append(diagnostic)
            statements.extend(_recovered(before, diagnostic.span))
            continue
        if first_line == 1 and not diagnostics:
            raise AssertionError("lark parses a text that the table parser rejects")
        statements.extend(parsed)
        break
    if diagnostics:
        raise SyntaxErrors(diagnostics, _recovered_module(statements, original, lost_text), tuple(patched))
    return sx.Module(tuple(statements), source)


def _recovered_module(statements: list, source: SourceFile, lost_text: bool) -> sx.Module:
    """The statements around the syntax errors, each name bound once.

    A placeholder let for a name bound before would add an error of its own; a file whose
    scene may have been in the lines skipped after an error gets a placeholder scene, not
    a "no scene" error.
    """
    kept, bound = [], set()
    for statement in statements:
        if isinstance(statement, sx.Let) and isinstance(statement.value, sx.Broken) and statement.name in bound:
            continue
        if isinstance(statement, sx.Let):
            bound.add(statement.name)
        kept.append(statement)
    if lost_text and not any(isinstance(s, sx.SceneStatement) for s in kept):
        end = source.end()
        kept.append(sx.SceneStatement(sx.Broken(end), end))
    return sx.Module(tuple(kept), source)


def parse(text: str, filename: str = "<input>") -> sx.Module:
    """Parse scene text into a syntax tree (see :mod:`sdflang.syntax`)."""
    return parse_source(SourceFile(text, filename))


@dataclass(frozen=True)
class Comment:
    """A comment of the source: its text as written (``// ...`` or ``/* ... */``) and its span."""

    text: str
    span: Span


_COMMENT_TERMINALS = frozenset({"LINE_COMMENT", "BLOCK_COMMENT"})


def comments(source: SourceFile) -> tuple[Comment, ...]:
    """The comments of a file in order, split by the grammar's own terminals (a ``//``
    inside a block comment is part of it, and the other way round). The parser drops
    them; the formatter (sdflang.fmt) and the editor tools keep them."""
    return tuple(Comment(token[1], Span(token[2], token[3], token[4], token[5]))
                 for token in _table_parser().comments(source.text, _COMMENT_TERMINALS))
