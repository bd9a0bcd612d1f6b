"""Sampling a scene's field on GL for ``sdflang mesh --evaluator gl``.

The ``sdf`` target's GLSL (with the analysis's local corrections where the sound field has
them) runs one fragment per point through :class:`sdflang.gl.PointEvaluator`, in float32. The
float64 reference stays the truth: dual contouring's crossings and normals, and every test,
use it. Only the sampling moves to GL, so only the skip test must allow for float32: a cell
is skipped when |f| exceeds its radius by the field's :attr:`~sdflang.mesh_sampling.SoundField.margin`,
the larger of

* a rounding budget at the scene's scale: :data:`FLOAT32_OPERATIONS` float32 roundings, each
  at most 2^-24 of the scene's scale S (the largest coordinate of the grid plus its
  diagonal, which bounds every distance and coordinate the field's arithmetic meets), and
* :data:`CALIBRATION_FACTOR` times the largest difference from the float64 field measured at
  :data:`CALIBRATION_POINTS` points of the grid (a driver whose transcendental functions are
  less accurate than the budget assumes raises the margin instead of breaking the skip).
"""

from __future__ import annotations

import numpy as np

from . import gl
from .analysis import SceneAnalysis
from .compiler import generate_sdf
from .mesh_sampling import Grid, SoundField
from .scene import Scene

# A field's float32 evaluation: at most this many roundings of relative size 2^-24 of the
# scene's scale along its longest chain of operations (a scene of a few dozen nodes, each a
# handful of operations, with room to spare).
FLOAT32_OPERATIONS = 256
CALIBRATION_POINTS = 4096
CALIBRATION_FACTOR = 4.0


class GLField:
    """A :class:`SoundField` evaluated on GL (:attr:`field`); :meth:`release` frees the GL program."""

    def __init__(self, scene: Scene, analysis: SceneAnalysis, reference_field: SoundField, grid: Grid,
                 time: float = 0.0):
        glsl = generate_sdf(scene, analysis, "auto" if reference_field.corrected else "global")
        call = f"sceneSDF(q.{'xyz' if scene.dim == 3 else 'xy'})"
        self._evaluator = gl.PointEvaluator(glsl, call, time)
        divisor = reference_field.divisor
        extent = (np.array(grid.shape) - 1) * grid.voxel
        corners = np.stack([grid.origin, grid.origin + extent])
        self.scale = float(np.max(np.abs(corners)) + np.linalg.norm(extent))
        budget = FLOAT32_OPERATIONS * 2.0 ** -24 * self.scale / divisor
        probe = grid.origin + np.random.default_rng(0).uniform(0, 1, (CALIBRATION_POINTS, len(grid.shape))) * extent
        measured = float(np.max(np.abs(self._values(probe, divisor) - reference_field.evaluate(probe))))
        self.measured_error = measured
        margin = max(budget, CALIBRATION_FACTOR * measured)
        self.field = SoundField(lambda p: self._values(p, divisor), reference_field.how + ", on GL (float32)",
                                reference_field.skips, reference_field.corrected, divisor, margin)

    def _values(self, points: np.ndarray, divisor: float) -> np.ndarray:
        return self._evaluator.evaluate(points).astype(np.float64) / divisor

    def release(self) -> None:
        self._evaluator.release()
