"""The shadertoy target writes only what the scene uses; each absence is asserted here."""

import re

import pytest

import sdflang

DESIGN_CARD = "union(rotXZ(box(0.3), pi/4), sphere(0.2) @ id 1)"


def glsl(text: str) -> str:
    return sdflang.compile(text, target="shadertoy").glsl


def test_shadertoy_is_the_default_target_and_sdf_stays():
    assert sdflang.compile("sphere(0.2)").glsl == glsl("sphere(0.2)")
    sdf = sdflang.compile("sphere(0.2)", target="sdf").glsl
    assert "mainImage" not in sdf and "float sceneSDF(vec3 p)" in sdf


def test_entry_point_and_no_declarations_shadertoy_makes():
    code = glsl(DESIGN_CARD)
    assert "void mainImage(out vec4 fragColor, in vec2 fragCoord)" in code
    assert "#version" not in code
    assert not re.search(r"\bvoid\s+main\s*\(", code)
    assert not re.search(r"^\s*uniform\b", code, re.M)
    assert "fragColor = vec4(linearToSrgb(color), 1.0);" in code
    assert "fragColor = vec4(color, 1.0);" in glsl("look(style: thesis)\n" + DESIGN_CARD)


@pytest.mark.parametrize("look, lines", [("", 215), ("look(style: thesis)\n", 170)])  # the march with its clipping to the
# scene's bounds (about 40 lines) included
def test_bare_design_card_is_short_and_plain(look, lines):
    code = glsl(look + DESIGN_CARD)
    for absent in ("shadow", "specular", "iChannel", "texture", "iTime", "iMouse", "STEP_FACTOR", "Surface s",
                   "rayColor", "dFdx", "occlusion"):
        assert absent not in code, absent
    assert len(code.splitlines()) < lines


def test_the_thesis_style_has_none_of_the_modern_look():
    code = glsl("look(style: thesis)\n" + DESIGN_CARD)
    for absent in ("srgbToLinear", "linearToSrgb", "toneMap", "skyColor", "skyLight", "fogAmount"):
        assert absent not in code, absent
    assert "skyColor(rd)" in glsl(DESIGN_CARD)


def test_no_shadow_march_without_shadow_casting_lights():
    assert "shadowHard" not in glsl("light point(position: (1, 2, 3))\nsphere(0.2)")
    hard = glsl("light point(position: (1, 2, 3), shadow: hard)\nsphere(0.2)")
    assert "float shadowHard(" in hard and "shadowSoft" not in hard
    soft = glsl("light directional(direction: (1, 1, 0), shadow: soft, softness: 4)\nsphere(0.2)")
    assert "float shadowSoft(" in soft and "shadowHard" not in soft
    assert "max(h * h - y * y, 0.0)" in soft  # the guarded square root


@pytest.mark.parametrize("kind", ["hard", "soft"])
def test_one_shadow_call_site_for_several_lights(kind):
    """Each call site of a shadow function is a copy of the scene for the driver: the lights that
    cast a shadow of one kind march in one loop, and each light's block reads its factor."""
    lights = ("light point(position: (1, 2, 3), shadow: {0})\nlight directional(direction: (-1, 1, 0), shadow: {0})\n"
              "light point(position: (0, 3, -2), shadow: {0})\n").format(kind)
    code = glsl(lights + "union(sphere(0.2), plane((0, 1, 0), 0.2))")
    function = "shadowHard" if kind == "hard" else "shadowSoft"
    assert code.count(f"{function}(origin") == 1 and code.count("sceneSDF(") == 4  # march, normal, shadows
    assert all(f"float lit = {kind}Shadows[{index}];" in code for index in range(3))


def test_no_specular_code_without_a_specular_material():
    assert "reflect" not in glsl("sphere(0.2)")
    assert "reflect(-l, n)" in glsl("material a = material(specular: 0.5)\nsphere(0.2) @ a")


def test_no_material_lookup_for_a_single_material():
    for text in ("sphere(0.2)", "union(sphere(0.2) @ id 3, box(0.1) @ id 3)",
                 "material a = material(color: (1, 0, 0))\nunion(sphere(0.2) @ a, box(0.1) @ a)"):
        code = glsl(text)
        assert "sceneMaterial" not in code and "sceneSurface" not in code, text
    code = glsl(DESIGN_CARD)
    assert code.count("sceneMaterial(p)") == 1  # once, at the hit, not in the march


def test_material_ids_with_the_same_look_need_no_lookup():
    code = glsl("material 1 = material(color: (1, 1, 1))\nunion(sphere(0.2), box(0.1) @ id 1)")
    assert "sceneMaterial" not in code


def test_no_texture_code_without_textures():
    code = glsl("material a = material(color: (1, 0, 0), specular: 1)\nsphere(0.2) @ a")
    assert "iChannel" not in code and "textureLod" not in code
    textured = glsl("material a = material(texture: iChannel2)\nsphere(0.2) @ a")
    assert "iChannel2" in textured and "iChannel0" not in textured


def test_no_itime_without_time():
    assert "iTime" not in glsl("rotXZ(box(0.2), 1)")
    assert "iTime" in glsl("rotXZ(box(0.2), time)")


