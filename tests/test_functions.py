"""Functions and imports: a scene written with them is the scene written out by hand.

Each pair below is one scene twice: with ``def``s, calls by position and by name,
defaults, swizzles and imports, and written out by hand. Both must give the same GLSL
(but for the "// L:C name" tags, which point at the definitions), the same analysis,
the same float64 reference values, and on real GL (moderngl, llvmpipe) the GLSL of the
version with functions must match the float64 reference of the hand-written one at
10^5 points.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sdflang
from sdflang import gl, reference
from sdflang.imports import std_files

TIME = 0.7
POINTS = 100_000
RELATIVE_TOLERANCE = 2e-5

LIBRARY = """// a library of the test: lets, defs, a def calling another, a preview scene (not used)
let unit = 0.1
def ball(r = unit) = sphere(r)
def post(height: number, r: number = 0.02) = translate(cylinder(r, height / 2), (0, height / 2, 0))
def lamp(height) = union(post(height), translate(ball(2 * unit), (0, height, 0)))
def spin(s: shape3, rate = 1) = rotXZ(s, rate * time)
sphere(1)
"""

PAIRS = [
    (
        # defaults, named arguments, a shape parameter, nested calls, swizzles, vector functions
        """
def ball(r, at: vec3 = (0, 0, 0)) = translate(sphere(r), at)
def pair(s: shape3, gap = 0.3) = union(s, translate(s, (gap, 0, 0)))
def ring(major, minor: number = 0.03) = rotYZ(torus(major, minor), pi / 4)
let v = (0.1, -0.05, 0.2)
smooth_union(pair(ball(0.1, at: v.zyx)), ring(0.25), ball(v.x + length(v.xy) * 0.5), k: 0.05)
""",
        """
smooth_union(
  union(translate(sphere(0.1), (0.2, -0.05, 0.1)), translate(translate(sphere(0.1), (0.2, -0.05, 0.1)), (0.3, 0, 0))),
  rotYZ(torus(0.25, 0.03), pi / 4),
  translate(sphere(0.1 + sqrt(0.1 * 0.1 + 0.05 * 0.05) * 0.5), (0, 0, 0)),
  k: 0.05)
""",
        0.6,
    ),
    (
        # a def returning a number, used inside a deform map; a 2D scene; time
        """
def wave(u, k: number) = u + 0.05 * sin(k * u + time)
def blob(r = 0.2) = deform(circle(r), (x, wave(y, 10)))
subtract(blob(), translate(rect((0.05, 0.1)), (0.1 * cos(time), 0)))
""",
        """
subtract(deform(circle(0.2), (x, y + 0.05 * sin(10 * y + time))), translate(rect((0.05, 0.1)), (0.1 * cos(time), 0)))
""",
        0.5,
    ),
    (
        # an import with an alias and a plain one, defaults from the library's lets, time
        """
import "lib.sdf" as l
import "lib.sdf"
union(l.lamp(0.4), translate(spin(box((0.1, 0.05, 0.1)), rate: 2), (0.3, 0.05, 0)), translate(ball(), (-0.3, l.unit, 0)))
""",
        """
union(
  union(translate(cylinder(0.02, 0.2), (0, 0.2, 0)), translate(sphere(0.2), (0, 0.4, 0))),
  translate(rotXZ(box((0.1, 0.05, 0.1)), 2 * time), (0.3, 0.05, 0)),
  translate(sphere(0.1), (-0.3, 0.1, 0)))
