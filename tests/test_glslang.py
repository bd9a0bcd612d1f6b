"""Generated GLSL passes Khronos's glslangValidator (GLSL ES 3.00, linked), and its errors map to the .sdf.

Every example compiles, for every target, to a shader that glslang accepts inside the
wrapper the target is used in (Shadertoy's header for ``shadertoy``, a small host with a
``main`` calling ``sceneSDF`` for ``sdf``). The mapping of glslang's messages back to
the .sdf file is tested on real compile results with one generated line corrupted on
purpose; the expected .sdf position is read off the scene text, not off the tags.
"""

import dataclasses
import re
import shutil
from pathlib import Path

import pytest

import sdflang
from sdflang import cli, gl, validate
from sdflang.compiler import TARGETS, CompileResult

ROOT = Path(__file__).parent.parent
EXAMPLES = sorted((ROOT / "examples").rglob("*.sdf"))
GOLDEN = sorted((ROOT / "tests" / "golden").rglob("*.glsl")) if (ROOT / "tests" / "golden").is_dir() else []

pytestmark = pytest.mark.skipif(shutil.which("glslangValidator") is None,
                                reason="glslangValidator is not installed (Debian glslang-tools; .ci/run installs it)")

# Line 4 has a helper used through another helper (segmentParameter inside sdSegment3).
SCENE = """// a scene for the mapping tests
let donut = revolve(circle(0.05), 0.3)
let bar = extrude(rect((0.2, 0.05)), 0.1)
union(donut, translate(bar, (0, 0.2, 0)), inflate(segment((0, 0, 0), (0.5, 0, 0)), 0.05))
"""


def column_of(line: int, text: str) -> int:
    """The 1-based column of ``text`` on .sdf line ``line`` of SCENE: the independent truth."""
    return SCENE.splitlines()[line - 1].index(text) + 1


def corrupted(result: CompileResult, pattern: str, replacement: str) -> CompileResult:
    """The result with its first line matching ``pattern`` rewritten; the source map is kept."""
    lines = result.glsl.split("\n")
    for index, text in enumerate(lines):
        if re.search(pattern, text):
            lines[index] = re.sub(pattern, replacement, text, count=1)
            return dataclasses.replace(result, glsl="\n".join(lines))
    raise AssertionError(f"no generated line matches {pattern!r}")


def only_error(validation):
    assert not validation.ok, validation.log
    assert len(validation.errors) == 1, validation.log
    return validation.errors[0]


@pytest.mark.parametrize("target", sorted(TARGETS))
@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: str(p.relative_to(ROOT / "examples")))
def test_example_passes_glslang(path, target):
    result = sdflang.compile(path.read_text(), target=target, filename=str(path))
    validation = validate.validate_result(result)
    assert validation.ok, f"{validation.log}\n{validation.problems}"
    assert validation.problems == ()


@pytest.mark.parametrize("path", GOLDEN, ids=lambda p: str(p.relative_to(ROOT / "tests" / "golden")))
def test_golden_output_passes_glslang(path):
    text = path.read_text()
    validation = validate.validate_sdf(text)  # the golden files are --target sdf outputs
    assert validation.ok, validation.log


def test_shadertoy_wrapper_is_gl_wrapper():
    """What glslang checks is byte for byte what moderngl (and the browser) compile."""
    image = "void mainImage(out vec4 fragColor, in vec2 fragCoord) { fragColor = vec4(1.0); }\n"
    validation = validate.validate_shadertoy(image)
    assert validation.ok, validation.log
    assert validation.shader == gl.wrap_shadertoy(image)


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_undeclared_identifier_maps_to_the_node(target):
    result = sdflang.compile(SCENE, target=target)
    broken = corrupted(result, r"dInflate\(sdSegment3\((\w+),", r"dInflate(sdSegment3(\1_broken,")
    error = only_error(validate.validate_result(broken))
    assert "_broken" in error.message and "undeclared" in error.message
    assert "dInflate(" in error.glsl_text
    assert broken.glsl.splitlines()[error.glsl_line - 1].strip() == error.glsl_text
    assert (error.span.line, error.span.column) == (4, column_of(4, "inflate("))


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_type_error_in_nested_helper_maps_to_first_use(target):
    """A helper called only by another helper maps to the scene node that needed both."""
    result = sdflang.compile(SCENE, target=target)
    broken = corrupted(result, r"return clamp\(dot\(pa, ba\)", "return clamp(dot(pa, 1)")
    error = only_error(validate.validate_result(broken))
    assert "segmentParameter" not in error.glsl_text and "clamp(dot(pa, 1)" in error.glsl_text
    assert (error.span.line, error.span.column) == (4, column_of(4, "segment("))


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_missing_body_is_caught_by_linking(target):
    result = sdflang.compile(SCENE, target=target)
    lines = result.glsl.split("\n")
    start = next(i for i, text in enumerate(lines) if text.startswith("vec2 pExtrude("))
    end = lines.index("}", start)
    lines[start:end + 1] = ["vec2 pExtrude(vec3 p);"] + [""] * (end - start)
    broken = dataclasses.replace(result, glsl="\n".join(lines))
    error = only_error(validate.validate_result(broken))
    assert "No function definition (body) found" in error.message and "pExtrude" in error.message
    assert (error.span.line, error.span.column) == (3, column_of(3, "extrude("))


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_recursion_is_caught_by_linking(target):
    result = sdflang.compile(SCENE, target=target)
    broken = corrupted(result, r"return d - r;", "return r > 1.0 ? d : dInflate(d, r + 1.0);")
    error = only_error(validate.validate_result(broken))
    assert "Recursion detected" in error.message
    assert (error.span.line, error.span.column) == (4, column_of(4, "inflate("))


