"""The surface normal: the gradient of the field by the scheme ``marcher(normals: ...)`` names."""

from __future__ import annotations

from dataclasses import dataclass

from .base import Effect, Frame


@dataclass(frozen=True)
class Normals(Effect):
    def used(self, frame: Frame) -> bool:
        return True

    def context(self, frame: Frame) -> dict:
        return dict(scheme=frame.scene.settings.marcher.normals)

EFFECT = Normals("normals", "the surface normal by tetrahedron, central or forward differences", "normals.glsl.j2",
                 when="always")
