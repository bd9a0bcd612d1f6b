"""Bad input: every file of tests/errors/ through the CLI, and hostile inputs built here.

See tests/errors/README.md for the `// expect:` syntax.
"""

from __future__ import annotations

import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ERRORS = Path(__file__).parent / "errors"
ERROR_FILES = sorted(ERRORS.glob("*.sdf"))

EXPECT = re.compile(r"//\s*expect:\s*(\d+):(\d+):\s*(error|warning):\s*(.*?)\s*$")
SEVERITIES = "error|warning|note"


@dataclass(frozen=True, order=True)
class Reported:
    line: int
    column: int
    severity: str
    message: str


def expectations(data: bytes) -> list[Reported]:
    found = []
    for line in data.decode("utf-8", errors="replace").split("\n"):
        match = EXPECT.search(line)
        if match:
            found.append(Reported(int(match[1]), int(match[2]), match[3], match[4]))
    return found


def run_cli(*args: str, stdin: bytes | None = None, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "sdflang", *args],
        input=stdin,
        capture_output=True,
        cwd=cwd,
        timeout=120,
    )


def source_lines(data: bytes) -> list[str]:
    """The file's lines as the compiler numbers them (BOM dropped, split at \\n, \\r stripped)."""
    text = data.decode("utf-8", errors="replace")
    if text.startswith("\ufeff"):
        text = text[1:]
    return [line[:-1] if line.endswith("\r") else line for line in text.split("\n")]


def parse_report(stderr: str, filename: str, data: bytes) -> list[Reported]:
    """The diagnostics printed on stderr; asserts the three-line format of each one."""
    head = re.compile(rf"^{re.escape(filename)}:(\d+):(\d+): ({SEVERITIES}): (.+)$")
    lines = source_lines(data)
    printed = stderr.split("\n")
    assert printed[-1] == "", "stderr must end with a newline"
    printed = printed[:-1]
    reported = []
    index = 0
    while index < len(printed):
        match = head.match(printed[index])
        assert match, f"not a diagnostic line: {printed[index]!r}\n{stderr}"
        item = Reported(int(match[1]), int(match[2]), match[3], match[4])
        reported.append(item)
        index += 1
        assert 1 <= item.line <= len(lines), f"line {item.line} outside the file: {item}"
        text = lines[item.line - 1].expandtabs(1)
        assert 1 <= item.column <= len(text) + 1, f"column outside line {item.line}: {item}"
        if not text.strip():
            continue
        shown, caret = printed[index], printed[index + 1]
        index += 2
        assert shown.startswith("    ") and caret.startswith("    "), (shown, caret)
        shown, caret = shown[4:], caret[4:]
        assert re.fullmatch(r" *\^~*", caret), caret
        if len(text) <= 100:
            expected_text = "".join(ch if ch.isprintable() else "?" for ch in text)
            assert shown == expected_text
            assert caret.index("^") == item.column - 1, (shown, caret, item)
        else:  # a window of the long line, cut with "..."
            assert len(shown) <= 106 and (shown.startswith("...") or shown.endswith("..."))
            at = caret.index("^")
            window = shown[at:at + 10].rstrip(".")
            expected_text = "".join(ch if ch.isprintable() else "?" for ch in text)
            assert expected_text[item.column - 1:].startswith(window), (shown, caret, item)
    return reported


def check_clean_failure(result: subprocess.CompletedProcess, filename: str, data: bytes) -> list[Reported]:
    stderr = result.stderr.decode("utf-8")
    assert "Traceback" not in stderr, stderr
    assert result.returncode == 1, (result.returncode, stderr)
    assert result.stdout == b""
    reported = parse_report(stderr, filename, data)
    assert any(r.severity == "error" for r in reported), stderr
    return reported


def test_there_are_error_files():
    assert len(ERROR_FILES) >= 30


@pytest.mark.parametrize("path", ERROR_FILES, ids=lambda p: p.stem)
def test_error_file(path: Path):
    data = path.read_bytes()
    expected = expectations(data)
    assert any(e.severity == "error" for e in expected), f"{path.name} expects no error"
    result = run_cli("check", path.name, cwd=ERRORS)
    reported = check_clean_failure(result, path.name, data)
    assert sorted(reported) == sorted(expected)


@pytest.mark.parametrize("path", ERROR_FILES[:3], ids=lambda p: p.stem)
def test_compile_reports_the_same_as_check(path: Path, tmp_path):
    data = path.read_bytes()
    output = tmp_path / "out.glsl"
    result = run_cli("compile", str(path), "-o", str(output))
    reported = check_clean_failure(result, str(path), data)
    assert sorted(reported) == sorted(expectations(data))
    assert not output.exists()


# --- hostile inputs, built here -------------------------------------------------------------


