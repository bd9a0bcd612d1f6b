"""Every catalogue entry's GLSL, run on real GL, agrees with the float64 reference evaluator.

For each entry of :data:`sdflang.catalogue.ENTRIES` the scenes of :data:`CASES` (the
entry's own example plus cases where its parameters matter: time-dependent
arguments, number vs vector sizes, offsets, default and named arguments, ...) are
compiled with the ``sdf`` target and evaluated by GL (moderngl/EGL) at thousands of
points around the shape, half of them near the surface. The float32 GL result must
match :func:`sdflang.reference.distance` to 1e-5 of the sampled region's size.

Adding a catalogue entry without adding it to :data:`CASES` fails
:func:`test_every_entry_has_gl_cases`.
"""

from __future__ import annotations

import numpy as np
import pytest

import sdflang
from sdflang import gl, reference
from sdflang.catalogue import ENTRIES, Entry
from sdflang.emit_sdf import emit_scene_functions
from sdflang.scene import ShapeNode, walk

TIME = 0.7
RELATIVE_TOLERANCE = 1e-5


def entry_key(entry: Entry) -> str:
    return f"{entry.dim}D {entry.signature}"


# Extra scenes per entry, by entry_key; each entry's own example is always tested too.
# A case is a scene text, or (scene text, half-width of the sampled cube).
CASES: dict[str, list] = {
    # 2D primitives
    "2D circle(r)": ["circle(r: 0.25)", "circle(0.1 + 0.1 * time)", "circle(0)"],
    "2D rect(half_size)": ["rect(0.2)", "rect(half_size: (0.1, 0.3))", "rect((0.1 * time, 0.2))"],
    "2D polygon(points...)": [
        "polygon((-0.4, -0.3), (0.4, -0.3), (0.4, 0.3), (0.1, -0.1), (-0.1, -0.1), (-0.4, 0.3))",
        "polygon((0.3, 0), (0, 0.3), (-0.3, 0), (0, -0.3 * time))",
        "polygon((-0.4, -0.3), (0.4, 0.3), (0.4, -0.3), (-0.4, 0.3))",  # a chain crossing itself: even-odd
    ],
    "2D triangle(a, b, c)": [
        "triangle((0, 0.3), (0.3, -0.2), (-0.3, -0.2))",  # clockwise
        "triangle((-0.5, 0), (0.4, 0.05), (0.5, 0.3))",  # obtuse
        "triangle(a: (0, 0), b: (0.3, 0), c: (0, 0.3 * time))",
    ],
    "2D line(a, b)": ["line((0.1, -0.2), (0.4, 0.3))", "line((0.2, 0.1), (0.2, 0.5))", "line((0, 0), (cos(time), sin(time)))"],
    "2D segment(a, b)": [
        "segment((-0.3, -0.2), (0.4, 0.3))",
        "segment((0.1, 0.1), (0.1, 0.1))",  # a point
        "segment(b: (0.3, 0.2 * time), a: (-0.1, 0))",
    ],
    # 3D primitives
    "3D line(a, b)": ["line((0.1, -0.2, 0.3), (0.4, 0.3, -0.1))", "line((0, 0, 0), (cos(time), 0, sin(time)))"],
    "3D segment(a, b)": [
        "segment((-0.3, -0.2, 0.1), (0.4, 0.3, -0.2))",
        "segment((0.1, 0.1, 0.1), (0.1, 0.1, 0.1))",
        "segment((0, 0, 0), (0.3 * time, 0.2, 0))",
    ],
    "3D sphere(r)": ["sphere(r: 0.4)", "sphere(0.3 * time)"],
    "3D box(half_size)": ["box(0.25)", "box(half_size: (0.1, 0.4, 0.2))", "box((0.2, 0.1 + 0.1 * time, 0.3))"],
    "3D plane(normal, offset=0)": [
        "plane((0, 0, -1))",
        "plane((1, 2, -2), 0.1)",  # normalized at compile time
        "plane(offset: -0.2, normal: (0, 3, 0))",
        "plane((sin(time), 1, 0), 0.1 * time)",  # normalized in GLSL
    ],
    "3D capsule(a, b, r)": ["capsule((-0.2, 0.1, 0), (0.3, -0.2, 0.2), 0.05)", "capsule((0, 0, 0), (0, 0, 0), 0.2)",
                            "capsule(a: (0, 0, 0), b: (0.3, 0, 0), r: 0.1 * time)"],
    "3D torus(major, minor)": ["torus(minor: 0.1, major: 0.4)", "torus(0.3, 0.05 + 0.05 * time)"],
    "3D cylinder(r)": ["cylinder(0.3)", "cylinder(0.2 * time)"],
    "3D cylinder(r, half_height)": ["cylinder(0.3, 0.1)", "cylinder(half_height: 0.4, r: 0.2)", "cylinder(0.2, 0.3 * time)"],
    # isometries and scale
    "2D translate(s, v)": ["translate(rect((0.1, 0.2)), (-0.2, 0.3))", "translate(circle(0.2), (0.3 * sin(time), 0.1))"],
    "3D translate(s, v)": ["translate(box((0.1, 0.2, 0.05)), (-0.2, 0.3, 0.1))", "translate(sphere(0.2), (0, 0, 0.4 * time))"],
    "2D mirror(s, normal)": ["mirror(translate(rect(0.1), (0.3, 0.1)), (1, 1))", "mirror(translate(circle(0.1), (0.2, 0)), (cos(time), sin(time)))"],
    "3D mirror(s, normal)": ["mirror(translate(box(0.1), (0.3, 0.1, 0)), (1, 2, 3))",
                             "mirror(translate(sphere(0.1), (0.2, 0, 0)), (cos(time), 0, sin(time)))"],
    "2D mirror(s, a, b)": ["mirror(translate(rect(0.1), (0.3, 0.1)), (0, 0.2), (0.3, -0.1))",
                           "mirror(circle(0.1), (0, 0), (1, time))"],
    "2D scale(s, k)": ["scale(translate(rect((0.1, 0.05)), (0.2, 0.1)), -2)", "scale(rect(0.1), 0.5)", "scale(circle(0.1), 1 + time)"],
    "3D scale(s, k)": ["scale(translate(box((0.1, 0.05, 0.02)), (0.2, 0.1, 0)), -1.5)", "scale(box(0.1), 1 + time)"],
    "2D repeat(s, period)": ["repeat(rect((0.1, 0.05)), (0.5, 0.3))", "repeat(circle(0.1), 0.3 + 0.1 * time)"],
    "3D repeat(s, period)": ["repeat(box((0.1, 0.05, 0.02)), (0.5, 0.3, 0.2))", "repeat(sphere(0.1), (0.5, 0.3 * time + 0.3, 0.4))"],
    "2D rotate(s, angle)": ["rotate(translate(rect((0.2, 0.05)), (0.3, 0)), 0.4)", "rotate(translate(circle(0.1), (0.3, 0)), time)",
                            "rotate(angle: -1, s: rect((0.2, 0.1)))"],
    "3D rotXY(s, angle)": ["rotXY(translate(box((0.2, 0.05, 0.1)), (0.3, 0, 0)), 0.4)", "rotXY(translate(sphere(0.1), (0.3, 0, 0)), time)"],
    "3D rotYZ(s, angle)": ["rotYZ(translate(box((0.05, 0.2, 0.1)), (0, 0.3, 0)), 0.4)", "rotYZ(translate(sphere(0.1), (0, 0.3, 0)), time)"],
    "3D rotXZ(s, angle)": ["rotXZ(translate(box((0.2, 0.1, 0.05)), (0.3, 0, 0)), 0.4)", "rotXZ(translate(sphere(0.1), (0.3, 0, 0)), time)"],
    # combinators (three operands where variadic)
    "2D union(shapes...)": ["union(circle(0.2), translate(rect(0.1), (0.3, 0)), translate(circle(0.1), (0, 0.3 * time)))"],
    "3D union(shapes...)": ["union(sphere(0.2), translate(box(0.1), (0.3, 0, 0)), translate(sphere(0.1), (0, 0.3 * time, 0)))"],
    "2D intersect(shapes...)": ["intersect(circle(0.3), translate(rect(0.2), (0.2, 0)), translate(circle(0.3), (0, 0.2 * time)))"],
    "3D intersect(shapes...)": ["intersect(sphere(0.3), translate(box(0.2), (0.2, 0, 0)), translate(sphere(0.3), (0, 0.2 * time, 0)))"],
    "2D subtract(shapes...)": ["subtract(rect(0.3), circle(0.2), translate(circle(0.1), (0.3, 0.3 * time)))"],
    "3D subtract(shapes...)": ["subtract(box(0.3), sphere(0.35), translate(sphere(0.1), (0.3, 0.3 * time, 0)))"],
    "2D smooth_union(shapes..., k: number=0.1)": [
        "smooth_union(circle(0.2), translate(rect(0.1), (0.3, 0)))",  # default k
        "smooth_union(circle(0.2), translate(circle(0.1), (0.3, 0)), translate(circle(0.1), (0, 0.3)), k: 0.05 + 0.1 * time)",
    ],
    "3D smooth_union(shapes..., k: number=0.1)": [
        "smooth_union(sphere(0.2), translate(box(0.1), (0.3, 0, 0)))",
        "smooth_union(sphere(0.2), translate(sphere(0.1), (0.3, 0, 0)), translate(sphere(0.1), (0, 0.3, 0)), k: 0.2 * time)",
    ],
    "2D smooth_intersect(shapes..., k: number=0.1)": [
        "smooth_intersect(circle(0.3), translate(rect(0.2), (0.2, 0)))",
        "smooth_intersect(circle(0.3), translate(circle(0.3), (0.2, 0)), translate(circle(0.3), (0, 0.2)), k: 0.2 * time)",
    ],
    "3D smooth_intersect(shapes..., k: number=0.1)": [
        "smooth_intersect(sphere(0.3), translate(box(0.2), (0.2, 0, 0)))",
        "smooth_intersect(sphere(0.3), translate(sphere(0.3), (0.2, 0, 0)), translate(sphere(0.3), (0, 0.2, 0)), k: 0.2 * time)",
    ],
    "2D smooth_subtract(shapes..., k: number=0.1)": [
        "smooth_subtract(rect(0.3), circle(0.2))",
        "smooth_subtract(rect(0.3), circle(0.2), translate(circle(0.1), (0.3, 0.3)), k: 0.2 * time)",
    ],
    "3D smooth_subtract(shapes..., k: number=0.1)": [
        "smooth_subtract(box(0.3), sphere(0.35))",
        "smooth_subtract(box(0.3), sphere(0.35), translate(sphere(0.1), (0.3, 0.3, 0)), k: 0.2 * time)",
    ],
    # distance operators
    "2D invert(s)": ["invert(translate(rect((0.2, 0.1)), (0.1, 0)))"],
    "3D invert(s)": ["invert(translate(box((0.2, 0.1, 0.3)), (0.1, 0, 0)))"],
    "2D inflate(s, r)": ["inflate(segment((0, 0), (0.3, 0.1)), 0.1)", "inflate(rect(0.3), -0.1)", "inflate(rect(0.1), 0.1 * time)"],
    "3D inflate(s, r)": ["inflate(segment((0, 0, 0), (0.3, 0.1, 0)), 0.1)", "inflate(box(0.3), -0.1)", "inflate(box(0.1), 0.1 * time)"],
    "2D onion(s, thickness)": ["onion(rect((0.3, 0.2)), 0.05)", "onion(circle(0.3), 0.05 * time)"],
    "3D onion(s, thickness)": ["onion(box((0.3, 0.2, 0.1)), 0.05)", "onion(sphere(0.3), 0.05 * time)"],
    # 2D -> 3D operators, twist, deform
    "3D revolve(s, offset=0)": [
        "revolve(translate(rect((0.05, 0.1)), (0.3, 0.1)))",  # default offset
        "revolve(rect((0.05, 0.1)), offset: 0.3)",
        "revolve(triangle((0, 0), (0.2, 0), (0.1, 0.3)), 0.1 * time)",
    ],
    "3D extrude(s)": ["extrude(rect((0.2, 0.1)))", "extrude(triangle((-0.3, -0.2), (0.3, -0.2), (0, 0.3)))"],
    "3D extrude(s, half_height)": ["extrude(circle(0.2), half_height: 0.3)", "extrude(triangle((-0.3, -0.2), (0.3, -0.2), (0, 0.3)), 0.2 * time)"],
    "3D twist(s, k)": ["twist(rotYZ(box(0.2), pi/4), 10)", "twist(box((0.3, 0.1, 0.05)), -3)", "twist(box((0.3, 0.1, 0.05)), time)"],
    "2D deform(s, map)": ["deform(rect(0.2), (x + 0.1 * sin(5 * y), y))", "deform(circle(0.2), (x * (1 + 0.5 * time), y - 0.1 * time))"],
    # Quilez-style 2D primitives (issue 17)
    "2D ellipse(radii)": ["ellipse(0.3)", "ellipse((0.1, 0.45))", "ellipse((0.3, 0.2 + 0.1 * time))"],
    "2D rounded_rect(half_size, r)": ["rounded_rect(0.3, 0.1)", "rounded_rect((0.3, 0.1), 0.5)", "rounded_rect((0.3, 0.2), 0.1 * time)"],
    "2D regular_polygon(r, n)": ["regular_polygon(0.4, 3)", "regular_polygon(0.3, 8)", "regular_polygon(0.2 + 0.1 * time, 6)"],
    "2D equilateral_triangle(r)": ["equilateral_triangle(0.5)", "equilateral_triangle(0.3 * time)"],
    "2D isosceles_triangle(half_base, height)": ["isosceles_triangle(0.5, 0.1)", "isosceles_triangle(0.1, 0.4 * time)"],
    "2D trapezoid(r1, r2, half_height)": ["trapezoid(0.1, 0.4, 0.3)", "trapezoid(0.3, 0, 0.2)", "trapezoid(0.2, 0.1 * time, 0.3)"],
    "2D rhombus(half_diagonals)": ["rhombus(0.3)", "rhombus((0.1, 0.4 * time))"],
    "2D star(r, n, inner)": ["star(0.5, 8, 0.3)", "star(0.3, 3, 0.4)", "star(0.4, 6, 0.1 + 0.1 * time)"],
    "2D pie(r, angle)": ["pie(0.4, 2.5)", "pie(0.3, 3.3)", "pie(0.4, time)"],
    "2D arc(r, angle, thickness)": ["arc(0.4, 0.5, 0.1)", "arc(0.3, 2.9, 0.1)", "arc(0.3, 1 + time, 0.05)"],
    "2D vesica(r, d)": ["vesica(0.3, 0.05)", "vesica(0.2, 0.3)", "vesica(0.4, 0.2 * time)"],
    "2D bezier(a, b, c)": ["bezier((-0.3, 0.3), (0.5, 0.4), (0.1, -0.4))", "bezier((-0.4, 0), (0.01, 0.02), (0.4, 0))",
                           "bezier((-0.4, 0), (0, 0), (0.4, 0))", "bezier((0, 0), (0.3, 0.3 * time), (0.4, -0.2))"],
    # Quilez-style 3D primitives (issue 17)
    "3D ellipsoid(radii)": ["ellipsoid(0.3)", "ellipsoid((0.5, 0.05, 0.3))", "ellipsoid((0.3, 0.2 + 0.1 * time, 0.2))"],
    "3D octahedron(r)": ["octahedron(0.2)", "octahedron(0.3 * time)"],
    "3D rounded_box(half_size, r)": ["rounded_box(0.3, 0.1)", "rounded_box((0.3, 0.1, 0.2), 0.5)", "rounded_box((0.3, 0.2, 0.1), 0.05 * time)"],
    "3D box_frame(half_size, thickness)": ["box_frame(0.3, 0.05)", "box_frame((0.3, 0.1, 0.2), 0.5)", "box_frame((0.3, 0.2, 0.25), 0.04 * time)"],
    "3D capped_cone(r1, r2, half_height)": ["capped_cone(0.1, 0.4, 0.2)", "capped_cone(0.3, 0, 0.3)", "capped_cone(0.2, 0.1 * time, 0.3)"],
    "3D cone(r, height)": ["cone(0.5, 0.2)", "cone(0.2, 0.4 * time)"],
    "3D round_cone(r1, r2, height)": ["round_cone(0.05, 0.2, 0.3)", "round_cone(0.3, 0.1, 0.15)", "round_cone(0.2, 0.1, 0.4 * time)"],
    "3D hex_prism(r, half_height)": ["hex_prism(0.4, 0.05)", "hex_prism(0.2, 0.3 * time)"],
    "3D tri_prism(r, half_height)": ["tri_prism(0.4, 0.05)", "tri_prism(0.2, 0.3 * time)"],
    "3D capped_torus(major, minor, angle)": ["capped_torus(0.3, 0.1, 0.8)", "capped_torus(0.3, 0.05, 3.5)", "capped_torus(0.3, 0.05, time)"],
    "3D link(half_length, major, minor)": ["link(0, 0.2, 0.05)", "link(0.2, 0.1, 0.15)", "link(0.1 * time, 0.2, 0.05)"],
    "3D pyramid(half_base, height)": ["pyramid(0.4, 0.1)", "pyramid(0.2, 0.5 * time)"],
    "3D solid_angle(r, angle)": ["solid_angle(0.4, 2.2)", "solid_angle(0.3, time)"],
    "3D rhombus(half_diagonals, half_height, r=0)": ["rhombus((0.2, 0.4), 0.2)", "rhombus(r: 0.05, half_diagonals: (0.3, 0.1), half_height: 0.1 * time)"],
    "3D vertical_capsule(half_height, r)": ["vertical_capsule(0, 0.3)", "vertical_capsule(0.3 * time, 0.1)"],
    # issue 17's operators
    "2D round(s, r)": ["round(rect(0.3), -0.1)", "round(segment((0, 0), (0.3, 0.1)), 0.1 * time)"],
    "3D round(s, r)": ["round(box(0.3), -0.1)", "round(box(0.1), 0.1 * time)"],
    "2D scale(s, factors)": ["scale(translate(rect(0.1), (0.1, 0)), (0.5, 2))", "scale(circle(0.2), (1 + 0.5 * time, 1))"],
    "3D scale(s, factors)": ["scale(translate(box(0.1), (0.1, 0, 0)), (0.5, 2, 1))", "scale(sphere(0.2), (1, 1 + time, 1))"],
    "2D elongate(s, h)": ["elongate(rect(0.1), 0.1)", "elongate(circle(0.1), (0.1 * time, 0.2))"],
    "3D elongate(s, h)": ["elongate(box(0.1), 0.1)", "elongate(torus(0.2, 0.05), (0, 0.1 * time, 0.1))"],
    "2D repeat(s, period, count)": ["repeat(rect((0.04, 0.03)), (0.2, 0.15), (2, 4))", "repeat(circle(0.05), 0.1 + 0.1 * time, 5)"],
    "3D repeat(s, period, count)": ["repeat(box(0.03), (0.2, 0.15, 0.1), (2, 4, 1))", "repeat(sphere(0.05), 0.1 + 0.1 * time, 4)"],
    "2D repeat_polar(s, n)": ["repeat_polar(translate(rect((0.05, 0.1)), (0.3, 0)), 5)", "repeat_polar(translate(circle(0.1), (0.3, 0.1 * time)), 3)"],
    "3D repeat_polar(s, n)": ["repeat_polar(translate(box(0.05), (0.3, 0.1, 0)), 8)", "repeat_polar(translate(sphere(0.1), (0.3, 0, 0.1 * time)), 2)"],
    "2D fold_x(s)": ["fold_x(translate(rect((0.2, 0.15)), (0.1, 0)))", "fold_x(translate(circle(0.1), (0.3 * time, 0.1)))"],
    "2D fold_y(s)": ["fold_y(translate(rect(0.1), (0.1, 0.25)))", "fold_y(translate(circle(0.1), (0.1, 0.3 * time)))"],
    "3D fold_x(s)": ["fold_x(translate(box(0.1), (0.2, 0.1, 0)))", "fold_x(translate(sphere(0.1), (0.3 * time, 0, 0)))"],
    "3D fold_y(s)": ["fold_y(translate(box(0.1), (0, 0.2, 0.1)))", "fold_y(translate(sphere(0.1), (0, 0.3 * time, 0)))"],
    "3D fold_z(s)": ["fold_z(translate(box(0.1), (0.1, 0, 0.2)))", "fold_z(translate(sphere(0.1), (0, 0, 0.3 * time)))"],
    "3D bend(s, k)": ["bend(box((0.4, 0.05, 0.05)), -2)", "bend(translate(box((0.3, 0.05, 0.1)), (0, 0.1, 0)), time)"],
    "3D deform(s, map)": ["deform(box(0.2), (x, y + 0.1 * sin(10 * x), z * z + z))",
                          "deform(sphere(0.2), (x + 0.1 * sin(time * z), y, z))"],
}
# blend_union, blend_intersect, blend_subtract: smooth_*'s field (their materials are mixed in the
# shader, tests/test_material_blend.py); their cases are smooth_*'s under the new name.
CASES.update({key.replace("smooth_", "blend_"): [case.replace("smooth_", "blend_") for case in cases]
              for key, cases in list(CASES.items()) if "smooth_" in key})


