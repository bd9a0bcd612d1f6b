"""The table parser (sdflang.table_parser) accepts exactly what lark accepts, with the same tree.

lark parses the grammar's text with its own lexer, LALR loop and the _ToSyntax transformer; the
table parser runs lark's tables with its own lexer, keyword rule, shortcut for pass-on
reductions and builders. Random token
soups (names, keywords in and out of place, numbers, punctuation, comments, stray
characters) and every example file must give: both reject, or both accept with equal
syntax trees.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lark.exceptions import UnexpectedInput

parse_module = importlib.import_module("sdflang.parse")

EXAMPLES = sorted((Path(__file__).resolve().parent.parent / "examples").rglob("*.sdf"))

PIECES = [
    "sphere", "box", "union", "translate", "a", "r2", "_x", "let", "id", "material", "light", "camera",
    "marcher", "letter", "identity", "0", "0.2", ".5", "3.", "1e3", "2.5E+2", "1e", "(", ")", ",", ":",
    "=", "+", "-", "*", "/", "@", " ", "\n", "\t", "// note\n", "/* block */", "/* two\nlines */",
    "\r\n", "#", "é", "def", "import", "as", ".", '"lib.sdf"', '"', "xz", "number",
]


def _lark_tree(text: str):
    """lark's own parse of the text, through its _ToSyntax transformer (None when lark rejects it)."""
    try:
        return parse_module._parser().parse(text)
    except UnexpectedInput:
        return None


def _same(text: str) -> None:
    fast = parse_module._table_parser().parse(text)
    slow = _lark_tree(text)
    assert (fast is None) == (slow is None), f"{text!r}: table parser {'rejects' if fast is None else 'accepts'}"
    assert fast == slow, text


@settings(max_examples=600, deadline=None)
@given(st.lists(st.sampled_from(PIECES), max_size=30))
def test_random_token_soups_parse_alike(pieces):
    _same("".join(pieces))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(PIECES), max_size=12))
def test_random_statements_parse_alike(pieces):
    # Mostly well-formed files: a let, a scene with the random pieces inside a call, settings.
    _same("let a = 0.2\nunion(sphere(a), " + "".join(pieces) + ")\ncamera(fov: 1)\n")
    _same("let " + "".join(pieces) + " = 1\nsphere(0.2) @ id 1")
    _same('import "lib.sdf" as s\ndef f(r: number = 0.1, ' + "".join(pieces) + ") = s.g(r).x\nf(v.xz)")


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_examples_parse_alike(path):
    text = path.read_text(encoding="utf-8")
    assert parse_module._table_parser().parse(text) is not None
    _same(text)
