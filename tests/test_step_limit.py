"""The step limit of a march over corrected parts (sdflang.march_plan.step_limit).

A part corrected by 1/L steps L times shorter near its surface than its raw field would; rays
that graze the twisted cube's faces just outside the hit tolerance crawl along them, and with
the 128 steps that a raw march needs 0.048 % of its rays stopped at the limit (62 pixels at
480x270, 12 of them holes against a strict render). The truth here is a strict render (step
factor 0.25 < 1/L, epsilon 1e-5, 4096 steps), on real GL.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import sdflang
from sdflang import gl, views
from sdflang.corrections import ScaledCorrection
from sdflang.expr import Const
from sdflang.march_plan import STEP_LIMIT_MAX_SCALE, step_limit

ROOT = Path(__file__).parent.parent
TWIST = (ROOT / "examples" / "fig5_27_twisted_cube.sdf").read_text(encoding="utf-8")
STRICT = "marcher(step_factor: 0.25, steps: 4096, epsilon: 0.00001)\n"


def _render(text: str, view: str, size=(480, 270)) -> np.ndarray:
    glsl = sdflang.compile(text, filename="scene.sdf", view="color").glsl
    return gl.render_shadertoy(views.view_defines(view, raw=True) + glsl, size, gl.ShadertoyInputs(), float_output=True)


def test_the_twisted_cube_leaves_no_ray_at_the_step_limit_and_no_hole():
    steps = _render(TWIST, "steps")
    assert int((steps[..., 2] > 0.5).sum()) == 0  # no ray stopped by the limit
    hit = _render(TWIST, "depth")[..., 1] > 0.5
    strict = _render(STRICT + TWIST, "depth")[..., 1] > 0.5
    assert int((strict & ~hit).sum()) == 0  # no ray that the strict march sees hit misses
    assert (hit != strict).mean() <= 0.0015
    assert steps[..., 0].mean() <= 9.0


def test_the_limit_grows_by_the_largest_correction():
    def corrections(*factors):
        return {i: ScaledCorrection(Const(f), f) for i, f in enumerate(factors)}

    assert step_limit(128, {}) == 128
    assert step_limit(128, corrections(0.5)) == 256
    assert step_limit(128, corrections(0.9, 1 / 3.73)) == 512  # ceil(3.73) = 4
    assert step_limit(100, corrections(1e-3)) == 100 * STEP_LIMIT_MAX_SCALE


def test_the_shader_states_both_limits():
    glsl = sdflang.compile(TWIST).glsl
    assert "const int STEPS = 512;" in glsl and "128 full steps, 4x" in glsl
    exact = sdflang.compile("sphere(0.3)").glsl
    assert "const int STEPS = 128;" in exact
