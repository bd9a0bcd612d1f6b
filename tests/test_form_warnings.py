"""marcher(form: tree | loop | grid) that applies to no union: a warning at the setting, and the
scene compiled flat (sdflang.form_warnings)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import sdflang
from random_unions import random_union


def _operands(template: str, count: int) -> str:
    return ", ".join(template.format(i=i) for i in range(count))


SMALL = "union(sphere(0.1), translate(box(0.1), (1, 0, 0)))\n"
MOVING = f"union({_operands('translate(sphere(0.1), ({i}, sin(time), 0))', 20)})\n"
MIXED = "union(" + ", ".join(f"translate({shape}, ({i}, 0, 0))" for i, shape in
                             enumerate(["sphere(0.1)", "box(0.1)", "torus(0.1, 0.02)"] * 6)) + ")\n"
TWISTED = f"union({_operands('translate(twist(box(0.1), 2), ({i}, 0, 0))', 20)})\n"
SMOOTH = f"smooth_union({_operands('translate(sphere(0.1), ({i}, 0, 0))', 20)}, k: 0.1 * sin(time))\n"
TAGGED = f"union({_operands('translate(sphere(0.1) @ id 1, ({i}, 0, 0))', 20)}, plane((0, 1, 0), 0.5))\n"

# (scene, form) -> the warning's message, word for word.
MESSAGES = {
    (SMALL, "grid"): "marcher(form: grid) applies to no union of this scene: the union at 2:1 has 2 operands, and the "
                     "form needs 16 grid operands (domain operators down to one primitive, every argument a constant, "
                     "exact outside a bounded box); the scene is written flat",
    (SMALL, "tree"): "marcher(form: tree) applies to no union of this scene: the union, at 2:1: it has 2 operands, and "
                     "the form needs 8 with a bounded box; the scene is written flat",
    (MIXED, "loop"): "marcher(form: loop) applies to no union of this scene: the union at 2:1 has 18 operands, 6 of one "
                     "kind, and the form needs 8 of one kind (the same domain operators down to one primitive, every "
                     "argument a constant); the scene is written flat",
    (MOVING, "loop"): "marcher(form: loop) applies to no union of this scene: the union at 2:1 has 20 operands, none of "
                      "them one the form can write, and the form needs 8 of one kind (the same domain operators down to "
                      "one primitive, every argument a constant); the operand at 2:7 is not one: translate()'s v is not "
                      "a constant (it reads time or a param); the scene is written flat",
    (TWISTED, "grid"): "marcher(form: grid) applies to no union of this scene: the union at 2:1 has 20 operands, none of "
                       "them one the form can write, and the form needs 16 grid operands (domain operators down to one "
                       "primitive, every argument a constant, exact outside a bounded box); the operand at 2:7 is not "
                       "one: its distance can overestimate outside its solid; the scene is written flat",
    (SMOOTH, "tree"): "marcher(form: tree) applies to no union of this scene: the smooth_union, at 2:1: its blend radius "
                      "is not a constant; the scene is written flat",
    ("sphere(0.1)\n", "loop"): "marcher(form: loop) applies to no union of this scene: it has no union; the scene is "
                               "written flat",
}


def _form_warnings(result) -> list:
    return [d for d in result.diagnostics if d.severity == "warning" and d.message.startswith("marcher(form:")]


@pytest.mark.parametrize("scene, form", sorted(MESSAGES), ids=lambda v: v.split("(")[0] if "(" in v else v)
def test_the_warning_says_why_and_the_scene_is_the_flat_one(scene, form):
    result = sdflang.compile(f"marcher(form: {form})\n{scene}")
    (warning,) = _form_warnings(result)
    assert warning.message == MESSAGES[(scene, form)]
    assert (warning.span.line, warning.span.column) == (1, 15)  # the form's value
    assert not result.plan.instances and not result.plan.hierarchies
    flat = sdflang.compile(f"marcher(form: flat)\n{scene}")  # "flat" is as long: the same spans
    assert result.glsl == flat.glsl and not _form_warnings(flat)


@pytest.mark.parametrize("form", ["tree", "loop", "grid"])
def test_no_warning_where_the_form_applies_or_is_not_stated(form):
    assert not _form_warnings(sdflang.compile(f"marcher(form: {form})\n{TAGGED}"))
    two = f"union({SMALL.strip()}, {TAGGED.strip()})"  # one small union, one the form writes
    result = sdflang.compile(f"marcher(form: {form})\n{two}")
    assert not _form_warnings(result) and (result.plan.instances or result.plan.hierarchies)
    assert not _form_warnings(sdflang.compile(f"marcher(steps: 200)\n{SMALL}"))


SCENES = [SMALL, MOVING, MIXED, TWISTED, SMOOTH, TAGGED, "sphere(0.1)\n",
          random_union(15, 1), random_union(16, 1), random_union(40, 2, tagged=True),
          random_union(40, 3, combinator="smooth_union", extra=", k: 0.05"),
          f"union({_operands('translate(sphere(0.1), ({i}, 0, 0))', 7)}, box(0.2))\n",
          f"union({_operands('translate(sphere(0.1), ({i}, 0, 0))', 8)})\n",
          f"union({_operands('translate(onion(sphere(0.1), 0.01), ({i}, 0, 0))', 20)})\n",
          f"union({_operands('translate(round(box(0.1), 0.01), ({i}, 0, 0))', 20)})\n"]


@pytest.mark.parametrize("form", ["tree", "loop", "grid"])
@pytest.mark.parametrize("index", range(len(SCENES)))
def test_the_warning_comes_exactly_where_the_form_writes_nothing(form, index):
    for target in ("shadertoy", "sdf"):
        result = sdflang.compile(f"marcher(form: {form})\n{SCENES[index]}", target=target)
        applied = bool(result.plan.instances or result.plan.hierarchies)
        assert applied != bool(_form_warnings(result)), (target, [d.message for d in _form_warnings(result)])


def test_compile_succeeds_and_prints_the_warning_at_the_setting(tmp_path):
    path = tmp_path / "small.sdf"
    path.write_text(f"marcher(form: grid)\n{SMALL}", encoding="utf-8")
    output = tmp_path / "small.glsl"
    for command in (["compile", str(path), "-o", str(output)], ["check", str(path)]):
        run = subprocess.run([sys.executable, "-m", "sdflang", *command], capture_output=True, text=True, timeout=120)
        assert run.returncode == 0, run.stderr
        assert run.stderr == (f"{path}:1:15: warning: {MESSAGES[(SMALL, 'grid')]}\n"
                              "    marcher(form: grid)\n"
                              "                  ^~~~\n")
    assert "float sceneSDF(vec3 p)" in output.read_text(encoding="utf-8")


def test_rows_past_the_constant_data_budget_are_said_to_be():
    """1,000 rows of 21 numbers each (six translations of a box): 6,000 vec4, past the 4,000 the
    loop form's arrays may take."""
    rng = np.random.default_rng(0)

    def operand(row):
        shape = f"box(({abs(row[0]):.3f}, {abs(row[1]):.3f}, {abs(row[2]):.3f}))"
        for k in range(6):
            shape = f"translate({shape}, ({row[3 + 3 * k]:.3f}, {row[4 + 3 * k]:.3f}, {row[5 + 3 * k]:.3f}))"
        return shape

    result = sdflang.compile("marcher(form: loop)\nunion(" + ", ".join(map(operand, rng.uniform(-1, 1, (1000, 21)))) + ")")
    (warning,) = _form_warnings(result)
    assert warning.message == ("marcher(form: loop) applies to no union of this scene: the rows of the union at 2:1 "
                               "do not fit the 4000 vec4 of constant data a shader may hold; the scene is written flat")
    assert not result.plan.instances
