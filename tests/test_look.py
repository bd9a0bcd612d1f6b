"""look(...): the modern default style, the thesis style, and what each costs in scene evaluations."""

from __future__ import annotations

import numpy as np
import pytest

import sdflang
from sdflang.render import render_result

from look_counts import evaluations

THESIS = "look(style: thesis)\n"

SCENES = {
    "sphere": "sphere(0.2)",
    "design card": "union(rotXZ(box(0.2), pi/4), sphere(0.25) @ id 1)",
    "floor and shadows": ("light point(position: (2, 3, -1), shadow: soft)\nlight directional(direction: (-1, 1, 0), "
                          "shadow: hard)\nmaterial 1 = material(specular: 0.5)\n"
                          "union(translate(plane((0, 1, 0)), (0, -0.3, 0)), sphere(0.2) @ id 1)"),
    "camera and floor": ("camera(eye: (1, 1, -2), target: (0, 0, 0))\n"
                         "union(translate(plane((0, 1, 0)), (0, -0.3, 0)), twist(box(0.2), 2))"),
}


@pytest.mark.parametrize("text", SCENES.values(), ids=SCENES.keys())
def test_the_modern_default_costs_the_evaluations_of_the_thesis_style(text):
    """Pixel by pixel, the default style calls sceneSDF as often as look(style: thesis) (and today's
    default): its sky, fog, hemisphere ambient and tone mapping read no field."""
    modern = evaluations(sdflang.compile(text).glsl)
    thesis = evaluations(sdflang.compile(THESIS + text).glsl)
    assert modern.max() > 10  # the counter counts (rays that miss the scene's bounds may cost nothing)
    assert np.array_equal(modern, thesis)


def test_the_counter_sees_an_extra_evaluation():
    """The instrument itself: a shadow-casting light adds the evaluations of its march."""
    plain = evaluations(sdflang.compile(SCENES["sphere"]).glsl)
    shadowed = evaluations(sdflang.compile("light point(position: (1, 1, -1), shadow: hard)\n"
                                           + SCENES["sphere"]).glsl)
    assert shadowed.sum() > plain.sum()


def test_the_default_style_shows_a_sky_and_lights_a_box_from_two_sides():
    """A box with nothing else stated: the sky's gradient behind it (bluer above than at the horizon),
    and its three visible faces (found by the normal view) in three distinct shades, none dark."""
    text = "camera(eye: (0.9, 0.75, -1.2), target: (0, 0, 0))\nbox(0.3)"
    image = render_result(sdflang.compile(text), size=(96, 64)).astype(float)
    top, horizon = image[1, 2, :3], image[40, 2, :3]
    assert top[2] > top[0] + 25 and top.sum() > horizon.sum()
    thesis = render_result(sdflang.compile(THESIS + text), size=(96, 64)).astype(float)
    assert np.all(thesis[0, 0, :3] == 0)
    normals = render_result(sdflang.compile(text, view="normal"), size=(96, 64), raw=True)
    faces = []
    for axis, sign in ((1, 1.0), (0, 1.0), (2, -1.0)):  # top, right (+x), front (-z)
        on_face = (normals[..., 3] == 1.0) & (normals[..., axis] * sign > 0.99)
        assert on_face.sum() > 30
        faces.append(image[on_face][:, :3].mean(axis=0))
    assert all(face.min() > 60 for face in faces)
    assert min(np.abs(a - b).sum() for i, a in enumerate(faces) for b in faces[i + 1:]) > 15


def test_a_scene_naming_no_light_gets_the_key_and_fill_lights_only_in_the_modern_style():
    modern = sdflang.compile("sphere(0.2)")
    assert [light.span for light in modern.scene.settings.lights] == [None, None]
    assert "the modern look's key light" in modern.glsl and "the modern look's fill light" in modern.glsl
    thesis = sdflang.compile(THESIS + "sphere(0.2)")
    assert [light.vector for light in thesis.scene.settings.lights] == [(3.0, 3.0, 1.0)]
    stated = sdflang.compile("light point(position: (1, 1, -1))\nsphere(0.2)")
    assert len(stated.scene.settings.lights) == 1


def test_look_is_stated_once_and_its_options_are_checked():
    with pytest.raises(sdflang.CompileError) as raised:
        sdflang.compile("look(style: thesis)\nlook(style: modern)\nsphere(0.2)")
    assert "look(...) is already set (at line 1)" in raised.value.diagnostics[0].message
    with pytest.raises(sdflang.CompileError) as raised:
        sdflang.compile("look(style: thesys)\nsphere(0.2)")
    assert "did you mean 'thesis'?" in raised.value.diagnostics[0].message


def test_the_look_options_are_bench_sweep_dimensions():
    from sdflang import bench
    from sdflang.source import SourceFile

    backend = bench.default_backend()
    source = SourceFile("sphere(0.2)\n", "look.sdf")
    sweep = bench.parse_sweep(["aa=1,2", "aa_mode=adaptive", "ao=off,on", "style=thesis"], backend)
    settings = bench.grid(backend.default_setting(source), sweep)
    assert len(settings) == 4
    shaders = {(s["aa"], s["ao"]): backend.build(source, s, "color", raw=False) for s in settings}
    assert "dFdx(key)" in shaders[(2, "on")] and "float occlusion(" in shaders[(2, "on")]
    assert "rayColor" not in shaders[(1, "off")] and "occlusion" not in shaders[(1, "off")]
    assert all("skyColor" not in shader for shader in shaders.values())  # style: thesis
    names = {s.label() for s in bench.default_sweep(backend, source)}
    assert any("ao=on" in name for name in names) and any("aa=2" in name for name in names)


def test_the_exponential_fog_is_written_only_where_the_look_asks_for_it():
    plain = sdflang.compile("sphere(0.2)").glsl
    assert "float fogAmount(float t)" in plain and "exp(" not in plain  # the fade to the sky at FAR only
    fogged = sdflang.compile("look(fog: 0.2)\nsphere(0.2)").glsl
    assert "return max(fade, 1.0 - exp(-(0.2) * t));" in fogged
    assert "exp(" not in sdflang.compile("look(fog: 0)\nsphere(0.2)").glsl
    assert "fogAmount" not in sdflang.compile("look(style: thesis, fog: 0.2)\nsphere(0.2)").glsl


def _warnings(text: str) -> list[str]:
    return [d.message for d in sdflang.check_source(text, "scene.sdf").diagnostics if d.severity == "warning"]


def test_look_options_that_draw_nothing_in_the_scene_s_dimension_are_warned_about():
    # They were taken silently: look(view: clean) on a 3D scene, look(aa: 4) on a 2D one.
    assert _warnings("look(view: clean, aa: 2)\nsphere(0.2)\n") == [
        "look(...)'s option view has no effect in a 3D scene (view, fill, outline and outline_color draw 2D scenes)"]
    assert _warnings("look(aa: 4, fog: 0.2, fill: (1, 0, 0))\ncircle(0.2)\n") == [
        "look(...)'s options aa and fog have no effect in a 2D scene, which is drawn as its distance field, not marched",
        "look(...)'s option fill has no effect in the field view of a 2D scene "
        "(fill, outline, outline_color and background are look(view: clean)'s)"]
    assert _warnings("look(view: clean, fill: (1, 0, 0), outline: 0.01)\ncircle(0.2)\n") == []
    assert _warnings("look(style: thesis)\ncircle(0.2)\n") == []  # the thesis's 2D figures state it
    assert _warnings("look(aa: 2, fog: 0.1, background: (0, 0, 0))\nsphere(0.2)\n") == []
