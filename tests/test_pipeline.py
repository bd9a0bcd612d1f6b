"""One path through the compiler: parse -> check -> analyse -> plan -> emit.

The analysis runs once per compile and every target reads that one result; corrections are
typed data that only the emitters turn into GLSL; the source map is what the emitters
recorded while writing, not something read back from the generated comments.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

import sdflang
from sdflang import analysis, compiler
from sdflang.corrections import GuardedCorrection, TwistCorrection
from sdflang.march_plan import MarchPlan

ROOT = Path(__file__).parent.parent
EXAMPLES = sorted((ROOT / "examples").rglob("*.sdf"))
TWISTED = (ROOT / "examples" / "fig5_27_twisted_cube.sdf").read_text()
# A deform whose Jacobian is bounded only near its surface (a guarded correction), an
# animated twist (a correction on time) and a constant one, side by side.
CORRECTED = """union(
  deform(sphere(0.3), (x * (1 + 0.5 * y), y, z)),
  translate(twist(box(0.2), 2 * sin(time)), (1, 0, 0)),
  translate(twist(box(0.2), 4), (-1, 0, 0))
)
"""
_TAG = re.compile(r"// (\d+):(\d+) ")


@pytest.fixture
def analyses(monkeypatch):
    """Every call of the analysis stage (the real one), counted."""
    calls = []
    real = analysis.analyse

    def counted(scene):
        calls.append(scene)
        return real(scene)

    monkeypatch.setattr(analysis, "analyse", counted)
    return calls


@pytest.mark.parametrize("target, view", [("sdf", None), ("shadertoy", None), ("shadertoy", "steps")])
def test_the_analysis_runs_once_per_compile(analyses, target, view):
    result = sdflang.compile(TWISTED, target=target, view=view)
    assert len(analyses) == 1
    assert result.analysis is not None and result.plan.corrections  # the twist is corrected
    assert "Lipschitz correction" in result.glsl


def test_a_scene_with_a_marcher_policy_is_analysed_once(analyses):
    sdflang.compile("marcher(step_factor: global)\ntwist(box(0.2), 4)\n")
    assert len(analyses) == 1


def test_corrections_are_typed_and_the_plan_is_frozen():
    result = sdflang.compile(CORRECTED, target="sdf")
    kinds = {type(c) for c in result.analysis.corrections("auto").values()}
    assert kinds == {TwistCorrection, GuardedCorrection}  # twists: their local bound; the deform: 1/L within its guard
    assert all(c.boxed for c in result.analysis.corrections("auto").values() if isinstance(c, TwistCorrection))  # stays local
    assert isinstance(result.plan, MarchPlan)
    assert result.plan.corrections == result.analysis.corrections("auto")
    for product in (result, result.plan, result.analysis, *result.plan.corrections.values()):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(product, dataclasses.fields(product)[0].name, None)
    with pytest.raises(TypeError):
        result.plan.corrections[0] = None  # a read-only mapping
    assert "dGuard3(" in result.glsl and "dBoxed3(dTwist(" in result.glsl and "iTime" in result.glsl


def test_the_analysis_writes_no_glsl():
    """The GLSL of corrections and step factors lives in the emitters."""
    result = sdflang.compile(CORRECTED, target="sdf").analysis
    for correction in result.corrections("auto").values():
        assert not any(name for name in dir(correction) if "glsl" in name.lower() or name == "helper")
    assert not hasattr(result.step_factor("global"), "glsl")
    assert not hasattr(result, "banner")


def test_the_plan_follows_the_marcher_policy():
    twisted = "marcher(step_factor: global)\ntwist(box(0.2), 4)\n"
    shadertoy = sdflang.compile(twisted)
    assert shadertoy.plan.corrections == {} and shadertoy.plan.step_factor < 1.0
    assert "const float STEP_FACTOR" in shadertoy.glsl
    sdf = sdflang.compile(twisted, target="sdf")  # the sdf target corrects locally by default
    assert sdf.plan.corrections and sdf.plan.exactness == "corrected"


# --- the source map ---------------------------------------------------------------------------


def _compiled_examples():
    for path in EXAMPLES:
        text = path.read_text()
        for target in sorted(compiler.TARGETS):
            yield path, target, sdflang.compile(text, target=target, filename=str(path))


def test_every_generated_line_after_the_banner_has_its_span():
    """Every line the emitters wrote for the scene is mapped, comments and blank lines included;
    where a line carries a ``// L:C`` tag, the recorded span starts there."""
    for path, target, result in _compiled_examples():
        lines = result.glsl.splitlines()
        first = next(n for n, text in enumerate(lines, start=1) if not text.startswith("//"))
        for number in range(first, len(lines) + 1):
            span = result.source_map.locate(number)
            assert span is not None, f"{path.name} ({target}) line {number} unmapped: {lines[number - 1]!r}"
            tag = _TAG.search(lines[number - 1])
            if tag:
                assert (span.line, span.column) == (int(tag.group(1)), int(tag.group(2))), (path.name, number)


def test_a_helper_comment_maps_to_the_node_that_needed_the_helper():
    text = "union(sphere(0.2),\n      torus(0.3, 0.05))\n"
    result = sdflang.compile(text, target="sdf")
    lines = result.glsl.splitlines()
    comment = next(n for n, line in enumerate(lines, start=1) if line.startswith("// Torus"))
    assert (result.source_map.locate(comment).line, result.source_map.locate(comment).column) == (2, 7)


def test_the_source_map_is_not_read_from_comments():
    """A file name that looks like a tag puts ``// 9:9`` into the banner: no span comes of it."""
    result = sdflang.compile("sphere(0.2)\n", target="sdf", filename="<x // 9:9 y>")
    assert "// 9:9" in result.glsl.splitlines()[0]
    assert result.source_map.locate(1) is None
    assert all(span.line == 1 for span in result.source_map.lines.values())


def test_stages_can_be_run_one_by_one():
    source = sdflang.source.SourceFile(TWISTED, "twisted.sdf")
    scene = compiler.front_end(source)
    scene_analysis = compiler.analyse_scene(scene)
    plan = compiler.TARGETS["sdf"].plan(scene_analysis)
    generated = compiler.TARGETS["sdf"].emit(scene, plan, None)
    assert generated.glsl == sdflang.compile(TWISTED, target="sdf", filename="twisted.sdf").glsl
