"""marcher(form: loop): like operands of a union as rows of a constant array and a loop
(sdflang.instances), against the flat form on real GL and the float64 reference."""

from __future__ import annotations

import numpy as np

import sdflang
from sdflang import gl, instances, reference
from sdflang.compile_bench import grid_primitives


def _union(count: int, tagged: bool = False) -> str:
    shapes = [f"{shape.strip()}{f' @ id {index % 3}' if tagged else ''}" for index, shape in enumerate(grid_primitives(count))]
    return "union(\n    plane((0, 1, 0), -0.5),\n    " + ",\n    ".join(shapes) + "\n)\n"


def _functions(result) -> str:
    from sdflang.emit_sdf import emit_scene_functions

    plan = result.plan
    helpers, functions = emit_scene_functions(result.scene, True, plan.corrections, plan.hierarchies,
                                              instances=plan.instances)
    return "\n\n".join(helpers.sources() + [f.text() for f in functions])


def test_the_loop_form_is_the_flat_field_and_the_same_ids():
    text = _union(120, tagged=True)
    loop = sdflang.compile("marcher(form: loop)\n" + text)
    flat = sdflang.compile(text)
    assert loop.plan.instances and not flat.plan.instances
    points = np.random.default_rng(0).uniform(-0.6, 0.6, (100_000, 3))
    distance, ids = reference.distance_and_id(flat.scene, points)
    loop_glsl, flat_glsl = _functions(loop), _functions(flat)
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
        assert body.count(call) == 1, call
    lines = result.glsl.split("\n")
    rows = [number for number, line in enumerate(lines, start=1) if line.lstrip().startswith("Sphere(")]
    assert len(rows) == 30 and result.glsl.count("struct Sphere {") == 1
    source_lines = text.split("\n")
    for row in rows:
        span = result.source_map.locate(row)
        assert source_lines[span.line - 1].lstrip().startswith("translate(sphere("), (row, span)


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
    assert result.glsl.count("struct Sphere {") == 1  # one struct, two arrays of it
    assert "const Sphere TRANSLATE_SPHERE[" in result.glsl and "const Sphere TRANSLATE_SPHERE2[" in result.glsl
    points = np.random.default_rng(1).uniform(-0.1, 3.2, (4096, 3))
    values = gl.evaluate_points(result.glsl, "sceneSDF(q.xyz)", points)
    assert np.max(np.abs(values - reference.distance(result.scene, points))) <= 1e-5
