"""The command line, run as a user runs it: the `sdflang` script and `python -m sdflang`."""

from __future__ import annotations

import json
import os
import re
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import sdflang
from sdflang.compiler import TARGETS

ROOT = Path(__file__).parent.parent
DESIGN_CARD = ROOT / "examples" / "design_card.sdf"
TWO_D = ROOT / "examples" / "fig5_13_subtract_2d.sdf"
BAD = "let radius = 0.2\nsphere(raduis)\n"
WARNS = "let unused = 1\nsphere(0.2)\n"


def script() -> str:
    """The installed `sdflang` console script (next to this Python, else on PATH)."""
    beside = Path(sys.executable).parent / "sdflang"
    if beside.exists():
        return str(beside)
    found = shutil.which("sdflang")
    assert found, "the sdflang command is not installed"
    return found


def run(*args, stdin: bytes | None = None, cwd=None, module: bool = True) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "sdflang"] if module else [script()]
    return subprocess.run([*command, *map(str, args)], input=stdin, capture_output=True, cwd=cwd, timeout=120)


def text(result) -> tuple[str, str]:
    return result.stdout.decode("utf-8"), result.stderr.decode("utf-8")


def assert_no_traceback(result) -> None:
    assert b"Traceback" not in result.stderr, result.stderr.decode()


# --- version and help -------------------------------------------------------------------------


@pytest.mark.parametrize("module", [True, False], ids=["python-m", "script"])
def test_version(module):
    result = run("--version", module=module)
    assert result.returncode == 0
    assert text(result)[0].strip() == f"sdflang {sdflang.__version__}"


@pytest.mark.parametrize("module", [True, False], ids=["python-m", "script"])
def test_help_has_examples_and_exit_status(module):
    result = run("--help", module=module)
    out, _ = text(result)
    assert result.returncode == 0
    assert "examples:" in out and "sdflang compile scene.sdf" in out and "sdflang check scene.sdf --json" in out
    assert "exit status:" in out
    for command in ("compile", "check"):
        sub = run(command, "--help", module=module)
        assert sub.returncode == 0 and f"usage: sdflang {command}" in text(sub)[0]


def test_no_command_is_bad_usage():
    result = run()
    assert result.returncode == 2
    assert "usage: sdflang" in text(result)[1]


# --- compile --------------------------------------------------------------------------------


def test_compile_prints_glsl_to_stdout():
    result = run("compile", DESIGN_CARD)
    out, err = text(result)
    assert result.returncode == 0, err
    assert err == ""
    assert "float sceneSDF(vec3 p)" in out
    assert "design_card.sdf" in out.splitlines()[0]


def test_compile_dash_output_is_standard_output(tmp_path):
    # '-o -' wrote a file named '-' in the working folder.
    result = run("compile", DESIGN_CARD, "-o", "-", cwd=tmp_path)
    assert result.returncode == 0
    assert text(result)[0] == text(run("compile", DESIGN_CARD, cwd=tmp_path))[0]
    assert list(tmp_path.iterdir()) == []


def test_compile_2d_scene_and_explicit_target():
    result = run("compile", "--target", "sdf", TWO_D)
    assert result.returncode == 0
    assert "float sceneSDF(vec2 p)" in text(result)[0]


def test_script_and_module_give_the_same_bytes():
    by_module = run("compile", DESIGN_CARD)
    by_script = run("compile", DESIGN_CARD, module=False)
    assert by_module.returncode == by_script.returncode == 0
    assert by_module.stdout == by_script.stdout
    assert run("compile", DESIGN_CARD).stdout == by_module.stdout  # deterministic


def test_compile_matches_the_api():
    result = run("compile", DESIGN_CARD.name, cwd=DESIGN_CARD.parent)
    api = sdflang.compile(DESIGN_CARD.read_text(), filename=DESIGN_CARD.name)
    assert text(result)[0] == api.glsl


def test_compile_reads_standard_input():
    result = run("compile", "-", stdin=b"union(circle(0.2), rect((0.1, 0.3)))")
    out, err = text(result)
    assert result.returncode == 0, err
    assert "float sceneSDF(vec2 p)" in out
    assert "<stdin>" in out.splitlines()[0]


def test_check_reads_standard_input_and_reports_stdin_positions():
    result = run("check", "-", stdin=BAD.encode())
    assert result.returncode == 1
    assert text(result)[1].startswith("<stdin>:2:8: error: unknown name 'raduis'; did you mean 'radius'?")