def _nested(depth: int) -> str:
    return "translate(" * depth + "sphere(0.1)" + ", (0.001, 0, 0))" * depth


HOSTILE = {
    # name: (file bytes, expected exit status, a message expected at LINE:COL, or None)
    "empty": (b"", 1, "1:1: error: the file has no scene: it needs one shape expression, e.g. sphere(0.2)"),
    "whitespace": (b"  \n\t\n   \r\n", 1, "1:1: error: the file has no scene: it needs one shape expression, e.g. sphere(0.2)"),
    "garbage": (bytes(range(256)) * 4, 1, None),
    "nul_bytes": (b"\x00" * 64, 1, "1:1: error: the file contains a NUL byte (is it a text file?)"),
    "invalid_utf8": (b"sphere(0.2)\n\xc3\x28", 1, "2:1: error: the file is not valid UTF-8 text (byte 0xc3); save it as UTF-8"),
    "bom_only": (b"\xef\xbb\xbf", 1, "1:1: error: the file has no scene: it needs one shape expression, e.g. sphere(0.2)"),
    "crlf_error": (b"let radius = 1\r\n\r\nsphere(radus)\r\n", 1, "3:8: error: unknown name 'radus'; did you mean 'radius'?"),
    "lone_cr": (b"let a = 1\rsphere(b)\n", 1, "1:18: error: unknown name 'b'"),
    "form_feed_line": (b"// a\x0cb\nsphere(q)\n", 1, "2:8: error: unknown name 'q'"),
    "unclosed_calls": (b"sphere(" * 5000, 1, "1:35001: error: unexpected end of file: 5000 '(' are not closed (the last at 1:35000)"),
    "deep_valid_nesting": (_nested(5000).encode(), 1, None),
    "deep_parentheses": (b"sphere(" + b"(" * 5000 + b"0.1" + b")" * 5000 + b")", 0, None),
    "deep_unary": (b"sphere(" + b"-" * 5000 + b"0.1)", 1, None),
    "long_sum": (("sphere(" + " + ".join(["0.00001"] * 10000) + ")").encode(), 0, None),
    "long_time_sum": (("rotXZ(box(0.1), " + " + ".join(["time"] * 10000) + ")").encode(), 1, None),
    "wide_union": (("union(" + ", ".join(f"sphere({i / 10000:.4f})" for i in range(1, 5001)) + ")").encode(), 0, None),
    "long_line_error": (("let a = " + " + ".join(["1"] * 3000) + " $\nsphere(a)").encode(), 1, "1:12007: error: unexpected character '$'"),
    "exponential_lets": ("\n".join(["let a0 = sphere(0.1)", *(f"let a{i + 1} = union(a{i}, a{i})" for i in range(60)), "a60"]).encode(), 1, None),
    "exponential_time": ("\n".join(["let t0 = time", *(f"let t{i + 1} = t{i} * t{i}" for i in range(60)), "sphere(t60)"]).encode(), 1, None),
    "huge_number": (b"sphere(1e999)", 1, "1:8: error: number 1e999 is out of range for 32-bit floats"),
    "many_digits": (b"sphere(" + b"9" * 5000 + b")", 1, None),
    "tiny_number": (b"sphere(1e-999)", 0, None),
    "nan_and_inf_are_names": (b"union(sphere(nan), sphere(inf))", 1, "1:14: error: unknown name 'nan'"),
    "many_syntax_errors": (b"let a = $\n" * 500 + b"sphere(1)", 1, "1:9: error: unexpected character '$'"),
    "many_lines": (b"// comment\n" * 100000 + b"sphere(0.1 0.2)", 1, "100001:12: error: unexpected '0.2'; expected ')' or ','"),
}


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_no_traceback_on_hostile_input(name, tmp_path):
    data, status, message = HOSTILE[name]
    path = tmp_path / "scene.sdf"
    path.write_bytes(data)
    result = run_cli("check", "scene.sdf", cwd=tmp_path)
    stderr = result.stderr.decode("utf-8")
    assert "Traceback" not in stderr, stderr[-3000:]
    assert result.returncode == status, stderr[-3000:]
    if status == 1:
        reported = check_clean_failure(result, "scene.sdf", data)
        if message is not None:
            line, column, rest = message.split(":", 2)
            severity, text = rest.strip().split(": ", 1)
            assert Reported(int(line), int(column), severity, text) in reported, stderr[-3000:]
    else:
        assert "error" not in stderr


def test_many_syntax_errors_are_capped():
    from sdflang.parse import MAX_SYNTAX_ERRORS

    data = HOSTILE["many_syntax_errors"][0]
    reported = parse_report(
        run_cli("check", "-", stdin=data).stderr.decode("utf-8"), "<stdin>", data
    )
    assert len(reported) == MAX_SYNTAX_ERRORS

