"""Shaders of every kind of settings pass glslangValidator inside Shadertoy's header and render on GL."""

import numpy as np
import pytest

import sdflang
from sdflang import validate
from sdflang.render import render_result

SCENES = {
    "defaults": "sphere(0.2)",
    "everything": (
        "material a = material(color: (1, 0.5, 0), specular: 0.8, shininess: 4, texture: iChannel0, "
        "projection: triplanar, scale: 3, blend: (iChannel1, iChannel2, 8))\n"
        "material b = material(color: (0, 0, 1), ambient: 0.1, diffuse: 0.7, specular: 0.2, exponent: 32)\n"
        "material 7 = material(texture: iChannel3, projection: spherical)\n"
        "light point(position: (1, 2, -3), color: (1, 0.9, 0.8), intensity: 1.2, attenuation: (1, 0.1, 0.05), shadow: soft, softness: 16)\n"
        "light directional(direction: (-1, 1, -1), shadow: hard)\n"
        "light point(position: (-2, 1, -1))\n"
        "camera(eye: (1, 1, -2), target: (0, 0.1, 0), fov: 50, orbit: mouse)\n"
        "marcher(steps: 200, epsilon: 0.0005, far: 30, step_factor: 0.75, background: (0.1, 0.2, 0.3))\n"
        "union(sphere(0.2) @ a, translate(box(0.1), (0.4, 0, 0)) @ b, translate(sphere(0.1), (-0.4, 0, 0)) @ id 7, "
        "plane((0, 1, 0), -0.3) @ id 3)"
    ),
    "looking_straight_down": "camera(eye: (0, 2, 0), target: (0, 0, 0))\nbox(0.2)",
    "planar_textures": (
        "material xz = material(texture: iChannel0, projection: planar_xz)\n"
        "material yz = material(texture: iChannel1, projection: planar_yz)\n"
        "union(sphere(0.2) @ xz, translate(sphere(0.1), (0.3, 0, 0)) @ yz)"
    ),
    "mask_scale_gain_and_light_specular": (
        "material t = material(specular: 1, texture: iChannel0, projection: triplanar, "
        "blend: (iChannel1, iChannel2, 4), mask_scale: 0.25, mask_gain: 2)\n"
        "material g = material(specular: 0.5, texture: iChannel1, blend: (iChannel0, iChannel3, 2), mask_gain: 3)\n"
        "material s = material(texture: iChannel2, blend: (iChannel0, iChannel1, 8), mask_scale: 4)\n"
        "light point(position: (1, 2, -3), specular: off, attenuation: (1, 0.1, 0), shadow: hard)\n"
        "light directional(direction: (-1, 1, -1), specular: on)\n"
        "light directional(direction: (1, 0, -1), specular: off, shadow: soft)\n"
        "union(sphere(0.2) @ t, translate(box(0.1), (0.4, 0, 0)) @ g, translate(sphere(0.1), (-0.4, 0, 0)) @ s)"
    ),
    "every_light_specular_off": (
        "material a = material(specular: 1)\n"
        "light point(position: (1, 2, -3), specular: off)\n"
        "light directional(direction: (-1, 1, -1), specular: off)\n"
        "sphere(0.2) @ a"
    ),
    "animated_2d": "rotate(rect((0.3, 0.1)), time)",
    "animated_3d_soft": "light directional(direction: (1, 1, -1), shadow: soft)\nrotXZ(box(0.2), time)",
    # the forms of a large union (materials by id, a soft shadow): past the sizes the forms take over at
    **{f"form_{form}": (f"marcher(form: {form})\nlight point(position: (1, 2, -3), shadow: soft)\nunion("
                        + ", ".join(f"translate(sphere(0.05), ({i % 8 / 4 - 1:.2f}, {i // 8 / 4 - 0.5:.2f}, 0))"
                                    f" @ id {i % 3}" for i in range(32)) + ")")
       for form in ("tree", "loop", "grid")},
}


@pytest.mark.skipif(not validate.glslang_available(), reason="glslangValidator is not installed")
@pytest.mark.parametrize("name", sorted(SCENES))
def test_shader_passes_glslang(name):
    result = sdflang.compile(SCENES[name], filename=f"{name}.sdf")
    validation = validate.validate_result(result)
    assert validation.ok, validation.log


@pytest.mark.parametrize("name", sorted(SCENES))
def test_shader_renders_without_nan_or_error(name):
    pixels = render_result(sdflang.compile(SCENES[name]), size=(64, 48), time=0.3, mouse=(10.0, 20.0, 10.0, 20.0))
    assert pixels[..., 3].min() == 255
    assert pixels[..., :3].max() > 0
