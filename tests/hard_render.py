"""Float outputs of the generated shader for the hard cases, and a float64 reference march.

The generated Shadertoy shader is rendered as it is for its colour; for the other
outputs its ``mainImage`` is instrumented (two lines replaced, asserted present) so
that the same camera, marcher, normal and shading code writes, into an RGBA32F
framebuffer, one of:

* ``color``: the shaded colour;
* ``depth``: (t, hit, 0, 1), t = -1 for a miss, as the generated marcher returns it;
* ``normal``: (n, hit), the normal that the shader computed at the hit;
* ``ray``: (rd, 1), the ray's direction; ``origin``: (ro, 1).

The float64 reference march replays the same rays (read back from GL) through the
reference evaluator with the shader's own hit rule and far plane but far more steps,
so that its hit mask is what the shader's march would give with exact arithmetic and
no step limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdflang import gl, reference

OUTPUTS = {"color": 0, "depth": 1, "normal": 2, "ray": 3, "origin": 4}

_SHADE = "color = shade(p, n, rd, eps);"
_WRITE = "fragColor = vec4(color, 1.0);"

_OUTPUT_FUNCTION = """
vec3 hardNormal = vec3(0.0);
vec4 hardOutput(vec3 color, float t, vec3 ro, vec3 rd) {
    float hit = t >= 0.0 ? 1.0 : 0.0;
#if HARD_OUTPUT == 1
    return vec4(t, hit, 0.0, 1.0);
#elif HARD_OUTPUT == 2
    return vec4(hardNormal, hit);
#elif HARD_OUTPUT == 3
    return vec4(rd, 1.0);
#elif HARD_OUTPUT == 4
    return vec4(ro, 1.0);
#else
    return vec4(color, 1.0);
#endif
}
"""


def instrument(shadertoy_glsl: str, output: str) -> str:
    """The shader with its ``mainImage`` writing ``output`` instead of the colour."""
    assert shadertoy_glsl.count(_SHADE) == 1, "the 3D mainImage's shading line changed: update tests/hard_render.py"
    assert shadertoy_glsl.count(_WRITE) == 1, "the 3D mainImage's final write changed: update tests/hard_render.py"
    text = shadertoy_glsl.replace(_SHADE, _SHADE + " hardNormal = n;")
    text = text.replace(_WRITE, "fragColor = hardOutput(color, t, ro, rd);")
    main = text.index("void mainImage(")
    return f"#define HARD_OUTPUT {OUTPUTS[output]}\n" + text[:main] + _OUTPUT_FUNCTION + "\n" + text[main:]


@dataclass(frozen=True)
class Frame:
    """Every output of one frame, (H, W, 4) float32 arrays, top row first."""

    color: np.ndarray
    depth: np.ndarray
    normal: np.ndarray
    ray: np.ndarray
    origin: np.ndarray

    @property
    def hit(self) -> np.ndarray:
        return self.depth[..., 1] > 0.5

    def points(self) -> np.ndarray:
        """The hit points ro + rd t in float64, (H, W, 3) (meaningless where there is no hit)."""
        return self.origin[..., :3].astype(np.float64) + self.ray[..., :3].astype(np.float64) * self.depth[..., :1]


def render_frame(shadertoy_glsl: str, size=(64, 48), time: float = 0.0) -> Frame:
    inputs = gl.ShadertoyInputs(time=time)
    arrays = {}
    for name in OUTPUTS:
        shader = shadertoy_glsl if name == "color" else instrument(shadertoy_glsl, name)
        arrays[name] = gl.render_shadertoy(shader, size, inputs, float_output=True)
    return Frame(**arrays)


def reference_march(scene, origins, directions, epsilon, far, time=0.0, steps=20000, factor=1.0):
    """Float64 sphere tracing of each ray with the shader's rule: a hit where |d| < epsilon * max(t, 1),
    t += factor * d, a miss beyond the far plane.

    Returns (t, hit, steps taken). A ray that starts inside a solid walks backwards (t < 0), as in
    the shader; callers count a hit at t < 0 as the shader draws it, as background.
    """
    origins = np.asarray(origins, dtype=np.float64).reshape(-1, 3)
    directions = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    directions = directions / np.linalg.norm(directions, axis=-1, keepdims=True)
    t = np.zeros(len(directions))
    taken = np.zeros(len(directions), dtype=np.int64)
    hit = np.zeros(len(directions), dtype=bool)
    active = np.ones(len(directions), dtype=bool)
    for _ in range(steps):
        index = np.nonzero(active)[0]
        if len(index) == 0:
            break
        d = reference.distance(scene, origins[index] + directions[index] * t[index, None], time)
        taken[index] += 1
        close = np.abs(d) < epsilon * np.maximum(t[index], 1.0)
        hit[index[close]] = True
        moving = index[~close]
        t[moving] += factor * d[~close]
        active[index[close]] = False
        active[moving[(t[moving] > far) | (t[moving] < -far)]] = False
    return t, hit, taken


def reference_normals(scene, points, time=0.0):
    """Unit normals of the float64 field at ``points`` by central differences (h relative to |p|)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    h = 1e-6 * np.maximum(1.0, np.linalg.norm(points, axis=-1))
    gradient = np.zeros_like(points)
    for axis in range(3):
        step = np.zeros_like(points)
        step[:, axis] = h
        gradient[:, axis] = (reference.distance(scene, points + step, time) - reference.distance(scene, points - step, time)) / (2 * h)
    return gradient / np.maximum(np.linalg.norm(gradient, axis=-1, keepdims=True), 1e-300)
