"""``sdflang fmt``: one canonical layout, comments kept, idempotent, and the same GLSL.

Over every example, every file of tests/errors that parses, and a hypothesis corpus of
valid scenes (from tests/test_random_scenes.py's catalogue strategy, plus let bindings
and settings) re-spaced at random with comments between any two tokens:

* formatting twice gives what formatting once gives;
* every comment of the input is in the output, as written, in the same order;
* the GLSL of both targets is the same, line for line, except the source-location
  comments ``// LINE:COL name`` of sceneSDF, which name positions of the file: those
  must point, in the formatted file, at the very name they give;
* the diagnostics (warnings) are the same messages.
"""

from __future__ import annotations

import importlib
import os
import re
import stat
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sdflang
from sdflang.fmt import WIDTH, format_text
from sdflang.source import SourceFile

from test_random_scenes import shapes

parse_module = importlib.import_module("sdflang.parse")

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").rglob("*.sdf"))
ERROR_FILES = sorted((ROOT / "tests" / "errors").glob("*.sdf"))
LOCATION = re.compile(r"\b(\d+):(\d+)\b")
WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def formatted(text: str, filename: str = "scene.sdf") -> str:
    result = format_text(text, filename)
    assert result.ok, [d.message for d in result.diagnostics]
    return result.text


def comment_texts(text: str) -> list[str]:
    return [c.text.rstrip("\r") for c in parse_module.comments(SourceFile(text))]


def glsl_without_locations(glsl: str, text: str) -> tuple[list[str], list[str]]:
    """The GLSL's lines with each ``LINE:COL`` of a comment replaced by ``L:C``, and the
    words of ``text`` at those positions (each must be a name: a call or a statement's keyword)."""
    lines = SourceFile(text).lines()
    out, words = [], []
    for line in glsl.splitlines():
        code, slashes, comment = line.partition("//")
        for match in LOCATION.finditer(comment):
            word = WORD.match(lines[int(match[1]) - 1], int(match[2]) - 1)
            assert word, f"{match[0]} of '{line.strip()}' points at no name in:\n{text}"
            words.append(word[0])
        out.append(code.rstrip() + slashes + LOCATION.sub("L:C", comment))
    return out, words


def diagnostics_seen(diagnostics, text: str) -> list[tuple[str, str, str]]:
    """(severity, message with each LINE:COL as L:C, the word or character where it points)."""
    lines = SourceFile(text).lines()
    seen = []
    for d in diagnostics:
        line = lines[d.span.line - 1] if d.span.line <= len(lines) else ""
        word = WORD.match(line, d.span.column - 1)
        seen.append((d.severity, LOCATION.sub("L:C", d.message), word[0] if word else line[d.span.column - 1:d.span.column]))
    return seen


def assert_same_meaning(original: str, filename: str = "scene.sdf", compiles: bool = False) -> str:
    """Format ``original`` and check everything the module docstring says; the formatted text.
    ``filename`` is where its imports are resolved from; with ``compiles`` it must compile."""
    once = formatted(original)
    assert formatted(once) == once, f"not idempotent:\n{once}"
    assert comment_texts(once) == comment_texts(original)
    for target in ("sdf", "shadertoy"):
        before = sdflang.compile_text(original, filename, target=target)
        after = sdflang.compile_text(once, filename, target=target)
        assert before.ok or not compiles, [d.message for d in before.diagnostics]
        assert diagnostics_seen(before.diagnostics, original) == diagnostics_seen(after.diagnostics, once)
        assert before.ok == after.ok
        if before.ok:
            assert glsl_without_locations(after.glsl, once) == glsl_without_locations(before.glsl, original)
    return once


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: str(p.relative_to(ROOT)))
def test_examples_format_to_the_same_glsl(path):
    once = assert_same_meaning(path.read_text(encoding="utf-8"), str(path), compiles=True)
    assert all(len(line) <= WIDTH for line in once.splitlines() if not line.lstrip().startswith("//"))


def test_every_example_is_in_fmts_layout():
    """Users copy the examples, and an editor that formats on save (the language server formats
    by fmt) would rewrite any example not in fmt's layout."""
    assert len(EXAMPLES) > 50
    unformatted = [str(path.relative_to(ROOT)) for path in EXAMPLES
                   if formatted(path.read_text(encoding="utf-8"), str(path)) != path.read_text(encoding="utf-8")]
    assert unformatted == [], f"not in fmt's layout (run: sdflang fmt FILE): {unformatted}"