def test_no_imouse_without_an_orbit_camera():
    assert "iMouse" not in glsl("camera(eye: (1, 1, -2))\nsphere(0.2)")
    assert "iMouse" in glsl("camera(eye: (1, 1, -2), orbit: mouse)\nsphere(0.2)")


def test_only_used_helpers():
    code = glsl("sphere(0.2)")
    assert "sdSphere" in code
    for absent in ("sdBox", "opUnion", "pRotXZ", "sdTorus"):
        assert absent not in code


def test_constants_are_folded():
    code = glsl("let r = 0.1 * 2\nlight point(position: (1 + 2, 3, 2 - 1))\nrotXZ(sphere(r), pi / 4)")
    assert "sdSphere(pRotXZ(p, 0.7853982), 0.2)" in code
    assert "vec3(3.0, 3.0, 1.0)" in code
    assert "pi" not in re.sub(r"//.*", "", code)


def test_loops_carry_a_bound_that_cannot_unroll():
    code = glsl("light point(position: (1, 2, 3), shadow: hard)\nlight point(position: (1, 2, 3), shadow: soft)\nsphere(0.2)")
    loops = re.findall(r"for \(int i = [^;]*; i < [^;]*;", code)
    assert len(loops) == 4  # march, normal, two shadows
    assert all("min(iFrame, 0)" in loop for loop in loops)


def test_2d_scene_gets_the_field_view_only():
    code = glsl("circle(0.3)")
    assert "float sceneSDF(vec2 p)" in code and "fract(abs(d) * 10.0)" in code
    for absent in ("march", "sceneNormal", "shade", "iFrame", "STEPS"):
        assert absent not in code


def test_float_literals_have_a_point_or_exponent():
    code = glsl("material a = material(color: (1, 0, 0), specular: 1, exponent: 16)\n"
                "light point(position: (1, 2, 3), attenuation: (1, 0, 1), shadow: soft, softness: 16)\n"
                "marcher(steps: 64, far: 10, step_factor: 0.5)\nsphere(0.2) @ a")
    stripped = re.sub(r"//.*", "", code)
    integers = re.findall(r"(?<![\w.-])(\d+)(?![\w.])", stripped)
    # Integer literals appear only where GLSL wants ints: STEPS, the loop counters, the bit tricks.
    assert set(integers) <= {"0", "1", "3", "4", "64"}, set(integers)
    assert "const int STEPS = 64;" in code and "const float STEP_FACTOR = 0.5;" in code


BLEND = ("material t = material(texture: iChannel0, blend: (iChannel1, iChannel2, 8){})\nsphere(0.2) @ t")


def test_blend_mask_scale_and_gain_code_only_when_they_differ_from_1():
    plain = glsl(BLEND.format(""))
    assert "textureLod(iChannel2, uv, 0.0).r, 0.0, 1.0)" in plain
    assert glsl(BLEND.format(", mask_scale: 1, mask_gain: 1")) == plain
    scaled = glsl(BLEND.format(", mask_scale: 0.25"))
    assert "textureLod(iChannel2, uv * 0.25, 0.0).r, 0.0, 1.0)" in scaled
    gained = glsl(BLEND.format(", mask_gain: 2"))
    assert "textureLod(iChannel2, uv, 0.0).r * 2.0, 0.0, 1.0)" in gained
    # the textures themselves are read at the unscaled uv
    for code in (scaled, gained):
        assert "textureLod(iChannel0, uv, 0.0)" in code and "textureLod(iChannel1, uv, 0.0)" in code


SHINY = "material a = material(specular: 1)\n{}\nsphere(0.2) @ a"


def test_no_specular_code_for_a_light_with_specular_off():
    both = glsl(SHINY.format("light point(position: (1, 2, -3))\nlight directional(direction: (-1, 0, 0))"))
    assert both.count("reflect(-l, n)") == 2
    one = glsl(SHINY.format("light point(position: (1, 2, -3))\nlight directional(direction: (-1, 0, 0), specular: off)"))
    assert one.count("reflect(-l, n)") == 1
    directional = one[one.index("// light 2"):]
    assert "specular" not in directional.split("}")[0].replace("no specular term", "")
    assert glsl(SHINY.format("light point(position: (1, 2, -3), specular: on)")) == glsl(
        SHINY.format("light point(position: (1, 2, -3))"))
    none = glsl(SHINY.format("light point(position: (1, 2, -3), specular: off)"))
    assert "reflect" not in none and "vec3 v = -rd;" not in none


def test_the_scene_is_written_once_with_its_material_ids():
    """With materials the distance and the id come from one pass (sceneMap): sceneSDF and
    sceneMaterial read its components instead of repeating the scene."""
    glsl = sdflang.compile("union(rotXZ(box(0.3), pi/4), sphere(0.2) @ id 1)").glsl
    assert glsl.count("sdBox(pRotXZ(") == 1 and glsl.count("sdSphere(p, 0.2)") == 1
    assert "return sceneMap(p).x;" in glsl and "return sceneMap(p).y;" in glsl


