"""marcher(form: loop): like operands of a union as rows of a constant array and a loop
(sdflang.instances), against the flat form on real GL and the float64 reference."""

from __future__ import annotations

import re

import numpy as np

import sdflang
from sdflang import cull_grid, gl, instances, reference
from sdflang.compile_bench import grid_primitives
from random_unions import scene_functions


def _union(count: int, tagged: bool = False) -> str:
    shapes = [f"{shape.strip()}{f' @ id {index % 3}' if tagged else ''}" for index, shape in enumerate(grid_primitives(count))]
    return "union(\n    plane((0, 1, 0), -0.5),\n    " + ",\n    ".join(shapes) + "\n)\n"


def test_the_loop_form_is_the_flat_field_and_the_same_ids():
    text = _union(120, tagged=True)
    loop = sdflang.compile("marcher(form: loop)\n" + text)
    flat = sdflang.compile("marcher(form: flat)\n" + text)
    assert loop.plan.instances and not flat.plan.instances
    points = np.random.default_rng(0).uniform(-0.6, 0.6, (100_000, 3))
    distance, ids = reference.distance_and_id(flat.scene, points)
    loop_glsl, flat_glsl = scene_functions(loop), scene_functions(flat)
    loop_d = gl.evaluate_points(loop_glsl, "sceneSDF(q.xyz)", points)
    flat_d = gl.evaluate_points(flat_glsl, "sceneSDF(q.xyz)", points)
    np.testing.assert_array_equal(loop_d, flat_d)  # min does not care about the order
    assert np.max(np.abs(loop_d - distance)) <= 1e-5
    loop_ids = gl.evaluate_points(loop_glsl, "sceneMaterial(q.xyz)", points)
    assert np.mean(loop_ids == ids) > 0.999  # float32 ties aside


def test_one_copy_of_each_operand_kind_and_a_tagged_row_per_operand():
    text = "marcher(form: loop)\n" + _union(90)
    result = sdflang.compile(text, target="sdf")
    body = result.glsl[result.glsl.index("\nfloat sceneSDF(vec3 p) {"):]
    for call in ("sdSphere(", "sdBox(", "sdTorus("):
        assert body.count(call) == 2, call  # two rows an element (each row: the translation's x and y)
    lines = result.glsl.split("\n")
    start = next(n for n, line in enumerate(lines) if line.startswith("const vec4 TRANSLATE_SPHERE["))
    elements = [(number, line) for number, line in enumerate(lines[start + 1:], start=start + 2)
                if line.lstrip().startswith("vec4(")][:15]
    assert lines[start].startswith("const vec4 TRANSLATE_SPHERE[15]") and "struct" not in result.glsl
    source_lines = text.split("\n")
    tagged = []
    for number, line in elements:
        tags = line.split("//")[1].split()
        span = result.source_map.locate(number)
        assert f"{span.line}:{span.column}" == tags[0], (number, line)
        tagged += [int(tag.split(":")[0]) for tag in tags]
    spheres = [n for n, line in enumerate(source_lines, start=1) if line.lstrip().startswith("translate(sphere(")]
    assert tagged == spheres and len(spheres) == 30


def test_what_stays_lines_of_code():
    def groups(text):
        return sdflang.compile("marcher(form: loop)\n" + text, target="sdf").plan.instances

    few = ", ".join(f"translate(sphere(0.1), ({i}, 0, 0))" for i in range(instances.MIN_INSTANCES - 1))
    assert not groups(f"union({few}, box(0.1))")
    enough = ", ".join(f"translate(sphere(0.1), ({i}, 0, 0))" for i in range(instances.MIN_INSTANCES))
    assert groups(f"union({enough})")
    assert not groups(f"smooth_union({enough}, k: 0.1)")
    moving = ", ".join(f"translate(sphere(0.1), ({i}, sin(time), 0))" for i in range(instances.MIN_INSTANCES))
    assert not groups(f"union({moving})")


def test_long_runs_are_split_into_arrays_the_drivers_accept():
    text = "marcher(form: loop)\nunion(" + ", ".join(
        f"translate(sphere(0.001), ({i * 0.003:.3f}, 0, 0))" for i in range(instances.MAX_ROWS + 5)) + ")"
    result = sdflang.compile(text, target="sdf")
    (groups,) = result.plan.instances.values()
    assert [len(g.members) for g in groups] == [instances.MAX_ROWS, 5]
    # each row: the translation's x, four rows an element
    assert "const vec4 TRANSLATE_SPHERE[250]" in result.glsl and "const vec4 TRANSLATE_SPHERE2[2]" in result.glsl
    points = np.random.default_rng(1).uniform(-0.1, 3.2, (4096, 3))
    values = gl.evaluate_points(result.glsl, "sceneSDF(q.xyz)", points)
    assert np.max(np.abs(values - reference.distance(result.scene, points))) <= 1e-5


def test_the_last_elements_spare_rows_repeat_its_last_row():
    """Rows of one or two numbers are read four or two an element; a count that does not fill the
    last element repeats its last row there (min(d, d) = d), never a zero row (a sphere at the
    origin, say, that the scene does not have)."""
    points = np.random.default_rng(5).uniform(-0.3, 1.8, (20_000, 3))
    for tagged, per in ((False, 4), (True, 2)):
        shapes = [f"translate(sphere(0.04), ({i * 0.05:.2f}, 0, 0.5))" + (f" @ id {i % 2 + 1}" if tagged else "")
                  for i in range(1, 34)]
        text = "union(" + ", ".join(shapes) + ")"
        loop = sdflang.compile("marcher(form: loop)\n" + text)
        flat = sdflang.compile("marcher(form: flat)\n" + text)
        assert f"const vec4 TRANSLATE_SPHERE[{-(-33 // per)}]" in loop.glsl
        loop_glsl, flat_glsl = scene_functions(loop), scene_functions(flat)
        np.testing.assert_array_equal(gl.evaluate_points(loop_glsl, "sceneSDF(q.xyz)", points),
                                      gl.evaluate_points(flat_glsl, "sceneSDF(q.xyz)", points))
        if tagged:
            np.testing.assert_array_equal(gl.evaluate_points(loop_glsl, "sceneMaterial(q.xyz)", points),
                                          gl.evaluate_points(flat_glsl, "sceneMaterial(q.xyz)", points))


def test_the_arrays_stay_within_the_drivers_constant_space_and_the_rest_are_lines():
    rng = np.random.default_rng(9)
    centres = rng.uniform(-1, 1, (4_500, 3))
    text = "marcher(form: loop)\nunion(" + ", ".join(
        f"translate(sphere(0.002), ({x:.4f}, {y:.4f}, {z:.4f}))" for x, y, z in centres) + ")"
    result = sdflang.compile(text, target="sdf")
    (groups,) = result.plan.instances.values()
    assert [len(g.members) for g in groups] == [instances.MAX_ROWS] * 4  # a row an element: 4,000 of 4,500
    declared = sum(int(n) for n in re.findall(r"const vec4 \w+\[(\d+)\]", result.glsl))
    assert declared == 4_000 <= cull_grid.MAX_DATA
    body = result.glsl[result.glsl.index("\nfloat sceneSDF(vec3 p) {"):]
    assert body.count("sdSphere(") == 4 + 500  # a call in each loop, a line for each operand past the budget
    points = rng.uniform(-1.1, 1.1, (4096, 3))
    values = gl.evaluate_points(result.glsl, "sceneSDF(q.xyz)", points)
    assert np.max(np.abs(values - reference.distance(result.scene, points))) <= 1e-5
