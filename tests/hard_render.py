"""Float outputs of the generated shader for the hard cases, and a float64 reference march.

Each output is drawn into an RGBA32F framebuffer from the generated Shadertoy shader:

* ``color``: the shader as it is, without debug views;
* ``steps``, ``depth``, ``normal``: the shader's own debug views in raw form
  (``#define SDF_VIEW n`` + ``#define SDF_RAW``, see :mod:`sdflang.views`): (steps, hit,
  capped, 1), (t, hit, 0, 1), (n, hit);
* ``ray``, ``origin``: (rd, 1) and (ro, 1), which no view shows: for these the plain
  shader's ``mainImage`` is instrumented (its final write replaced, asserted present), so
  the camera code is the generated one.

The float64 reference march replays the same rays (read back from GL) through the
reference evaluator with the shader's own hit rule and far plane but far more steps,
so that its hit mask is what the shader's march would give with exact arithmetic and
no step limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import sdflang
from sdflang import gl, ray_bounds, reference, views

_WRITE = "fragColor = vec4(color, 1.0);"
_RAYS = {"ray": "fragColor = vec4(rd, 1.0);", "origin": "fragColor = vec4(ro, 1.0);"}


def instrument(shadertoy_glsl: str, output: str) -> str:
    """The plain shader with its ``mainImage`` writing the ray's ``output`` instead of the colour."""
    assert shadertoy_glsl.count(_WRITE) == 1, "the 3D mainImage's final write changed: update tests/hard_render.py"
    return shadertoy_glsl.replace(_WRITE, _RAYS[output])


@dataclass(frozen=True)
class Frame:
    """Every output of one frame, (H, W, 4) float32 arrays, top row first."""

    color: np.ndarray
    steps: np.ndarray
    depth: np.ndarray
    normal: np.ndarray
    ray: np.ndarray
    origin: np.ndarray

    @property
    def hit(self) -> np.ndarray:
        return self.depth[..., 1] > 0.5

    @property
    def capped(self) -> np.ndarray:
        """Misses whose march stopped at the step limit, before the far plane."""
        return self.steps[..., 2] > 0.5

    def points(self) -> np.ndarray:
        """Where each ray stopped, ro + rd t, in float64 (H, W, 3)."""
        return self.origin[..., :3].astype(np.float64) + self.ray[..., :3].astype(np.float64) * self.depth[..., :1]


def render_frame(text: str, size=(64, 48), time: float = 0.0, filename: str = "<input>") -> Frame:
    """All outputs of the scene ``text`` (compiled to the shadertoy target) at ``time``, in the thesis's
    style (its colours are display values of the clamped Phong sum, which the checks read) unless the
    scene states a look."""
    if "look(" not in text:
        text = text + "\nlook(style: thesis)\n"
    inputs = gl.ShadertoyInputs(time=time)
    plain = sdflang.compile(text, target="shadertoy", filename=filename).glsl
    viewed = sdflang.compile(text, target="shadertoy", filename=filename, view="color").glsl
    arrays = {"color": gl.render_shadertoy(plain, size, inputs, float_output=True)}
    for name in ("steps", "depth", "normal"):
        arrays[name] = gl.render_shadertoy(views.view_defines(name, raw=True) + viewed, size, inputs, float_output=True)
    for name in _RAYS:
        arrays[name] = gl.render_shadertoy(instrument(plain, name), size, inputs, float_output=True)
    return Frame(**arrays)


def reference_march(scene, origins, directions, epsilon, far, time=0.0, steps=20000, factor=1.0, bounds=None):
    """Float64 sphere tracing of each ray with the shader's rule: a hit where |d| < epsilon * max(t, 1)
    inside the scene's bounds (``bounds``: the regions rays are clipped to, sdflang.ray_bounds; None
    where nothing bounds the scene), t += factor * d, a miss beyond the far plane.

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
        points = origins[index] + directions[index] * t[index, None]
        tolerance = epsilon * np.maximum(t[index], 1.0)
        close = (np.abs(d) < tolerance) & ray_bounds.inside(bounds, points, epsilon * (1.0 + np.abs(t[index])))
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