""",
        0.7,
    ),
]

TAG = re.compile(r"\s*// \d+:\d+ [^\n]*")


def _compile(text: str, folder: Path, name: str = "scene.sdf"):
    folder.mkdir(exist_ok=True)
    path = folder / name
    path.write_text(text, encoding="utf-8")
    result = sdflang.compile_file(str(path), target="sdf")
    assert result.ok, "\n".join(result.formatted())
    return result


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    (tmp_path / "lib.sdf").write_text(LIBRARY, encoding="utf-8")
    return tmp_path


@pytest.mark.parametrize("with_functions, by_hand, half_width", PAIRS, ids=["defs", "map-2d", "imports"])
def test_functions_give_the_scene_written_by_hand(folder, with_functions, by_hand, half_width):
    ours = _compile(with_functions, folder)
    theirs = _compile(by_hand, folder / "by_hand")  # the same file name: the GLSL's header names it
    assert TAG.sub("", ours.glsl) == TAG.sub("", theirs.glsl)
    for key in ("exactness", "lipschitz", "step_factor", "bbox"):
        assert ours.compiled.analysis.to_json()[key] == theirs.compiled.analysis.to_json()[key]
    scene, hand = ours.compiled.scene, theirs.compiled.scene
    rng = np.random.default_rng(17)
    points = rng.uniform(-half_width, half_width, (POINTS, scene.dim))
    corrections = ours.compiled.analysis.corrections()
    expected = reference.distance(hand, points, TIME, corrections=theirs.compiled.analysis.corrections())
    assert np.array_equal(reference.distance(scene, points, TIME, corrections=corrections), expected)
    swizzle = "xy" if scene.dim == 2 else "xyz"
    on_gl = gl.evaluate_points(ours.glsl, f"sceneSDF(q.{swizzle})", points, time=TIME)
    assert np.all(np.isfinite(on_gl))
    error = np.max(np.abs(on_gl - expected))
    assert error <= RELATIVE_TOLERANCE * half_width, f"max |GL - reference| = {error:.3g}"


def test_source_tags_point_at_the_definitions(folder):
    ours = _compile(PAIRS[0][0], folder)
    lines = ours.glsl.split("\n")
    sphere_lines = [line for line in lines if "sdSphere(" in line and "//" in line]
    # A line holds the primitive under its operator: tagged at the outermost (ball's translate, 2:37).
    assert sphere_lines and all(re.search(r"// 2:37 (\w+: )?translate sphere$", line.rstrip()) for line in sphere_lines)


def test_calls_of_an_imported_file_are_tagged_at_the_call(folder):
    ours = _compile(PAIRS[2][0], folder)
    tags = {match[1] for match in re.finditer(r"// (\d+:\d+) ", ours.glsl)}
    assert tags, ours.glsl
    assert all(tag.split(":")[0] == "4" for tag in tags), tags


def test_an_error_inside_an_imported_file_points_at_that_file(tmp_path):
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "lib.sdf").write_text("let k = 2\ndef moved(s) = translate(s, (k, 0))\n")
    scene = tmp_path / "scene.sdf"
    scene.write_text('import "parts/lib.sdf" as p\n\nunion(sphere(0.1),\n  p.moved(box(0.1)))\n')
    result = subprocess.run([sys.executable, "-m", "sdflang", "check", "scene.sdf"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 1 and result.stdout == ""
    assert result.stderr == (
        "parts/lib.sdf:2:29: error: argument 'v' of translate() must be a vec3 (the shape is 3D), not a vec2 "
        "(in the call of p.moved at scene.sdf:4:3)\n"
        "    def moved(s) = translate(s, (k, 0))\n"
        "                                ^~~~~~\n"
    )
    report = sdflang.check_file(str(scene))
    assert [d.as_json()["file"] for d in report.diagnostics] == [str(tmp_path / "parts" / "lib.sdf")]


def test_a_syntax_error_inside_an_imported_file_points_at_that_file(tmp_path):
    (tmp_path / "lib.sdf").write_text("let a = 1\ndef f(r) = sphere(r\nlet b = 2\n")
    (tmp_path / "scene.sdf").write_text('import "lib.sdf"\nsphere(b)\n')
    report = sdflang.check_file(str(tmp_path / "scene.sdf"))
    assert not report.ok
    assert [(d.source.filename, d.span.line) for d in report.errors] == [(str(tmp_path / "lib.sdf"), 3)]


def test_dependencies_are_the_imported_files_also_when_checking_fails(tmp_path):
    (tmp_path / "a.sdf").write_text('import "b.sdf"\nlet big = 0.3\n')
    (tmp_path / "b.sdf").write_text("let small = 0.1\n")
    (tmp_path / "scene.sdf").write_text('import "a.sdf" as a\nimport "b.sdf"\nunion(sphere(a.big), sphere(small))\n')
    report = sdflang.check_file(str(tmp_path / "scene.sdf"))
    assert report.ok, report.formatted()
    expected = (str((tmp_path / "a.sdf").resolve()), str((tmp_path / "b.sdf").resolve()))
    assert report.dependencies == expected  # b.sdf read once, though imported twice
    (tmp_path / "b.sdf").write_text("let small = box(\n")
    failed = sdflang.check_file(str(tmp_path / "scene.sdf"))
    assert not failed.ok and failed.dependencies == expected
    assert sdflang.compile_file(str(tmp_path / "scene.sdf")).dependencies == expected


def test_check_json_names_the_file_of_a_diagnostic_in_an_import(tmp_path):
    (tmp_path / "lib.sdf").write_text("def f(r) = sphere(-r)\n")
    (tmp_path / "scene.sdf").write_text('import "lib.sdf"\nf(0.2)\n')
    result = subprocess.run([sys.executable, "-m", "sdflang", "check", "--json", "scene.sdf"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120)
    report = json.loads(result.stdout)
    assert [d.get("file") for d in report["diagnostics"]] == ["lib.sdf"]


@pytest.mark.parametrize("path", std_files())
def test_every_standard_library_file_checks_and_exports_something(path, tmp_path):
    scene = tmp_path / "scene.sdf"
    scene.write_text(f'import "{path}" as lib\nsphere(0.1)\n')
    report = sdflang.check_file(str(scene))
    assert report.ok, report.formatted()
    assert [d.message for d in report.diagnostics if d.severity == "error"] == []


STD_SCENE = """
import "std/shapes.sdf" as shapes
import "std/math.sdf"
union(shapes.table(0.3, 0.2, 0.25), translate(shapes.snowman(), (0.5, 0, 0)),
      rotXZ(shapes.rounded_block((0.1, 0.1, 0.1), 0.02), radians(30)),
      shapes.pair(sphere(saturate(remap(0.5, 0, 1, 0.05, 0.15))), (0, 0.3, 0)),
      sphere(oscillate(0.1, 0.2, period: 4)))