def _cases():
    params = []
    for entry in ENTRIES:
        key = entry_key(entry)
        for index, case in enumerate([entry.example] + CASES.get(key, [])):
            text, half_width = case if isinstance(case, tuple) else (case, 0.8)
            params.append(pytest.param(entry, text, half_width, id=f"{key} #{index}"))
    return params


def _entries_used(scene) -> list[Entry]:
    return [node.entry for node in walk(scene.root) if isinstance(node, ShapeNode)]


def sample_points(scene, half_width: float, count: int = 4096, seed: int = 0) -> np.ndarray:
    """``count`` points in the cube [-half_width, half_width]^dim: half uniform, half the
    uniform candidates closest to the surface (by the reference's |distance|)."""
    rng = np.random.default_rng(seed)
    uniform = rng.uniform(-half_width, half_width, (count // 2, scene.dim))
    candidates = rng.uniform(-half_width, half_width, (count * 8, scene.dim))
    nearest = np.argsort(np.abs(reference.distance(scene, candidates, TIME)))[: count - count // 2]
    return np.concatenate([uniform, candidates[nearest]])


def gl_values(glsl: str, dim: int, points: np.ndarray, function: str = "sceneSDF") -> np.ndarray:
    swizzle = "xy" if dim == 2 else "xyz"
    return gl.evaluate_points(glsl, f"{function}(q.{swizzle})", points, time=TIME)


def test_every_entry_has_gl_cases():
    """Each catalogue entry has extra cases here, and the cases exercise exactly that entry."""
    keys = {entry_key(e) for e in ENTRIES}
    assert len(keys) == len(ENTRIES), "two catalogue entries share a dimension and signature"
    missing = sorted(keys - set(CASES))
    assert not missing, f"catalogue entries without GL cases in tests/test_gl_catalogue.py: {missing}"
    stale = sorted(set(CASES) - keys)
    assert not stale, f"GL cases for entries that are no longer in the catalogue: {stale}"
    for entry in ENTRIES:
        for case in [entry.example] + CASES[entry_key(entry)]:
            text = case[0] if isinstance(case, tuple) else case
            scene = sdflang.compile(text, target="sdf").scene
            assert any(used is entry for used in _entries_used(scene)), f"{text!r} does not use {entry_key(entry)}"


@pytest.mark.parametrize("entry, text, half_width", _cases())
def test_entry_on_gl_matches_reference(entry, text, half_width):
    result = sdflang.compile(text, target="sdf")
    scene = result.scene
    assert any(used is entry for used in _entries_used(scene))
    points = sample_points(scene, half_width)
    # sceneSDF carries the analysis's local Lipschitz corrections; the reference applies the same.
    expected = reference.distance(scene, points, TIME, corrections=result.analysis.corrections())
    on_gl = gl_values(result.glsl, scene.dim, points)
    assert np.all(np.isfinite(on_gl))
    error = np.max(np.abs(on_gl - expected))
    assert error <= RELATIVE_TOLERANCE * half_width, f"max |GL - reference| = {error:.3g} for {text}"


MATERIAL_SCENES = [
    "union(rotXZ(box(0.3), pi/4), translate(sphere(0.2), (0.45, 0.1, 0)) @ id 1)",
    "union(translate(sphere(0.2), (0.3, 0, 0)) @ id 2, translate(box(0.15), (-0.3, 0, 0)) @ id 5, plane((0, 1, 0), -0.3) @ id 7)",
    "subtract(box(0.3) @ id 3, translate(sphere(0.2), (0.2, 0.1, 0)) @ id 4)",
    "intersect(rotYZ(torus(0.3, 0.05), pi/4) @ id 0, plane((0, 0, -1)) @ id 9)",
    "smooth_union(circle(0.2) @ id 1, translate(rect(0.1), (0.3, 0)) @ id 2, translate(circle(0.1), (0, 0.3)) @ id 3, k: 0.05)",
    "smooth_subtract(rect(0.3) @ id 6, translate(circle(0.2), (0.1, 0.3 * time)) @ id 8)",
    # a tag under operators, next to an untagged part (id 0)
    "rotXY(union(sphere(0.2) @ id 4, translate(box(0.1), (0.3, 0, 0))), 0.3)",
    # a blending combinator picks the material of the side that dominates (weight <= 1/2: the first)
    "blend_union(sphere(0.2) @ id 1, translate(box(0.15), (0.25, 0, 0)) @ id 2, k: 0.2)",
    # an outer tag overrides the tags inside it
    "union(union(circle(0.2) @ id 1, translate(circle(0.1), (0.3, 0)) @ id 2) @ id 5, translate(rect(0.1), (-0.3, 0)) @ id 6)",
]


def _away_from_ties(scene, points: np.ndarray, ids: np.ndarray, step: float = 1e-4) -> np.ndarray:
    """Points whose reference id stays the same when moved by ``step`` along each axis.

    The id changes only where a combinator's operands tie; float32 can pick the other
    side there, so the comparison leaves out points within ``step`` of such a place.
    """
    stable = np.ones(len(points), dtype=bool)
    for axis in range(scene.dim):
        for sign in (-1.0, 1.0):
            moved = points.copy()
            moved[:, axis] += sign * step
            stable &= reference.distance_and_id(scene, moved, TIME)[1] == ids
    return stable


@pytest.mark.parametrize("text", MATERIAL_SCENES)
def test_scene_material_on_gl_matches_reference(text):
    scene = sdflang.compile(text, target="sdf").scene
    helpers, functions = emit_scene_functions(scene, with_material=True)
    glsl = "\n\n".join(helpers.sources() + [f.text() for f in functions])
    points = sample_points(scene, 0.8)
    distance, ids = reference.distance_and_id(scene, points, TIME)
    assert len(set(ids.tolist())) >= 2, "the sample should see several materials"
    clear = _away_from_ties(scene, points, ids)
    assert clear.sum() > 0.9 * len(points)
    on_gl_ids = gl_values(glsl, scene.dim, points, "sceneMaterial")
    np.testing.assert_array_equal(on_gl_ids[clear], ids[clear])
    on_gl_distance = gl_values(glsl, scene.dim, points, "sceneSDF")
    assert np.max(np.abs(on_gl_distance - distance)) <= RELATIVE_TOLERANCE * 0.8
