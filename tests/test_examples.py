"""Every example compiles; the sdf target agrees with the float64 reference on real GL."""

from pathlib import Path

import numpy as np
import pytest

import sdflang
from sdflang import gl, reference

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").rglob("*.sdf"))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_compiles_to_sdf_matching_reference(path):
    result = sdflang.compile(path.read_text(), target="sdf", filename=str(path))
    scene = result.scene
    points = np.random.default_rng(1).uniform(-0.7, 0.7, (4096, scene.dim))
    swizzle = "xy" if scene.dim == 2 else "xyz"
    on_gl = gl.evaluate_points(result.glsl, f"sceneSDF(q.{swizzle})", points, time=0.5)
    # sceneSDF carries the analysis's local Lipschitz corrections; the reference applies the same.
    expected = reference.distance(scene, points, time=0.5, corrections=result.analysis.corrections())
    assert np.max(np.abs(on_gl - expected)) < 1e-5
