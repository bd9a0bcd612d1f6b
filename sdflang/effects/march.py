"""The sphere-tracing march (thesis 3 and 6); ``marcher(hit: ...)`` selects its hit test."""

from __future__ import annotations

from dataclasses import dataclass

from .base import Effect, Frame


@dataclass(frozen=True)
class March(Effect):
    def used(self, frame: Frame) -> bool:
        return True

    def context(self, frame: Frame) -> dict:
        return dict(step=frame.step, views="views" in frame.used,
                    signed_hit=frame.scene.settings.marcher.hit == "signed")

    def span(self, frame: Frame):
        return frame.scene.settings.marcher.span or frame.default_span


EFFECT = March("march", "the sphere-tracing loop and its hit test (absolute |d| < eps or signed d < eps)",
               "marcher.glsl.j2", when="always")
