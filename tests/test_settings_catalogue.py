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