"""


def test_the_standard_library_in_a_scene_on_gl_matches_the_reference(tmp_path):
    result = _compile(STD_SCENE, tmp_path, "std_scene.sdf")
    scene = result.compiled.scene
    points = np.random.default_rng(3).uniform(-0.8, 0.8, (POINTS, 3))
    expected = reference.distance(scene, points, TIME, corrections=result.compiled.analysis.corrections())
    on_gl = gl.evaluate_points(result.glsl, "sceneSDF(q.xyz)", points, time=TIME)
    assert np.max(np.abs(on_gl - expected)) <= RELATIVE_TOLERANCE * 0.8
    assert "pRotXZ(p, 0.5235988)" in result.glsl  # radians(30), folded


def test_a_def_written_as_a_binding_is_one_error_and_still_binds():
    with pytest.raises(sdflang.CompileError) as caught:
        sdflang.compile("def a = 0.2\nsphere(a)", target="sdf")
    [error] = caught.value.diagnostics
    assert (error.span.line, error.span.column) == (1, 1)
    assert error.message == "a def takes its parameters in parentheses, def a(...) = ...; a value is bound with let a = ..."


def test_an_argument_of_the_wrong_type_is_located_at_the_call_and_names_the_parameter(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "parts.sdf").write_text("let k = 2\ndef ball(r: number) = sphere(r)\n")
    (tmp_path / "scene.sdf").write_text('import "lib/parts.sdf" as p\nunion(sphere(0.1),\n  p.ball(box(0.1)))\n')
    result = subprocess.run([sys.executable, "-m", "sdflang", "check", "scene.sdf"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 1
    assert result.stderr.splitlines()[0] == (
        "scene.sdf:3:10: error: argument 'r' of p.ball() must be a number, not a 3D shape "
        "(the parameter of def ball at lib/parts.sdf:2:10)")


def test_an_import_of_which_nothing_is_used_gets_a_warning_as_an_unused_binding_does():
    # They were taken silently (a let or def never used is warned about).
    def warnings(text):
        return [(d.span.line, d.span.column, d.message) for d in sdflang.check_source(text, "scene.sdf").diagnostics
                if d.severity == "warning"]

    assert warnings('import "std/math.sdf" as m\nimport "std/shapes.sdf"\nsphere(0.1)\n') == [
        (1, 26, "'m' is bound by an import but never used"),
        (2, 8, 'nothing that import "std/shapes.sdf" binds is used')]
    assert warnings('import "std/math.sdf" as m\nimport "std/shapes.sdf"\n'
                    'def in_use() = snowman(0.1)\nrotXZ(in_use(), m.radians(10))\n') == []
