"""The debug views (``--view``): what each pixel shows, selected by ``#define SDF_VIEW n``."""

from __future__ import annotations

from dataclasses import dataclass

from ..scene import ShapeNode, walk
from ..views import VIEW_IDS, heat_glsl
from .base import Effect, Frame


@dataclass(frozen=True)
class DebugViews(Effect):
    def used(self, frame: Frame) -> bool:
        return frame.view is not None

    def context(self, frame: Frame) -> dict:
        primitives = sum(1 for node in walk(frame.scene.root) if isinstance(node, ShapeNode) and node.entry.is_primitive)
        return dict(view=VIEW_IDS[frame.view], heat=heat_glsl(), primitives=primitives)

EFFECT = DebugViews("views", "the debug views of `--view` (steps, depth, normal, id, Lipschitz, cost)", "views.glsl.j2",
                    when="with `--view` (compile, render)")
