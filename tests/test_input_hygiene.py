"""Input hygiene (issue 19, findings 8-10): what a number is made of, where a byte order mark
may stand, and what the nesting limit counts, as docs/language.md says."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

import sdflang
from sdflang.check import MAX_NESTING, NESTING_COUNTS

LANGUAGE_DOC = Path(__file__).resolve().parent.parent / "docs" / "language.md"

# Decimal digits of other scripts: full-width, Arabic-Indic, Devanagari, Bengali, Thai.
OTHER_DIGITS = ["０.２", "٠.٢", "०.२", "০.২", "๐.๒", "0.２"]


def _errors(text: str) -> list:
    with pytest.raises(sdflang.CompileError) as raised:
        sdflang.compile(text, target="sdf")
    return [(d.span.line, d.span.column, d.message) for d in raised.value.diagnostics]


@pytest.mark.parametrize("number", OTHER_DIGITS)
def test_numbers_take_only_ascii_digits(number):
    first = next(i for i, ch in enumerate(number) if not ch.isascii())
    errors = _errors(f"sphere({number})")
    assert errors[0][:2] == (1, 8 + first)
    assert errors[0][2] == f"unexpected character '{number[first]}' (numbers use only the ASCII digits 0-9)"


def test_names_still_reject_other_digits_and_ascii_numbers_still_work():
    assert _errors("let r٢ = 0.2\nsphere(r٢)")[0][:2] == (1, 6)
    assert "sdSphere(p, 0.2)" in sdflang.compile("sphere(0.2e0)", target="sdf").glsl


def test_one_byte_order_mark_at_the_start_is_accepted():
    assert sdflang.compile("\ufeffsphere(0.2)", target="sdf").glsl == sdflang.compile("sphere(0.2)", target="sdf").glsl


@pytest.mark.parametrize("text, where", [
    ("\ufeff\ufeffsphere(0.2)", (1, 1)),
    ("sphere(0.2)\ufeff", (1, 12)),
    ("sphere(\ufeff0.2)", (1, 8)),
    ("sphere(0.2)\n\ufeff", (2, 1)),
])
def test_a_byte_order_mark_anywhere_else_is_an_error(text, where):
    errors = _errors(text)
    assert errors[0][:2] == where and errors[0][2].startswith("unexpected character"), errors


def test_the_command_line_accepts_exactly_one_byte_order_mark(tmp_path):
    path = tmp_path / "scene.sdf"
    for boms, status in ((1, 0), (2, 1)):
        path.write_bytes(b"\xef\xbb\xbf" * boms + b"sphere(0.2)\n")
        result = subprocess.run([sys.executable, "-m", "sdflang", "check", str(path)], capture_output=True, text=True)
        assert result.returncode == status, result.stderr
        if status:
            assert result.stderr.startswith(f"{path}:1:1: error: unexpected character"), result.stderr


def test_the_nesting_limit_counts_what_the_docs_say():
    # Calls and operators count; parentheses that only group do not (they leave no node).
    doc = " ".join(LANGUAGE_DOC.read_text(encoding="utf-8").split())
    assert f"nested more than {MAX_NESTING} levels deep ({NESTING_COUNTS}" in doc
    too_deep = "sphere(" + "abs(" * (MAX_NESTING + 1) + "0.1" + ")" * (MAX_NESTING + 2)
    (line, column, message), = _errors(too_deep)
    assert f"more than {MAX_NESTING} levels of {NESTING_COUNTS}" in message
    grouped = "sphere(" + "(" * (5 * MAX_NESTING) + "0.1" + ")" * (5 * MAX_NESTING + 1)
    assert "sdSphere(p, 0.1)" in sdflang.compile(grouped, target="sdf").glsl
    assert not re.search(r"parenthes[ie]s\)", message)
