"""The ids that named materials get: never one that parts of the scene have otherwise."""

from __future__ import annotations

import sdflang
from sdflang.check_settings import scene_material_ids
from sdflang.scene import Material


def _named_ids(scene) -> dict[str, int]:
    ids, stack = {}, [scene.root]
    while stack:
        node = stack.pop()
        if isinstance(node, Material):
            if node.name is not None:
                ids[node.name] = node.material_id
            stack.append(node.shape)
        else:
            stack.extend(node.children)
    return ids


def test_a_named_material_does_not_take_the_id_of_untagged_parts():
    result = sdflang.compile("material floor = material(color: (0.5, 0.5, 0.6))\n"
                             "union(box(0.15), plane((0, 1, 0), -0.15) @ floor)")
    ids = _named_ids(result.scene)
    assert ids["floor"] != 0
    assert scene_material_ids(result.scene.root) == {0, ids["floor"]}
    spec = {m.name: m for m in result.scene.settings.materials}["floor"]
    assert spec.material_id == ids["floor"] and spec.color == (0.5, 0.5, 0.6)


def test_a_fully_tagged_scene_keeps_id_0_for_its_first_named_material():
    result = sdflang.compile("material floor = material(color: (0.5, 0.5, 0.6))\n"
                             "union(box(0.15) @ id 1, plane((0, 1, 0), -0.15) @ floor)")
    assert _named_ids(result.scene) == {"floor": 0}


def test_a_named_material_without_a_colour_stays_white_beside_untagged_parts():
    result = sdflang.compile("material shiny = material(specular: 1, shininess: 3)\n"
                             "union(sphere(0.2) @ shiny, translate(box(0.1), (0.4, 0, 0)))")
    spec = {m.name: m for m in result.scene.settings.materials}["shiny"]
    assert spec.material_id != 0
    assert spec.color == (1.0, 1.0, 1.0)  # the palette's id 0, as without the untagged box


def test_a_computed_id_tag_is_not_shared_with_a_named_material():
    result = sdflang.compile("material a = material(color: (1, 1, 0))\n"
                             "material b = material(color: (0, 1, 1))\n"
                             "let k = 1\n"
                             "union(sphere(0.1) @ a, translate(sphere(0.1), (0.3, 0, 0)) @ b,"
                             " translate(sphere(0.1), (-0.3, 0, 0)) @ id k)")
    ids = _named_ids(result.scene)
    assert ids["a"] == 0 and ids["b"] not in (0, 1)


def test_a_named_material_that_no_part_uses_is_warned_about_once():
    report = sdflang.check_source("material m = material(color: (1, 0, 0))\nlet unused = 1\nsphere(0.1)\n",
                                  "scene.sdf")
    assert report.ok
    assert [(d.severity, d.message) for d in report.diagnostics] == [
        ("warning", "material 'm' is not used by the scene"),
        ("warning", "'unused' is bound but never used"),
    ]