@pytest.mark.parametrize("path", ERROR_FILES, ids=lambda p: p.name)
def test_error_files_that_parse_format_to_the_same_diagnostics(path):
    text = path.read_bytes().decode("utf-8", errors="replace")
    try:
        sdflang.parse(text)
    except sdflang.CompileError:
        result = format_text(text, path.name)
        assert not result.ok and result.diagnostics  # syntax errors: reported, no text
        return
    once = formatted(text)
    assert formatted(once) == once
    assert comment_texts(once) == [c.replace("\r", "") for c in comment_texts(text)]
    before = sdflang.check_source(text, path.name)
    after = sdflang.check_source(once, path.name)
    assert diagnostics_seen(before.diagnostics, before.source.text) == diagnostics_seen(after.diagnostics, once)


# --- a corpus of valid scenes in random layouts ------------------------------------------------------

TOKEN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*|[0-9]+\.?[0-9]*(?:[eE][+-]?[0-9]+)?|\.[0-9]+(?:[eE][+-]?[0-9]+)?|\S")
WORDY = re.compile(r"[A-Za-z0-9_.]")
NUMBERS = st.sampled_from(["0.1", "0.25", "2", "1e-1", ".5", "3.0"])


@st.composite
def numeric_expressions(draw, names: list[str], depth: int = 0):
    if depth >= 3 or draw(st.integers(0, 2)) == 0:
        return draw(st.sampled_from(names)) if names and draw(st.booleans()) else draw(NUMBERS)
    kind = draw(st.sampled_from(["+", "-", "*", "/", "neg", "paren", "call"]))
    inner = numeric_expressions(names, depth + 1)
    if kind == "neg":
        return f"-{draw(inner)}"
    if kind == "paren":
        return f"({draw(inner)})"
    if kind == "call":
        return f"{draw(st.sampled_from(['sin', 'cos', 'abs']))}({draw(inner)})"
    divisor = draw(st.sampled_from(["2", "4", "(1 + 1)"])) if kind == "/" else draw(inner)
    return f"({draw(inner)} {kind} {divisor})" if draw(st.booleans()) else f"{draw(inner)} {kind} {divisor}"


@st.composite
def scenes(draw):
    """A valid scene file (one space between tokens): lets (a vector read by swizzles), a def,
    settings, the scene (maybe through the def, maybe tagged)."""
    lines, names = [], []
    if draw(st.booleans()):
        lines.append(f"let v = ({draw(NUMBERS)}, {draw(NUMBERS)}, {draw(NUMBERS)})")
        names += ["v.x", "v.zy.y", "length(v.xz)"]
    if draw(st.booleans()):
        step = draw(st.sampled_from(["", " step 0.05", " step (0.1)"]))
        lines.append(f"param p0 = 0.2 in [{draw(st.sampled_from(['0.1', '-0.5', '0']))}, 0.5]{step}")
        names.append("p0")
    for index in range(draw(st.integers(0, 3))):
        lines.append(f"let n{index} = {draw(numeric_expressions(names))}")
        names.append(f"n{index}")
    dim = draw(st.sampled_from([2, 3]))
    tags = ["id 2", "id (1)"]
    if dim == 3 and draw(st.booleans()):
        lines.append(f"material gold = material(color: (0.9, 0.6, {draw(NUMBERS)}), specular: 0.5,)")
        tags.append("gold")
    if dim == 3 and draw(st.booleans()):
        lines.append(f"light point(position: (1, 2, -1), intensity: {draw(st.sampled_from(['0.5', '0.9']))})")
    if dim == 3 and draw(st.booleans()):
        lines.append(draw(st.sampled_from(["camera(fov: 50)", "marcher()", "marcher(steps: 64, epsilon: 0.001)"])))
    shape = draw(shapes(dim))
    if draw(st.booleans()):
        offset = "(d, 0)" if dim == 2 else "(d, 0, d / 2)"
        lines.append(f"def moved(s, d: number = {draw(NUMBERS)}) = translate(s, {offset})")
        shape = f"moved({shape}, d: {draw(numeric_expressions(names))})" if draw(st.booleans()) else f"moved({shape})"
    if dim == 3 and draw(st.booleans()):
        shape = f"{shape} @ {draw(st.sampled_from(tags))}"
    lines.append(shape)
    return "\n".join(lines) + "\n"


@st.composite
def layouts(draw, text: str):
    """``text`` with each space between tokens replaced by random spacing or comments."""
    tokens = TOKEN.findall(text)
    out = [tokens[0]]
    for previous, token in zip(tokens, tokens[1:]):
        touching_allowed = not (WORDY.match(previous[-1]) and WORDY.match(token[0]))
        choice = draw(st.integers(0, 9))
        if choice == 0 and touching_allowed:
            out.append("")
        elif choice == 1:
            out.append("\n" + " " * draw(st.integers(0, 6)))
        elif choice == 2:
            out.append(" /* c%d */ " % len(out))
        elif choice == 3:
            out.append(" // c%d\n" % len(out))
        elif choice == 4:
            out.append("\n\n\n  ")
        elif choice == 5:
            out.append("\t ")
        else:
            out.append(" ")
        out.append(token)
    return "".join(out) + draw(st.sampled_from(["\n", "", "\n\n", " // end\n", "\n/* tail */"]))


