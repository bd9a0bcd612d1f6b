"""look(aa: N): against an 8 x 8-supersampled render of the same scene, edges get much closer."""

from __future__ import annotations

import re

import numpy as np
import pytest

import sdflang
from sdflang import gl
from sdflang.render import render_result

from look_counts import evaluations

W, H = 64, 48
SCENE = ("camera(eye: (0.9, 0.8, -1.3), target: (0, 0, 0))\n"
         "union(rotXZ(box(0.22), 0.4), translate(sphere(0.16), (0.32, 0.1, -0.2)) @ id 1, plane((0, 1, 0), -0.22) @ id 2)\n")


def _color(look: str) -> np.ndarray:
    return render_result(sdflang.compile(look + SCENE), size=(W, H))[..., :3].astype(float) / 255.0


def _edge_pixels() -> np.ndarray:
    """Pixels whose area holds an edge, found at 8x the resolution with one ray per fine pixel (no
    anti-aliasing): the pixel's 8 x 8 block mixes hits and misses, material ids, or normals more
    than 0.1 apart (a crease)."""
    fine = {view: render_result(sdflang.compile(SCENE, view=view), size=(8 * W, 8 * H), raw=True)
            for view in ("normal", "id")}
    blocks = lambda values: values.reshape(H, 8, W, 8, -1)
    normal, ident = blocks(fine["normal"]), blocks(fine["id"][..., :2])
    spread = lambda values: (values.max(axis=(1, 3)) - values.min(axis=(1, 3))).max(axis=-1)
    return (spread(ident) > 0.5) | (spread(normal[..., :3]) > 0.1)


def _hidden_from_the_block(edges: np.ndarray) -> np.ndarray:
    """The edge pixels whose centre ray agrees, in material id and normal, with both neighbours of
    its 2 x 2 block (the pixel x ^ 1 in its row, y ^ 1 in its column): the derivatives a GPU takes
    across the block see no jump there, the edge lies between this block and the next."""
    centre = {view: render_result(sdflang.compile(SCENE, view=view), size=(W, H), raw=True) for view in ("normal", "id")}
    normal, ident = centre["normal"][..., :3], centre["id"][..., :2]
    seen = np.zeros((H, W), dtype=bool)
    for axis in (0, 1):
        partner = np.arange(normal.shape[axis]) ^ 1
        seen |= np.abs(normal - np.take(normal, partner, axis=axis)).max(axis=-1) > 0.1
        seen |= np.abs(ident - np.take(ident, partner, axis=axis)).max(axis=-1) > 0.5
    return edges & ~seen


def _edge_flags(glsl: str, size) -> np.ndarray:
    """(H, W) 1 where the adaptive shader took a pixel's extra rays (its block's edge bits), else 0."""
    end = "    fragColor = vec4(linearToSrgb(color), 1.0);\n}"
    assert glsl.count(end) == 1 and "int edges = " in glsl
    flags = glsl.replace(end, "    fragColor = vec4(float((edges >> own) & 1));\n}")
    return gl.render_shadertoy(flags, size, gl.ShadertoyInputs(), float_output=True)[..., 0].astype(np.int64)


@pytest.fixture(scope="module")
def renders():
    return {look: _color(look) for look in ("", "look(aa: 2)\n", "look(aa: 2, aa_mode: adaptive)\n", "look(aa: 8)\n")}


def test_aa_2_cuts_the_edge_error_against_8x8_supersampling_at_least_threefold(renders):
    reference = renders["look(aa: 8)\n"]
    edges = _edge_pixels()
    assert edges.sum() > 150
    errors = {look: np.abs(image - reference)[edges].mean() for look, image in renders.items()}
    ratio = errors[""] / errors["look(aa: 2)\n"]
    adaptive = errors[""] / errors["look(aa: 2, aa_mode: adaptive)\n"]
    print(f"edge error aa 1 {errors['']:.4f}, aa 2 {errors['look(aa: 2)' + chr(10)]:.4f} ({ratio:.2f}x), "
          f"adaptive aa 2 ({adaptive:.2f}x)")
    assert ratio >= 3.0, errors
    assert adaptive >= 3.0, errors
    # Away from edges anti-aliasing changes little.
    interior = ~edges
    assert np.abs(renders["look(aa: 2)\n"] - reference)[interior].mean() < 0.01


def test_adaptive_aa_finds_the_edges_between_2x2_blocks(renders):
    """Edge pixels that no derivative across the GPU's 2 x 2 block sees get the error reduction of
    uniform aa 2 (the unshaded ray through the pixel's outer corner finds them), and so do the others."""
    reference = renders["look(aa: 8)\n"]
    edges = _edge_pixels()
    hidden = _hidden_from_the_block(edges)
    assert hidden.sum() > 20
    for name, pixels in (("between blocks", hidden), ("within a block", edges & ~hidden)):
        error = {look: np.abs(image - reference)[pixels].mean() for look, image in renders.items()}
        uniform = error[""] / error["look(aa: 2)\n"]
        adaptive = error[""] / error["look(aa: 2, aa_mode: adaptive)\n"]
        print(f"{name} ({pixels.sum()} pixels): uniform aa 2 cuts the error {uniform:.2f}x, adaptive {adaptive:.2f}x")
        assert adaptive >= 0.95 * uniform, (name, error)


