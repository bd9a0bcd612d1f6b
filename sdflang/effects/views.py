"""The debug views (``--view``): what each pixel shows, selected by ``#define SDF_VIEW n``."""

from __future__ import annotations

from dataclasses import dataclass

from ..views import VIEW_IDS, heat_glsl
from .base import Effect, Frame


@dataclass(frozen=True)
class DebugViews(Effect):
    def used(self, frame: Frame) -> bool:
        return frame.view is not None

    def context(self, frame: Frame) -> dict:
        return dict(view=VIEW_IDS[frame.view], heat=heat_glsl())

EFFECT = DebugViews("views", "the debug views of `--view` (steps, depth, normal, id, Lipschitz)", "views.glsl.j2",
                    when="with `--view` (compile, render)")
