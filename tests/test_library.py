"""The library seam (sdflang.check_source, sdflang.compile_file, ...): what the command line,
a watcher or a language server calls. Diagnostics come back in the result; nothing is
printed, nothing exits, no exception for bad input."""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import sdflang
from sdflang import compiler

ROOT = Path(__file__).parent.parent
DESIGN_CARD = ROOT / "examples" / "design_card.sdf"
TWO_D = ROOT / "examples" / "fig5_13_subtract_2d.sdf"
BAD = "let radius = 0.2\nsphere(raduis)\nbox(1, 2, 3, 4)\n"


def test_check_source_reports_errors_without_raising(capsys):
    report = sdflang.check_source(BAD, "scene.sdf")
    assert not report.ok and report.scene is None and report.analysis is None
    assert [d.span.line for d in report.errors] == sorted(d.span.line for d in report.errors)
    assert "unknown name 'raduis'" in report.errors[0].message
    assert report.formatted()[0].startswith("scene.sdf:2:8: error: unknown name 'raduis'")
    assert capsys.readouterr() == ("", "")


def test_check_source_of_a_good_scene_has_its_analysis():
    report = sdflang.check_source("let unused = 1\ntwist(box(0.2), 4)\n", "scene.sdf")
    assert report.ok and report.scene.dim == 3 and report.errors == ()
    assert report.analysis.lipschitz > 1
    assert {d.severity for d in report.diagnostics} == {"warning"}


def test_the_check_report_is_what_check_json_prints():
    printed = subprocess.run([sys.executable, "-m", "sdflang", "check", "--json", str(DESIGN_CARD)],
                             capture_output=True, cwd=ROOT, timeout=120)
    assert printed.returncode == 0
    assert json.loads(printed.stdout) == sdflang.check_file(str(DESIGN_CARD)).to_json()


def test_compile_file_gives_glsl_and_its_source_map():
    result = sdflang.compile_file(str(DESIGN_CARD), target="sdf")
    assert result.ok and result.glsl == sdflang.compile(DESIGN_CARD.read_text(), target="sdf",
                                                        filename=str(DESIGN_CARD)).glsl
    scene_lines = DESIGN_CARD.read_text().splitlines()
    sphere = next(n for n, line in enumerate(scene_lines, start=1) if "sphere(" in line)
    glsl_lines = result.glsl.splitlines()
    call = next(n for n, line in enumerate(glsl_lines, start=1) if "sdSphere(p" in line)
    span = result.compiled.source_map.locate(call)
    assert (span.line, span.column) == (sphere, scene_lines[sphere - 1].index("sphere(") + 1)


def test_compile_file_applies_quality_and_view():
    result = sdflang.compile_file(str(DESIGN_CARD), quality="draft", view="steps")
    assert result.ok and "const int STEPS = 128;" in result.glsl and "SDF_VIEW" in result.glsl


def test_compile_file_with_errors(tmp_path):
    path = tmp_path / "bad.sdf"
    path.write_text(BAD)
    result = sdflang.compile_file(str(path))
    assert not result.ok and result.glsl is None and result.compiled is None
    assert result.formatted()[0].startswith(f"{path}:2:8: error:")


def test_a_file_that_is_not_utf8_is_a_located_diagnostic(tmp_path):
    path = tmp_path / "latin1.sdf"
    path.write_bytes(b"sphere(0.2)\n// caf\xe9\n")
    for outcome in (sdflang.check_file(str(path)), sdflang.compile_file(str(path))):
        assert not outcome.ok
        (error,) = outcome.diagnostics
        assert (error.span.line, error.span.column) == (2, 7) and "not valid UTF-8" in error.message


def test_what_is_not_the_scene_s_fault_raises(tmp_path):
    with pytest.raises(OSError):
        sdflang.compile_file(str(tmp_path / "missing.sdf"))
    with pytest.raises(sdflang.UsageError, match="shadertoy target"):
        sdflang.compile_file(str(DESIGN_CARD), target="sdf", view="steps")
    with pytest.raises(sdflang.UsageError, match="unknown target"):
        sdflang.compile_text("sphere(0.2)", target="webgpu")


def test_a_debug_view_of_a_2d_scene_is_an_error_located_in_the_scene():
    result = sdflang.compile_file(str(TWO_D), view="steps")
    assert not result.ok
    (error,) = result.errors
    assert "2D" in error.message and error.span.line > 0


@pytest.mark.skipif(shutil.which("glslangValidator") is None, reason="glslangValidator is not installed")
def test_validate_puts_glslang_s_verdict_in_the_result(monkeypatch):
    assert sdflang.compile_file(str(DESIGN_CARD), validate=True).internal_errors == ()
    sdf = compiler.TARGETS["sdf"]

    def broken(scene, plan, view):
        generated = sdf.emit(scene, plan, view)
        return dataclasses.replace(generated, glsl=generated.glsl.replace("sdSphere(p,", "sdSphere(q,", 1))

    monkeypatch.setitem(compiler.TARGETS, "broken", dataclasses.replace(sdf, emit=broken))
    result = sdflang.compile_file(str(DESIGN_CARD), target="broken", validate=True)
    assert result.ok  # the scene is fine: the bug is sdflang's
    (error,) = result.internal_errors
    scene_lines = DESIGN_CARD.read_text().splitlines()
    sphere = next(n for n, line in enumerate(scene_lines, start=1) if "sphere(" in line)
    assert "internal compiler error" in error.message
    assert (error.span.line, error.span.column) == (sphere, scene_lines[sphere - 1].index("sphere(") + 1)