def test_output_file_is_written_with_normal_permissions(tmp_path):
    output = tmp_path / "scene.glsl"
    result = run("compile", DESIGN_CARD, "-o", output)
    assert result.returncode == 0, text(result)[1]
    assert result.stdout == b""
    assert output.read_bytes() == run("compile", DESIGN_CARD).stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.glsl"]  # no temporary left behind
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(output.stat().st_mode) == 0o666 & ~umask


def test_output_file_keeps_its_permissions_when_replaced(tmp_path):
    output = tmp_path / "scene.glsl"
    output.write_text("old")
    output.chmod(0o640)
    assert run("compile", DESIGN_CARD, "-o", output).returncode == 0
    assert output.read_text().startswith("// Generated by sdflang")
    assert stat.S_IMODE(output.stat().st_mode) == 0o640


def test_failed_compile_leaves_existing_output_untouched(tmp_path):
    scene = tmp_path / "bad.sdf"
    scene.write_text(BAD)
    output = tmp_path / "scene.glsl"
    output.write_text("previous shader\n")
    before = output.stat()
    result = run("compile", scene, "-o", output)
    out, err = text(result)
    assert result.returncode == 1
    assert out == ""
    assert f"{scene}:2:8: error: unknown name 'raduis'" in err
    assert output.read_text() == "previous shader\n"
    assert output.stat().st_mtime_ns == before.st_mtime_ns
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.sdf", "scene.glsl"]


def test_failed_compile_creates_no_output(tmp_path):
    scene = tmp_path / "bad.sdf"
    scene.write_text(BAD)
    result = run("compile", scene, "-o", tmp_path / "new.glsl")
    assert result.returncode == 1
    assert not (tmp_path / "new.glsl").exists()


def test_output_cannot_overwrite_the_scene(tmp_path):
    scene = tmp_path / "scene.sdf"
    scene.write_text("sphere(0.2)\n")
    result = run("compile", scene, "-o", tmp_path / "." / "scene.sdf")
    assert result.returncode == 2
    assert "would overwrite the scene file itself" in text(result)[1]
    assert scene.read_text() == "sphere(0.2)\n"


def test_output_to_a_folder_is_bad_usage(tmp_path):
    result = run("compile", DESIGN_CARD, "-o", tmp_path)
    assert_no_traceback(result)
    assert result.returncode == 2
    assert f"cannot write {tmp_path}" in text(result)[1]
    assert list(tmp_path.iterdir()) == []  # the temporary file is gone


def test_warnings_do_not_fail_a_compile():
    result = run("compile", "-", stdin=WARNS.encode())
    out, err = text(result)
    assert result.returncode == 0
    assert "float sceneSDF(vec3 p)" in out
    assert err.startswith("<stdin>:1:5: warning: 'unused' is bound but never used\n    let unused = 1\n        ^~~~~~\n")


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_file_name_cannot_break_out_of_the_banner_comment(tmp_path, target):
    scene = tmp_path / "evil\nfloat injected() { return 1.0; }\\"
    scene.write_text("sphere(0.2)")
    result = run("compile", "--target", target, scene.name, cwd=tmp_path)
    out, _ = text(result)
    assert result.returncode == 0
    lines = out.splitlines()
    assert "evil?float injected() { return 1.0; }?" in lines[0]
    assert lines[1].startswith("//")
    assert not any("injected" in line for line in lines[1:])