CORPUS_SETTINGS = settings(max_examples=int(os.environ.get("SDFLANG_FMT_EXAMPLES", "60")), deadline=None,
                           suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@CORPUS_SETTINGS
@given(data=st.data())
def test_random_layouts_format_to_the_same_glsl(data):
    text = data.draw(scenes())
    messy = data.draw(layouts(text))
    once = assert_same_meaning(messy)
    if "/*" not in messy and "//" not in messy:  # without comments, the layout is the tree's alone
        assert once == formatted(text)


# --- the layout itself -------------------------------------------------------------------------------


@pytest.mark.parametrize("text, expected", [
    ("let a=1+(2*3)-(4-5)\nsphere(a)", "let a = 1 + 2 * 3 - (4 - 5)\nsphere(a)\n"),
    ("let a = (1 + 2) * -(3)\nlet b = - -a / (a / 2)\nsphere(b)", "let a = (1 + 2) * -3\nlet b = -(-a) / (a / 2)\nsphere(b)\n"),
    ("sphere( (0.2) )@id(1+1)", "sphere(0.2) @ id (1 + 1)\n"),
    ("union(sphere(0.1),box(0.2),)", "union(sphere(0.1), box(0.2))\n"),
    ("marcher( )\ncamera(fov:50,)\nsphere(1)", "marcher()\ncamera(fov: 50)\nsphere(1)\n"),
    ("material 1 = material(color:(1,0,0))\nsphere(1)@id 1", "material 1 = material(color: (1, 0, 0))\nsphere(1) @ id 1\n"),
    ("let a = 1\n\n\n\nsphere(a)\r\n", "let a = 1\n\nsphere(a)\n"),
    ("param r=0.2 in[0.1,0.5]step 0.01\nparam k = 1 in [ 0 , 2 ]\nsphere(r*k)",
     "param r = 0.2 in [0.1, 0.5] step 0.01\nparam k = 1 in [0, 2]\nsphere(r * k)\n"),
    ("", ""),
    ("// only a comment", "// only a comment\n"),
])
def test_canonical_layout(text, expected):
    assert formatted(text) == expected


def test_a_long_call_breaks_one_argument_per_line_and_nested_calls_that_fit_stay_flat():
    text = "union(" + ", ".join(f"translate(sphere(0.1), ({i}, 0.25, -0.5))" for i in range(4)) + ")"
    assert formatted(text) == (
        "union(\n"
        + "".join(f"  translate(sphere(0.1), ({i}, 0.25, -0.5)){',' if i < 3 else ''}\n" for i in range(4))
        + ")\n"
    )


@pytest.mark.parametrize("text, expected", [
    ("def /* c */ f(r) = sphere(r)\nf(1)", "def /* c */ f(r) = sphere(r)\nf(1)\n"),
    ("def f(r /* c */ : number) = sphere(r)\nf(1)", "def f(/* c */ r: number) = sphere(r)\nf(1)\n"),
    ("def f(r: /* c */ number) = sphere(r)\nf(1)", "def f(/* c */ r: number) = sphere(r)\nf(1)\n"),
    ('import "lib.sdf" as s\ns./* c */ball(1)', 'import "lib.sdf" as s\ns./* c */ ball(1)\n'),
])
def test_comments_inside_a_def_head_or_a_member_call_are_kept(text, expected):
    assert assert_same_meaning(text) == expected


def test_comments_stay_next_to_their_items():
    text = ("// head\n\n/* x */ let a = 1 // after a\n"
            "union( // first\n  sphere(a /* r */), box(0.2, /* b */ 0.1),\n  // last\n\n)\n")
    assert formatted(text) == (
        "// head\n\n/* x */ let a = 1 // after a\n"
        "union(\n  // first\n  sphere(a /* r */),\n  box(0.2, /* b */ 0.1)\n  // last\n)\n"
    )


@pytest.mark.parametrize("text, expected", [
    ("let a = (0.1\n)\nsphere(a)", "let a = 0.1\nsphere(a)\n"),
    ("let a = (0.1 // c\n)\nsphere(a)", "let a = 0.1 // c\nsphere(a)\n"),
    ("let a = (0.1\n// c\n)\nsphere(a)", "let a = 0.1\n// c\nsphere(a)\n"),
    ("let a = (0.1\n)\n\nsphere(a)", "let a = 0.1\n\nsphere(a)\n"),
    ("let a = ((0.1\n)\n  \t\n)\nsphere(a)", "let a = 0.1\n\nsphere(a)\n"),
])
def test_a_blank_line_between_statements_is_one_of_the_source_not_a_closing_parenthesis(text, expected):
    """A statement's span ends at its expression, before the parentheses that only group it:
    the line of its last ')' is no blank line (hypothesis found ``let n0=(0.1`` with ``)`` on the
    next line given one)."""
    assert assert_same_meaning(text) == expected


def test_a_multiline_block_comment_is_kept_verbatim():
    text = "/* one\n   two */\nsphere(0.2)\n"
    assert formatted(text) == text


def test_a_ten_thousand_term_sum_formats():
    text = "let a = " + " + ".join(["0.0001"] * 10_000) + "\nsphere(a)\n"
    assert formatted(text) == text


def test_syntax_errors_give_diagnostics_and_no_text():
    result = format_text("sphere(0.2\nbox(", "bad.sdf")
    assert not result.ok and result.text is None
    assert result.diagnostics and all(d.span.line == 2 for d in result.diagnostics)


def test_unknown_names_are_not_the_formatters_business():
    assert formatted("sphre( 0.2 )") == "sphre(0.2)\n"


# --- the command ---------------------------------------------------------------------------------------


def sdflang_cli(*args, stdin: str = "", cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-P", "-m", "sdflang", *map(str, args)], input=stdin,
                          capture_output=True, text=True, timeout=120, cwd=cwd)


def test_fmt_rewrites_files_and_check_names_those_it_would_change(tmp_path):
    messy, tidy = tmp_path / "messy.sdf", tmp_path / "tidy.sdf"
    messy.write_text("let r=0.2\nsphere( r )\n")
    tidy.write_text("sphere(0.2)\n")
    checked = sdflang_cli("fmt", "--check", messy, tidy)
    assert checked.returncode == 1 and checked.stdout == f"{messy}\n"
    assert messy.read_text() == "let r=0.2\nsphere( r )\n"
    messy.chmod(0o640)
    written = sdflang_cli("fmt", messy, tidy)
    assert written.returncode == 0, written.stderr
    assert messy.read_text() == "let r = 0.2\nsphere(r)\n"
    assert stat.S_IMODE(messy.stat().st_mode) == 0o640
    again = sdflang_cli("fmt", "--check", messy, tidy)
    assert again.returncode == 0 and again.stdout == ""


def test_fmt_with_an_error_in_one_file_writes_none(tmp_path):
    good, bad = tmp_path / "good.sdf", tmp_path / "bad.sdf"
    good.write_text("sphere( 0.2 )\n")
    bad.write_text("union(sphere(0.2),\n")
    result = sdflang_cli("fmt", good, bad)
    assert result.returncode == 1
    assert result.stderr.startswith(f"{bad}:1:19: error: unexpected end of file")
    assert "^" in result.stderr and "Traceback" not in result.stderr
    assert good.read_text() == "sphere( 0.2 )\n"


def test_fmt_reads_standard_input_and_writes_standard_output():
    result = sdflang_cli("fmt", "-", stdin="box( 0.1 )//x\n")
    assert result.returncode == 0 and result.stdout == "box(0.1) //x\n"
    checked = sdflang_cli("fmt", "--check", "-", stdin="box( 0.1 )\n")
    assert checked.returncode == 1 and checked.stdout == "<stdin>\n"


def test_fmt_usage_errors_exit_2(tmp_path):
    missing = sdflang_cli("fmt", tmp_path / "missing.sdf")
    assert missing.returncode == 2 and "cannot read" in missing.stderr
    locked = tmp_path / "locked.sdf"
    locked.write_text("sphere( 1 )\n")
    locked.chmod(0o444)
    refused = sdflang_cli("fmt", locked)
    assert refused.returncode == 2 and "read-only" in refused.stderr
    assert sdflang_cli("fmt").returncode == 2


def test_the_safety_check_refuses_a_layout_that_reorders_comments():
    """fmt checks every result before returning it; two comments swapped is a changed file
    (a comment says what the line after it does), not the same comments in another order."""
    from sdflang.fmt import _check_same_meaning
    from sdflang.parse import parse_source

    source = "// the body\nlet body = sphere(0.2)\n// the floor\nunion(body, plane((0, 1, 0), 0.5))\n"
    module = parse_source(SourceFile(source, "swap.sdf"))
    _check_same_meaning(module, source)
    swapped = "// the floor\nlet body = sphere(0.2)\n// the body\nunion(body, plane((0, 1, 0), 0.5))\n"
    with pytest.raises(AssertionError, match="reordered"):
        _check_same_meaning(module, swapped)
