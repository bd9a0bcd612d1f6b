"""lark's LALR tables run by a small loop of our own: the fast path of parsing.

lark builds the LALR(1) tables from ``grammar/sdflang.lark`` (the reference of the
syntax); its own parser, with a lexer that creates a ``Token`` object per token and
a callback per reduction, spent about a second on a 10,000-node scene. Here:

* one regular expression made of the grammar's terminals (in lark's order of
  precedence) splits the text, and a token is a plain tuple
  ``(type, text, line, column, end_line, end_column)``;
* a keyword (``let``, ``id``, ...) is a keyword only in a parser state that accepts
  it, as with lark's contextual lexer, and a name otherwise;
* reductions of rules that only pass their one child on (``?sum: product``) change
  the state and nothing else; the other rules call a builder of
  :mod:`sdflang.parse`, which makes the syntax nodes.

Any text this loop cannot parse returns ``None``: the caller parses it again with
lark, whose exceptions give the diagnostics. The two agree on every text (tested).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable, Optional

from lark import Lark
from lark.parsers.lalr_analysis import Shift

Token = tuple  # (type, text, line, column, end_line, end_column)


@dataclass(frozen=True)
class _Rule:
    size: int
    origin: str
    build: Optional[Callable[[list], object]]  # None: the rule passes its one child on


class TableParser:
    """Parses text with the tables of ``lark`` and the node builders ``builders``.

    ``builders`` maps a rule's name (its alias, else its own name) to a function of
    the rule's children (tokens as tuples, nodes as built).
    """

    def __init__(self, lark: Lark, builders: dict[str, Callable[[list], object]]):
        table = lark.parser.parser.parser.parse_table
        self._start = table.start_states["start"]
        self._end = table.end_states["start"]
        rules: dict = {}
        self._rules: list[_Rule] = []
        # Per state (a list indexed by state), its actions: an int shifts to (or goes to) that
        # state; a reduction is the tuple (size, origin, build, rule index) of its rule (build
        # None: the rule passes its one child on).
        self._states: list[dict[str, object]] = [{} for _ in range(max(table.states) + 1)]
        for state, actions in table.states.items():
            coded = {}
            for symbol, (action, arg) in actions.items():
                # lark's names are often its Token class (a str with a slow __eq__): plain str here.
                symbol = str(symbol)
                if action is Shift:
                    coded[symbol] = arg
                    continue
                if arg not in rules:
                    rules[arg] = len(self._rules)
                    self._rules.append(self._rule(arg, builders))
                rule = self._rules[rules[arg]]
                coded[symbol] = (rule.size, rule.origin, rule.build, rules[arg])
            self._states[state] = coded
        self._passes_on: dict[tuple[int, int, str], int] = {}
        self._ignore = frozenset(str(name) for name in lark.lexer_conf.ignore)
        self._keywords, self._pattern, self._punctuation = self._lexer(lark)

    @staticmethod
    def _rule(rule, builders) -> _Rule:
        name = rule.alias or rule.origin.name
        passes_on = rule.options.expand1 and not rule.alias and len(rule.expansion) == 1
        if passes_on:
            return _Rule(1, str(rule.origin.name), None)
        if name not in builders:
            raise ValueError(f"the grammar's rule '{name}' has no builder")
        return _Rule(len(rule.expansion), str(rule.origin.name), builders[name])

    @staticmethod
    def _lexer(lark: Lark):
        """(keyword text -> type, the pattern of every other terminal as lark orders them, the
        one-character terminals' text -> type).

        The one-character terminals (punctuation) come last in lark's order; they are one
        character class of the pattern, typed by their text, so a ``(`` is not tried against
        the ten other punctuation patterns first. Groups inside a terminal's pattern do not
        capture (the match's last group names its terminal)."""
        terminals = list(lark.terminals)
        regexps = [t for t in terminals if t.pattern.type == "re"]
        keywords = {}
        others = []
        for terminal in terminals:
            if terminal.pattern.type == "str" and any(
                    re.fullmatch(r.pattern.to_regexp(), terminal.pattern.value) for r in regexps):
                keywords[str(terminal.pattern.value)] = str(terminal.name)
            else:
                others.append(terminal)
        # lark's order: priority, then the longest possible match, then the longest pattern.
        others.sort(key=lambda t: (-t.priority, -t.pattern.max_width, -len(t.pattern.value), t.name))
        single = [t for t in others if t.pattern.type == "str" and len(t.pattern.value) == 1]
        if single and others[-len(single):] == single:
            others = others[:-len(single)]
        else:
            single = []  # not last in lark's order: each keeps its own place
        alternatives = [f"(?P<{t.name}>{_non_capturing(t.pattern.to_regexp())})" for t in others]
        if single:
            alternatives.append("(?P<_PUNCTUATION>[" + "".join(re.escape(t.pattern.value) for t in single) + "])")
        pattern = re.compile("|".join(alternatives + ["(?P<_UNKNOWN>.)"]), re.DOTALL)
        assert pattern.groups == len(alternatives) + 1, "a terminal's pattern kept a capturing group"
        return keywords, pattern, {str(t.pattern.value): str(t.name) for t in single}

    def tokens(self, text: str) -> Optional[list[Token]]:
        """The tokens of the text (ignored ones dropped), or None at a character no terminal matches."""
        out = []
        append = out.append
        ignore = self._ignore
        punctuation = self._punctuation
        line, line_start = 1, 0
        for match in self._pattern.finditer(text):
            kind = match.lastgroup
            value = match.group()
            if kind == "_PUNCTUATION":
                kind = punctuation[value]
            elif kind in ignore:
                if "\n" in value:
                    start = match.start()
                    line += value.count("\n")
                    line_start = start + value.rindex("\n") + 1
                continue
            elif kind == "_UNKNOWN":
                return None
            column = match.start() - line_start + 1
            append((kind, value, line, column, line, column + len(value)))
        return out

    def comments(self, text: str, kinds: frozenset[str]) -> list[Token]:
        """The tokens of the ignored terminals named in ``kinds`` (the comments), split as
        :meth:`tokens` splits the text; a token's end is where its last line ends."""
        out = []
        line, line_start = 1, 0
        for match in self._pattern.finditer(text):
            kind, value = match.lastgroup, match.group()
            if kind == "_PUNCTUATION":
                kind = self._punctuation[value]
            if kind in kinds:
                column = match.start() - line_start + 1
                if "\n" in value:
                    end_line = line + value.count("\n")
                    end_column = len(value) - value.rindex("\n")
                else:
                    end_line, end_column = line, column + len(value)
                out.append((kind, value, line, column, end_line, end_column))
            if "\n" in value:
                line += value.count("\n")
                line_start = match.start() + value.rindex("\n") + 1
        return out

    def parse(self, text: str):
        """The value the start rule builds, or None when the text has a syntax error."""
        tokens = self.tokens(text)
        if tokens is None:
            return None
        states, keywords = self._states, self._keywords
        passes_on = self._passes_on
        state_stack = [self._start]
        value_stack: list = []
        end = self._end
        tokens.append(("$END", "", 0, 0, 0, 0))
        push_state, push_value = state_stack.append, value_stack.append
        for token in tokens:
            kind = token[0]
            actions = states[state_stack[-1]]
            if kind == "NAME" and token[1] in keywords and keywords[token[1]] in actions:
                kind = keywords[token[1]]
                token = (kind, *token[1:])
            while True:
                action = actions.get(kind)
                if type(action) is int:
                    push_state(action)
                    push_value(token)
                    break
                if action is None:
                    return None
                size, origin, build, _ = action
                if build is None:
                    # A chain of rules that pass their child on (atom -> unary -> ... -> expr):
                    # one look-up of where it ends, by the states below and on top and the token.
                    key = (state_stack[-2], state_stack[-1], kind)
                    top = passes_on.get(key)
                    if top is None:
                        top = passes_on[key] = self._pass_on(key)
                    state_stack[-1] = top
                else:
                    if size:
                        children = value_stack[-size:]
                        del state_stack[-size:]
                        del value_stack[-size:]
                        push_value(build(children))
                    else:
                        push_value(build([]))
                    push_state(states[state_stack[-1]][origin])
                if kind == "$END" and state_stack[-1] == end:
                    return value_stack[-1]
                actions = states[state_stack[-1]]
        return None

    def _pass_on(self, key) -> int:
        """The top state after every pass-on reduction from (state below, top state, token kind)."""
        below, top, kind = key
        while True:
            action = self._states[top].get(kind)
            if type(action) is not tuple or action[2] is not None or top == self._end:
                return top
            top = self._states[below][action[1]]


def _non_capturing(pattern: str) -> str:
    """A regular expression's groups made non-capturing (escapes and character classes kept)."""
    out = []
    index, in_class = 0, False
    while index < len(pattern):
        character = pattern[index]
        if character == "\\":
            out.append(pattern[index:index + 2])
            index += 2
            continue
        if in_class:
            in_class = character != "]"
        elif character == "[":
            in_class = True
            if pattern.startswith("[]", index) or pattern.startswith("[^]", index):
                step = 2 if pattern[index + 1] == "]" else 3  # a ']' first in a class is the character
                out.append(pattern[index:index + step])
                index += step
                continue
        elif character == "(" and not pattern.startswith("(?", index):
            out.append("(?:")
            index += 1
            continue
        out.append(character)
        index += 1
    return "".join(out)