def test_uniform_aa_costs_n_squared_rays_and_adaptive_fewer():
    """Counted scene evaluations at 160 x 120: uniform 2 x 2 is four rays a pixel; adaptive pays for the
    centre ray and the corner's unshaded ray everywhere and four more on the edge pixels only (on this
    scene, with no shadow or occlusion to shade, the corner's ray costs about as much as the centre's)."""
    size = (160, 120)
    one = evaluations(sdflang.compile(SCENE).glsl, size=size).sum()
    uniform = evaluations(sdflang.compile("look(aa: 2)\n" + SCENE).glsl, size=size).sum()
    adaptive = evaluations(sdflang.compile("look(aa: 2, aa_mode: adaptive)\n" + SCENE).glsl, size=size).sum()
    assert 3.8 * one < uniform < 4.2 * one
    assert 1.5 * one < adaptive < 0.7 * uniform


def test_no_sampling_loop_unless_asked():
    plain = sdflang.compile(SCENE).glsl
    for absent in ("rayColor", "dFdx", "cell"):
        assert absent not in plain
    uniform = sdflang.compile("look(aa: 3)\n" + SCENE).glsl
    assert "vec3 rayColor(vec2 fragCoord)" in uniform and "i < 9;" in uniform and "dFdx" not in uniform
    adaptive = sdflang.compile("look(aa: 2, aa_mode: adaptive)\n" + SCENE).glsl
    assert "vec3 rayColor(vec2 fragCoord, out vec4 key, out float id, out vec3 point)" in adaptive and "dFdx(key)" in adaptive
    assert "vec4 rayKey(vec2 fragCoord)" in adaptive and "rayKey" not in uniform
    # A debug view shows one ray per pixel.
    assert "rayColor" not in sdflang.compile("look(aa: 2)\n" + SCENE, view="steps").glsl


def test_adaptive_extra_rays_take_the_centres_occlusion():
    """With look(ao: on), an edge pixel's extra rays reuse its centre ray's occlusion. The four pixels of
    a 2 x 2 block share the tracing of their edge pixels' rays, so the evaluations are counted per block:
    in every block whose four centre rays hit, occlusion costs exactly what it costs with one ray a
    pixel, also in the blocks that traced extra rays."""
    size = (96, 72)
    count = lambda look: evaluations(sdflang.compile(look + "\n" + SCENE).glsl, size=size)
    blocks = lambda values: values.reshape(size[1] // 2, 2, size[0] // 2, 2).sum(axis=(1, 3))
    one = count("look(ao: on)") - count("look(ao: off)")
    glsl = sdflang.compile("look(aa: 2, aa_mode: adaptive, ao: on)\n" + SCENE).glsl
    adaptive = evaluations(glsl, size=size) - count("look(aa: 2, aa_mode: adaptive, ao: off)")
    all_hit = blocks(one > 0) == 4
    assert all_hit.mean() > 0.4
    assert (all_hit & (blocks(_edge_flags(glsl, size)) > 0)).sum() > 20  # blocks that traced extra rays
    assert np.array_equal(blocks(adaptive)[all_hit], blocks(one)[all_hit])
    assert "sdfPixelOcclusion" not in sdflang.compile("look(aa: 2, ao: on)\n" + SCENE).glsl


def test_the_block_traces_its_edge_pixels_rays_together():
    """Each pixel of a 2 x 2 block that holds an edge pixel traces one of that pixel's four rays (here,
    where dFdx is fine), also the block's pixels that are no edge; a block without one traces none."""
    size = (96, 72)
    glsl = sdflang.compile("look(aa: 2, aa_mode: adaptive)\n" + SCENE).glsl
    rounds = "for (int rest = edges + min(iFrame, 0); rest != 0;"
    assert glsl.count(rounds) == 1
    extra = evaluations(glsl, size=size) - evaluations(glsl.replace(rounds, "for (int rest = 0; rest != 0;"), size=size)
    flags = _edge_flags(glsl, size)
    in_edge_block = np.repeat(np.repeat(flags.reshape(size[1] // 2, 2, size[0] // 2, 2).max(axis=(1, 3)), 2, 0), 2, 1) > 0
    assert (in_edge_block & (flags == 0)).sum() > 50
    assert (extra[in_edge_block] > 0).all()
    assert (extra[~in_edge_block] == 0).all()


def test_where_derivatives_are_coarse_each_edge_pixel_draws_the_same_picture_alone():
    """The path an implementation with coarse derivatives takes (each edge pixel traces its own rays;
    forced here, where dFdx is fine) draws the picture of the shared rounds."""
    glsl = sdflang.compile("look(aa: 2, aa_mode: adaptive, ao: on)\n" + SCENE).glsl
    alone, count = re.subn(r"bool fine = [^;]*;", "bool fine = false;", glsl)
    assert count == 1
    shared, own = (gl.render_shadertoy(g, (96, 72), gl.ShadertoyInputs())[..., :3].astype(int) for g in (glsl, alone))
    assert (_edge_flags(glsl, (96, 72)) > 0).sum() > 100
    assert np.abs(shared - own).max() <= 1


def test_adaptive_corner_ray_takes_no_normal():
    """The corner ray finds a crease by its hit point's distance from the centre's tangent plane: it pays
    a march and no normal (4 scene evaluations fewer a pixel than comparing the corner's normal)."""
    adaptive = sdflang.compile("look(aa: 2, aa_mode: adaptive)\n" + SCENE).glsl
    corner = adaptive[adaptive.index("vec4 rayKey(vec2 fragCoord)"):]
    corner = corner[:corner.index("\n}\n")]
    assert "march(ro, rd)" in corner and "sceneNormal" not in corner and "sceneSDF" not in corner
    assert "dot(key.xyz, apart)" in adaptive
