"""The settings catalogue (sdflang/options.py) is the one declaration its consumers read."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import pytest

import sdflang
from sdflang import bench, check_settings
from sdflang.options import CONSTRUCTORS, IR_CLASSES, has_field, swept_options, value_of, with_values
from sdflang.settings import Marcher

PACKAGE = Path(sdflang.__file__).parent


def _declared_options():
    for name, constructor in CONSTRUCTORS.items():
        for option in constructor.options:
            yield pytest.param(name, option, id=f"{name}.{option.name}")


@pytest.mark.parametrize("constructor, option", list(_declared_options()))
def test_declared_default_is_what_the_ir_assumes(constructor, option):
    """A stated default and the IR's field default must agree, or docs and shader disagree."""
    ir_class = IR_CLASSES[constructor]
    if option.default is None or not has_field(ir_class, option):
        return
    field = {f.name: f for f in dataclasses.fields(ir_class)}[option.attribute]
    if field.default is dataclasses.MISSING:
        return
    assert option.ir_value(option.default) == field.default


def test_unstated_options_read_their_declared_default():
    camera = sdflang.compile("sphere(0.2)").scene.settings.camera
    for option in CONSTRUCTORS["camera"].options:
        assert value_of(camera, option.name) == option.ir_value(option.default)


def test_with_values_sets_fields_by_option_name():
    marcher = with_values(Marcher(), steps=7, normals="central")
    assert (marcher.steps, marcher.normals, marcher.extra) == (7, "central", ())


def test_bench_sweeps_exactly_the_options_that_declare_sweeps():
    names = [p.name for p in bench.default_backend().parameters]
    assert names == [o.name for o in swept_options()] + ["shadows"]
    for option in swept_options():
        parameter = bench.default_backend().parameter(option.name)
        assert (parameter.sweep, parameter.strict) == (option.sweep, option.strict)
        assert parameter.parse(str(option.sweep[0])) == option.sweep[0]


@pytest.mark.parametrize("text", ["steps=0", "steps=1.5", "epsilon=0", "epsilon=nan", "step_factor=1.5",
                                  "step_factor=fast", "hit=maybe"])
def test_bench_rejects_values_the_checker_rejects(text):
    with pytest.raises(ValueError, match=text.split("=")[0]):
        bench.parse_sweep([text], bench.default_backend())


def test_settings_checker_does_not_import_the_scene_checker():
    """check.py uses check_settings.py; the reverse import made a cycle (issue 10)."""
    tree = ast.parse((PACKAGE / "check_settings.py").read_text(encoding="utf-8"))
    imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.module is None
                 for alias in node.names}
    assert "check" not in imported and "sdflang.check" not in imported
    assert check_settings.SettingsChecker  # the module still imports on its own


@pytest.mark.parametrize("statement, expected", [
    ("material m = material(color: (255, 0, 0))", "(1, 0, 0)"),
    ("light point(position: (1, 1, 1), color: (255, 255, 128))", "(1, 1, 0.502)"),
    ("marcher(background: (2, 1, 1))", "(1, 0.5, 0.5)"),
    ("light directional(direction: (0, 1, 0), color: (3, 1.5, 0))", "(1, 0.5, 0) with intensity: 3"),
])
def test_colours_above_one_get_a_located_did_you_mean(statement, expected):
    scene = "sphere(0.2) @ m" if statement.startswith("material") else "sphere(0.2)"
    result = sdflang.compile(f"{statement}\n{scene}\n")
    warnings = [d for d in result.diagnostics if "colour components run from 0 to 1" in d.message]
    assert len(warnings) == 1
    assert warnings[0].message.endswith(f"did you mean {expected}?")
    assert warnings[0].span.line == 1 and statement[warnings[0].span.column - 1] == "("


def test_colours_within_zero_to_one_get_no_warning():
    result = sdflang.compile("material m = material(color: (1, 0.5, 0))\nmarcher(background: (1, 1, 1))\nsphere(0.2) @ m\n")
    assert not [d for d in result.diagnostics if "colour" in d.message]


def _positive_options():
    for name, constructor in CONSTRUCTORS.items():
        for option in constructor.options:
            if option.exclusive and option.minimum == 0:
                yield pytest.param(name, option, id=f"{name}.{option.name}")


@pytest.mark.parametrize("constructor, option", list(_positive_options()))
def test_positive_options_reject_values_a_gpu_may_flush_to_zero(constructor, option):
    """1e-39 is > 0 in double but subnormal in float32 (1e-46 even rounds to 0): the shader could see 0."""
    for tiny in ("1e-39", "1e-46"):
        problem = option.out_of_range(float(tiny))
        assert problem.startswith(">= 1.17549e-38"), (tiny, problem)
    assert option.out_of_range(1.2e-38) == ""
    with pytest.raises(ValueError, match="smallest normal"):
        option.parse_text("1e-40")


def test_a_subnormal_epsilon_is_a_located_error():
    with pytest.raises(sdflang.CompileError) as raised:
        sdflang.compile("marcher(epsilon: 1e-45)\nsphere(0.2)\n")
    [error] = raised.value.diagnostics
    assert error.message.startswith("option 'epsilon' of marcher() must be >= 1.17549e-38")
    assert (error.span.line, error.span.column) == (1, 18)


@pytest.mark.parametrize("attenuation, problem", [
    ("(1e-46, 0, 0)", "error"),  # every factor rounds to 0 in float32: 1 / 0
    ("(1e-39, 0, 0)", "error"),  # subnormal: a GPU may flush it to 0
    ("(1e-39, 1, 0)", "warning"),  # kc is 0 on such a GPU: infinitely bright at the light
    ("(1.2e-38, 1, 0)", None),
])
def test_attenuation_counts_only_factors_a_gpu_keeps(attenuation, problem):
    text = f"light point(position: (1, 1, 1), attenuation: {attenuation})\nsphere(0.2)\n"
    try:
        diagnostics = sdflang.compile(text).diagnostics
    except sdflang.CompileError as error:
        diagnostics = error.diagnostics
    found = [d.severity for d in diagnostics if "attenuation" in d.message or "kc = 0" in d.message]
    assert found == ([problem] if problem else [])
    assert all(d.span.line == 1 and d.span.column == 47 for d in diagnostics)


def test_an_orbit_radius_a_gpu_may_flush_to_zero_is_a_located_error():
    """eye and target 1e-40 apart: distinct in double, but the radius is subnormal in float32."""
    with pytest.raises(sdflang.CompileError) as raised:
        sdflang.compile("camera(eye: (0, 0, 1e-40), target: (0, 0, 0), orbit: mouse)\nsphere(0.2)\n")
    [error] = raised.value.diagnostics
    assert error.message.startswith("option 'eye' of camera() makes the orbit radius |eye - target| = 1e-40, below")
    assert (error.span.line, error.span.column) == (1, 13)
    assert sdflang.compile("camera(eye: (0, 0, 1e-30), target: (0, 0, 0), orbit: mouse)\nsphere(0.2)\n").glsl
