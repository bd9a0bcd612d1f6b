"""Counting scene evaluations per pixel on real GL: sceneSDF instrumented with a counter.

The generated shader is changed in two places only: ``float sceneSDF(vec3 p) {`` gets a
counter increment, and a ``mainImage`` wrapper writes the count (into a float target)
after the real ``mainImage`` ran. Every call of sceneSDF is counted: the primary march,
the normals, the shadow marches, the material lookup and anything an effect adds.
"""

from __future__ import annotations

import re

import numpy as np

from sdflang import gl

_SIGNATURE = "float sceneSDF(vec3 p) {"


def instrumented(glsl: str) -> str:
    assert glsl.count(_SIGNATURE) == 1, "the scene function's signature changed"
    glsl = glsl.replace(_SIGNATURE, "int sdfEvaluations = 0;\n" + _SIGNATURE + "\n    sdfEvaluations++;")
    glsl = re.sub(r"\bvoid mainImage\(", "void sdfImage(", glsl)
    return glsl + ("\nvoid mainImage(out vec4 fragColor, in vec2 fragCoord) {\n"
                   "    sdfImage(fragColor, fragCoord);\n"
                   "    fragColor = vec4(float(sdfEvaluations), fragColor.rgb);\n}\n")


def evaluations(glsl: str, size=(64, 48), time: float = 0.0) -> np.ndarray:
    """(H, W) scene evaluations of each pixel of the shader ``glsl``."""
    raw = gl.render_shadertoy(instrumented(glsl), size, gl.ShadertoyInputs(time=time), float_output=True)
    return raw[..., 0].astype(np.int64)
