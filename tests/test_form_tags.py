"""marcher(form: loop | grid): an operand's material tag may sit anywhere along its chain.

``translate(sphere(r) @ id 1, v)`` and ``translate(sphere(r), v) @ id 1`` are one material on
one primitive; both spellings must be rows of the same arrays (before, the first was written
flat, silently), with the flat form's picture and ids on real GL.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import sdflang
from sdflang import gl, reference
from random_unions import random_union, scene_functions

SCENE = ("light point(position: (2, 3, -3), shadow: hard)\ncamera(eye: (0, 0.4, -2.2), target: (0, 0, 0))\n")
PICTURE = (160, 90)
OUTSIDE = re.compile(r"translate\((.*)\) @ id (\d+)$")


def _union(count: int, spelling: str) -> str:
    """``count`` tagged operands over a plane, each tag written after the operand (``outside``),
    on its primitive (``inside``), or on both with the inner one different (``both``: the outer
    tag is the operand's material, in the flat form too)."""
    lines = random_union(count, 6, tagged=True, extra=",\n    plane((0, 1, 0), -0.7)").split("\n")
    out = []
    for line in lines:
        match = OUTSIDE.search(line.rstrip(","))
        if match is None or spelling == "outside":
            out.append(line)
            continue
        shape, vector = match[1].rsplit(", (", 1)
        comma = "," if line.endswith(",") else ""
        inner = int(match[2]) if spelling == "inside" else int(match[2]) % 3 + 1
        tail = f" @ id {match[2]}" if spelling == "both" else ""
        out.append(f"{line[:line.index('translate')]}translate({shape} @ id {inner}, ({vector}){tail}{comma}")
    return "\n".join(out)


def _members(compiled) -> list:
    """The operands each loop or grid holds (indices into the union's children)."""
    (found,) = compiled.plan.instances.values()
    if isinstance(found, list):
        return [group.members for group in found]
    return [kind.members for part in found.parts for kind in part.kinds] + [found.always]


def test_the_spellings_are_the_scene_they_mean():
    outside, inside, both = (_union(40, spelling) for spelling in ("outside", "inside", "both"))
    last = re.compile(r"\) @ id \d,?$", re.M)  # a tag on the whole operand
    assert len(last.findall(outside)) == 40 and not last.findall(inside)
    assert inside.count(" @ id") == outside.count(" @ id") == 40
    assert both.count(" @ id") == 80
    points = np.random.default_rng(2).uniform(-0.8, 0.8, (4096, 3))
    truth = reference.distance_and_id(sdflang.compile(outside).scene, points)
    for text in (inside, both):
        for expected, found in zip(truth, reference.distance_and_id(sdflang.compile(text).scene, points)):
            np.testing.assert_array_equal(found, expected)


@pytest.mark.parametrize("form", ["loop", "grid"])
def test_a_tag_inside_the_chain_groups_as_a_tag_outside(form):
    compiled = {spelling: sdflang.compile(f"marcher(form: {form})\n" + _union(60, spelling), target="shadertoy")
                for spelling in ("outside", "inside", "both")}
    grouped = _members(compiled["outside"])
    assert sum(map(len, grouped if form == "loop" else grouped[:-1])) >= 40  # the grid's last: evaluated everywhere
    for spelling in ("inside", "both"):
        assert _members(compiled[spelling]) == grouped, spelling
        assert scene_functions(compiled[spelling]) == scene_functions(compiled["outside"]), spelling


@pytest.mark.parametrize("form", ["loop", "grid"])
def test_a_tag_inside_the_chain_gives_the_flat_forms_ids_and_picture(form):
    text = _union(60, "inside")
    flat = sdflang.compile("marcher(form: flat)\n" + SCENE + text, target="shadertoy")
    formed = sdflang.compile(f"marcher(form: {form})\n" + SCENE + text, target="shadertoy")
    assert formed.plan.instances and not flat.plan.instances
    points = np.random.default_rng(3).uniform(-0.8, 0.8, (50_000, 3))
    distance, ids = reference.distance_and_id(flat.scene, points)
    assert set(np.unique(ids)) == {0.0, 1.0, 2.0, 3.0}
    flat_ids = gl.evaluate_points(scene_functions(flat), "sceneMaterial(q.xyz)", points)
    formed_ids = gl.evaluate_points(scene_functions(formed), "sceneMaterial(q.xyz)", points)
    if form == "loop":  # the same field: every id but float32 ties between operands
        assert np.mean(formed_ids == flat_ids) > 0.999
    else:  # the flat field wherever it is below the grid's margin (at least its reach)
        (grid,) = formed.plan.instances.values()
        near = distance < min(part.reach for part in grid.parts) - 1e-3
        assert near.mean() > 0.05
        np.testing.assert_array_equal(formed_ids[near], flat_ids[near])
    flat_picture = gl.render_shadertoy(flat.glsl, PICTURE).astype(int)
    formed_picture = gl.render_shadertoy(formed.glsl, PICTURE).astype(int)
    assert flat_picture.std() > 10
    differ = np.abs(flat_picture - formed_picture).max(axis=-1) > 2
    # The loop marches the flat field itself; the grid's marches end within the hit tolerance
    # at their own points (tests/test_cull_grid.py: at most 0.6 % of the pixels differ).
    assert np.mean(differ) <= (0.0 if form == "loop" else 0.006)


@pytest.mark.parametrize("form", ["loop", "grid"])
@pytest.mark.parametrize("spelling", ["translate(sphere(0.05) @ id 2, ({x}, {y}, 0))",
                                      "translate(sphere(0.05), ({x}, {y}, 0)) @ id 2"])
def test_a_union_of_one_material_keeps_it(form, spelling):
    """Every operand a row and all of one id: the union's material is that id, as in flat (the
    loop form gave 0 before)."""
    text = "union(" + ", ".join(spelling.format(x=i % 5 * 0.2, y=i // 5 * 0.2) for i in range(20)) + ")"
    formed = sdflang.compile(f"marcher(form: {form})\n{text}", target="shadertoy")
    assert formed.plan.instances
    points = np.random.default_rng(4).uniform(-0.2, 1.0, (2000, 3))
    np.testing.assert_array_equal(gl.evaluate_points(scene_functions(formed), "sceneMaterial(q.xyz)", points), 2.0)
