"""marcher(form: auto), the default: the grid in the marched 3D shader, flat where values are read.

A scene that says nothing about the form gets, for the Shadertoy target, what it gets with
``marcher(form: grid)`` (the same GLSL but for the setting's own line) for its unions of at least
AUTO_GRID_OPERANDS operands (a smaller union is flat: on llvmpipe the grid's frame was 1.19x flat's
at 100 primitives), and for ``--target sdf``
and 2D scenes what it gets with ``marcher(form: flat)``: there the values are the field as
written, which the grid only bounds away from the surface. Stating ``auto`` is the default and
draws no warning. The grid's field and picture against flat's are tested in test_cull_grid.
"""

from __future__ import annotations

import pytest

import sdflang
from sdflang.march_plan import AUTO_FORM, AUTO_GRID_OPERANDS, form_of
from sdflang.cull_grid import MIN_OPERANDS, UnionGrid
from random_unions import random_union

BIG = random_union(AUTO_GRID_OPERANDS, 2, tagged=True, extra=",\n    plane((0, 1, 0), -0.7)")
SMALL = random_union(15, 1)  # below the grid's 16 operands: flat in every form
MIDDLE = random_union(AUTO_GRID_OPERANDS - 1, 3)  # a grid when stated, flat under auto


def _scene_part(glsl: str) -> str:
    """The generated shader without its banner, which quotes the scene's text."""
    return glsl[glsl.index("float sceneSDF("):]


def _compile(head: str, scene: str, target: str = "shadertoy"):
    # "auto" and "grid" and "flat" are four letters each: the same source columns in every tag
    return sdflang.compile(head + scene, target=target)


def test_the_default_is_auto_and_auto_is_grid_in_the_shadertoy_shader():
    default = sdflang.compile("marcher(steps: 128)\n" + BIG)
    stated = _compile("marcher(form: auto)\n", BIG)
    grid = _compile("marcher(form: grid)\n", BIG)
    assert form_of(default.scene, "shadertoy") == AUTO_FORM["shadertoy"] == "grid"
    assert any(isinstance(groups, UnionGrid) for groups in default.plan.instances.values())
    assert _scene_part(stated.glsl) == _scene_part(grid.glsl)
    assert not [d for d in stated.diagnostics if "form" in d.message]


def test_auto_is_flat_for_the_sdf_target():
    stated = _compile("marcher(form: auto)\n", BIG, target="sdf")
    flat = _compile("marcher(form: flat)\n", BIG, target="sdf")
    assert not stated.plan.instances and not stated.plan.hierarchies
    assert _scene_part(stated.glsl) == _scene_part(flat.glsl)
    grid = _compile("marcher(form: grid)\n", BIG, target="sdf")  # stated, the grid still applies
    assert grid.plan.instances and _scene_part(grid.glsl) != _scene_part(flat.glsl)


def test_auto_is_flat_for_2d_scenes():
    circles = ", ".join(f"translate(circle(0.03), ({0.07 * i - 0.7:.2f}, {0.05 * (i % 5):.2f}))" for i in range(20))
    scene = f"union({circles})\n"
    assert form_of(sdflang.compile(scene).scene, "shadertoy") == "flat"
    assert not sdflang.compile(scene).plan.instances


@pytest.mark.parametrize("target", ["shadertoy", "sdf"])
def test_a_union_below_the_grids_size_is_the_flat_one_under_the_default(target):
    assert _scene_part(_compile("marcher(form: auto)\n", SMALL, target).glsl) == \
        _scene_part(_compile("marcher(form: flat)\n", SMALL, target).glsl)


@pytest.mark.parametrize("target", ["shadertoy", "sdf"])
def test_a_union_below_the_defaults_size_is_flat_under_the_default_and_a_grid_when_stated(target):
    assert MIN_OPERANDS < AUTO_GRID_OPERANDS - 1
    auto = _compile("marcher(form: auto)\n", MIDDLE, target)
    assert not auto.plan.instances
    assert _scene_part(auto.glsl) == _scene_part(_compile("marcher(form: flat)\n", MIDDLE, target).glsl)
    grid = _compile("marcher(form: grid)\n", MIDDLE, target)
    assert any(isinstance(groups, UnionGrid) for groups in grid.plan.instances.values())
