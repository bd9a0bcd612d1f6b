"""Property-based robustness: random text and mutated examples give clean results only.

Through the API, ``sdflang.compile`` either succeeds or raises ``sdflang.CompileError``
whose diagnostics all lie inside the file; anything else (another exception, a
diagnostic at a position the file does not have) fails. A smaller number of cases goes
through the CLI as a subprocess: exit 0 or 1, never a traceback, every stderr line a
diagnostic, a source line or a caret line.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sdflang

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").rglob("*.sdf"))
# Self-contained examples only: the mutated texts are compiled without a file, where an
# import of a file beside the example cannot resolve.
EXAMPLE_TEXTS = [text for text in (path.read_text(encoding="utf-8") for path in EXAMPLES) if "import \"" not in text]

# Pieces of the language and its neighbourhood, for token soups and insertions.
VOCABULARY = [
    "(", ")", ",", ":", "=", "+", "-", "*", "/", "@", "id", "let", "\n", " ", "//", "/*", "*/",
    "0", "1", "0.3", ".5", "1e-3", "1e39", "1e999", "-1", "pi", "tau", "time", "x", "y", "z",
    "sphere", "box", "circle", "rect", "union", "subtract", "translate", "rotXZ", "deform",
    "smooth_union", "k:", "sin", "sqrt", "a", "b", "(0, 0)", "(0, 0, 0)", "(1, 2, 3, 4)",
    "\t", "\r\n", "\x00", "\ufeff", "é", "$", "#", "\"", "'", "\\", "\u2028", "\x0c",
]

TOKEN = re.compile(r"//[^\n]*|/\*.*?\*/|[A-Za-z_][A-Za-z0-9_]*|\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+|\s+|.", re.S)


def tokens(text: str) -> list[str]:
    return TOKEN.findall(text)


@st.composite
def mutated_example(draw) -> str:
    """An example file with a few token and character edits: deletions, insertions, swaps."""
    pieces = tokens(draw(st.sampled_from(EXAMPLE_TEXTS)))
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["delete", "insert", "swap", "duplicate", "char_delete", "char_insert"]))
        if not pieces:
            pieces = [draw(st.sampled_from(VOCABULARY))]
            continue
        i = draw(st.integers(0, len(pieces) - 1))
        if kind == "delete":
            del pieces[i]
        elif kind == "insert":
            pieces.insert(i, draw(st.sampled_from(VOCABULARY)))
        elif kind == "swap":
            j = draw(st.integers(0, len(pieces) - 1))
            pieces[i], pieces[j] = pieces[j], pieces[i]
        elif kind == "duplicate":
            j = draw(st.integers(i, len(pieces)))
            pieces[j:j] = pieces[i:j]
        else:
            text = pieces[i]
            k = draw(st.integers(0, len(text)))
            if kind == "char_delete":
                pieces[i] = text[:k] + text[k + 1:]
            else:
                pieces[i] = text[:k] + draw(st.characters()) + text[k:]
    return "".join(pieces)


token_soup = st.lists(st.sampled_from(VOCABULARY), max_size=40).map("".join)
any_text = st.one_of(st.text(max_size=200), token_soup, mutated_example())


def lines_of(text: str) -> list[str]:
    """The lines as diagnostics number them (a leading BOM is not part of the text)."""
    if text.startswith("\ufeff"):
        text = text[1:]
    return [line[:-1] if line.endswith("\r") else line for line in text.split("\n")]


def assert_inside(diagnostics, text: str) -> None:
    lines = lines_of(text)
    for diagnostic in diagnostics:
        span = diagnostic.span
        assert diagnostic.severity in ("error", "warning", "note")
        assert diagnostic.message and "\n" not in diagnostic.message
        assert 1 <= span.line <= len(lines), (diagnostic, len(lines))
        assert 1 <= span.column <= len(lines[span.line - 1]) + 1, (diagnostic, lines[span.line - 1])


def compile_cleanly(text: str) -> None:
    for target in ("sdf", "shadertoy"):
        try:
            result = sdflang.compile(text, target=target)
        except sdflang.CompileError as error:
            assert error.diagnostics
            assert any(d.severity == "error" for d in error.diagnostics)
            assert_inside(error.diagnostics, text)
            continue
        assert "sceneSDF" in result.glsl
        assert_inside(result.diagnostics, text)
        assert not any(d.severity == "error" for d in result.diagnostics)


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(any_text)
def test_compile_gives_glsl_or_clean_diagnostics(text):
    compile_cleanly(text)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_example())
def test_mutated_examples_give_glsl_or_clean_diagnostics(text):
    compile_cleanly(text)


def test_examples_themselves_compile():
    # The mutation test starts from these: they must compile as written.
    assert EXAMPLE_TEXTS
    for text in EXAMPLE_TEXTS:
        compile_cleanly(text)
        sdflang.compile(text)


STDERR_LINE = re.compile(r"^(<stdin>:\d+:\d+: (error|warning|note): .+|    .*)$")


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(mutated_example(), st.binary(max_size=200), token_soup.map(lambda t: t.encode("utf-8"))))
def test_cli_exits_cleanly(data):
    if isinstance(data, str):
        data = data.encode("utf-8")
    result = subprocess.run(
        [sys.executable, "-m", "sdflang", "compile", "-"], input=data, capture_output=True, timeout=120
    )
    stderr = result.stderr.decode("utf-8")
    assert "Traceback" not in stderr, stderr
    assert result.returncode in (0, 1), stderr
    for line in stderr.splitlines():
        assert STDERR_LINE.match(line), line
    if result.returncode == 1:
        assert re.search(r"^<stdin>:\d+:\d+: error: ", stderr, re.M)
        assert result.stdout == b""
    else:
        assert b"sceneSDF" in result.stdout