def test_broken_pipe_is_quiet():
    # More output than a pipe holds, and a reader that stops after a few bytes.
    scene = "union(" + ", ".join(f"translate(sphere(0.01), ({i / 1000}, 0, 0))" for i in range(2000)) + ")"
    process = subprocess.Popen(
        [sys.executable, "-m", "sdflang", "compile", "-"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )
    process.stdin.write(scene.encode())
    process.stdin.close()
    assert process.stdout.read(100).startswith(b"// Generated by sdflang")
    process.stdout.close()
    stderr = process.stderr.read()
    process.wait(timeout=120)
    assert b"Traceback" not in stderr, stderr.decode()
    assert b"BrokenPipe" not in stderr


# --- bad usage: exit 2 --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args, message",
    [
        (["compile", "--frobnicate", str(DESIGN_CARD)], "unrecognized arguments: --frobnicate"),
        (["compile", "no/such/scene.sdf"], "cannot read no/such/scene.sdf: No such file or directory"),
        (["check", "no/such/scene.sdf"], "cannot read no/such/scene.sdf: No such file or directory"),
        (["compile", str(ROOT / "examples")], "cannot read"),
        (["compile", "--target", "vulkan", str(DESIGN_CARD)], "invalid choice: 'vulkan'"),
        (["compile", str(DESIGN_CARD), "-o", "no/such/folder/out.glsl"], "cannot write no/such/folder/out.glsl"),
        (["compile"], "the following arguments are required: scene"),
        (["render-everything"], "invalid choice: 'render-everything'"),
        # It wrote a PNG named '-' in the working folder.
        (["bench", str(DESIGN_CARD), "--plot", "-"], "--plot - : the plot is a PNG file; give it a file name"),
        # It reached iTime as NaN.
        (["render", str(DESIGN_CARD), "-o", "x.png", "--time", "nan"], "--time: expected a finite number of seconds"),
        (["mesh", str(DESIGN_CARD), "-o", "x.stl", "--time", "inf"], "--time: expected a finite number of seconds"),
    ],
    ids=["unknown-option", "missing-file", "check-missing-file", "directory", "unknown-target", "unwritable-output",
         "no-scene-argument", "unknown-command", "plot-to-standard-output", "render-time-nan", "mesh-time-inf"],
)
def test_bad_usage_exits_2(args, message, tmp_path):
    result = run(*args, cwd=tmp_path)  # an output that should have been refused lands there, not in the repository
    out, err = text(result)
    assert_no_traceback(result)
    assert result.returncode == 2, err
    assert out == ""
    assert message in err


# --- check and its JSON report -------------------------------------------------------------------


def test_check_good_scene_is_quiet():
    result = run("check", DESIGN_CARD)
    assert result.returncode == 0
    assert result.stdout == b"" and result.stderr == b""


def test_check_bad_scene_exits_1_with_caret():
    result = run("check", "-", stdin=BAD.encode())
    assert result.returncode == 1
    assert text(result)[1] == (
        "<stdin>:2:8: error: unknown name 'raduis'; did you mean 'radius'?\n"
        "    sphere(raduis)\n"
        "           ^~~~~~\n"
    )


def test_check_json_report():
    result = run("check", "--json", "-", stdin=b"let a = sphere(1)\nunion(box(-1), sphre(2))\n")
    assert result.returncode == 1
    report = json.loads(result.stdout)
    assert report["ok"] is False
    diagnostics = [{k: d[k] for k in ("severity", "line", "column", "message")} for d in report["diagnostics"]]
    assert diagnostics == [
        {"severity": "warning", "line": 1, "column": 5, "message": "'a' is bound but never used"},
        {"severity": "error", "line": 2, "column": 11, "message": "box() needs half_size >= 0 (half the side lengths), got -1"},
        {"severity": "error", "line": 2, "column": 16, "message": "unknown function 'sphre'; did you mean 'sphere'?"},
    ]
    assert result.stderr == b""


def test_check_json_report_of_a_good_scene_with_a_warning():
    result = run("check", "--json", "-", stdin=WARNS.encode())
    assert result.returncode == 0
    report = json.loads(result.stdout)
    assert report["ok"] is True and report["dimension"] == 3
    assert [(d["severity"], d["line"], d["column"]) for d in report["diagnostics"]] == [("warning", 1, 5)]


def test_check_json_report_of_bytes_that_are_not_text():
    result = run("check", "--json", "-", stdin=b"sphere(0.2)\n\xff\xfe")
    assert result.returncode == 1
    report = json.loads(result.stdout)
    assert [(d["line"], d["column"]) for d in report["diagnostics"]] == [(2, 1)]
    assert "not valid UTF-8" in report["diagnostics"][0]["message"]


def test_diagnostic_lines_are_in_the_documented_format(tmp_path):
    scene = tmp_path / "scene.sdf"
    scene.write_text("let a = sphere(1, 2)\nlet b = torus(0.3)\nunion(a, b)\n")
    result = run("compile", scene.name, cwd=tmp_path)
    lines = text(result)[1].splitlines()
    assert result.returncode == 1
    assert len(lines) == 6
    for head, source, caret in zip(lines[::3], lines[1::3], lines[2::3]):
        assert re.match(r"^scene\.sdf:\d+:\d+: error: .+$", head)
        assert source.startswith("    ") and re.fullmatch(r"    *\^~*", caret)