def test_errors_are_reported_as_compiler_bugs_at_the_sdf_line():
    result = sdflang.compile(SCENE, target="sdf", filename="scene.sdf")
    broken = corrupted(result, r"sdCircle\(pRevolve\((\w+),", r"sdCircle(pRevolve(\1_broken,")
    diagnostics = validate.internal_diagnostics(validate.validate_result(broken).problems)
    assert len(diagnostics) == 1
    text = diagnostics[0].format(result.scene.source)
    head = text.splitlines()[0]
    # the line holds revolve(circle(...)): it maps to its outermost node
    assert head.startswith(f"scene.sdf:2:{column_of(2, 'revolve(')}: error: internal compiler error: ")
    assert validate.INTERNAL_ERROR in head and "not in your scene" in head
    assert text.splitlines()[1].strip() == SCENE.splitlines()[1].strip()


def test_cli_validate_accepts_examples(capsys):
    for path in EXAMPLES:
        assert cli.main(["compile", "--validate", str(path)]) == 0
    assert "error" not in capsys.readouterr().err


def test_cli_validate_reports_a_compiler_bug(tmp_path, capsys, monkeypatch):
    """A target whose output is corrupted on its way out: exit 3, the .sdf line, no output file."""
    sdf = TARGETS["sdf"]

    def broken_emit(scene, plan, view):
        generated = sdf.emit(scene, plan, view)
        return dataclasses.replace(generated, glsl=re.sub(r"sdCircle\(pRevolve\((\w+),", r"sdCircle(pRevolve(\1_broken,",
                                                          generated.glsl, count=1))

    monkeypatch.setitem(TARGETS, "broken", dataclasses.replace(sdf, emit=broken_emit))
    scene = tmp_path / "scene.sdf"
    scene.write_text(SCENE)
    output = tmp_path / "scene.glsl"
    status = cli.main(["compile", "--validate", "--target", "broken", str(scene), "-o", str(output)])
    err = capsys.readouterr().err
    assert status == 3
    assert f"scene.sdf:2:{column_of(2, 'revolve(')}: error: internal compiler error" in err
    assert "Traceback" not in err
    assert not output.exists()


def test_moderngl_log_maps_to_the_sdf_line():
    """Mesa's log (``0:LINE(COL): error: ...``) for the Shadertoy-wrapped text maps the same way."""
    result = sdflang.compile(SCENE, target="sdf")
    broken = corrupted(result, r"sdRect\(pExtrude\((\w+)\)", r"sdRect(pExtrude(\1_broken)")
    host = "\nvoid mainImage(out vec4 fragColor, in vec2 fragCoord) {\n" \
           "    fragColor = vec4(vec3(sceneSDF(vec3(fragCoord, 0.0))), 1.0);\n}\n"
    with pytest.raises(gl.GLError) as caught:
        gl.render_shadertoy(broken.glsl + host, (8, 8))
    problems = [p for p in validate.shadertoy_problems(caught.value.log, broken.glsl + host, result.source_map)
                if p.severity == "error"]
    assert problems, caught.value.log
    assert "_broken" in problems[0].message
    assert "sdRect(" in problems[0].glsl_text
    assert (problems[0].span.line, problems[0].span.column) == (3, column_of(3, "extrude("))  # extrude(rect(...))
