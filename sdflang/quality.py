"""Quality presets (``sdflang compile --quality draft|balanced|exact``): the marcher's step limit
and hit tolerance, chosen from ``sdflang bench`` measurements (docs/accuracy.md shows what
each costs and how far each is from a strict reference render).

A preset overrides the steps and epsilon a scene states; the step factor, far plane and
background stay as the scene says.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .scene import Scene


@dataclass(frozen=True)
class Preset:
    steps: int
    epsilon: float
    doc: str


PRESETS: dict[str, Preset] = {
    "draft": Preset(64, 3e-3, "for editing: fewer steps and a hit tolerance of about half a pixel at 320x180"),
    "balanced": Preset(128, 1e-3, "the thesis's settings (128 steps, epsilon 0.001)"),
    "exact": Preset(512, 1e-4, "for final pictures: a tenth of the thesis's tolerance and four times the steps"),
}


def apply_quality(scene: Scene, name: str) -> Scene:
    """``scene`` with the preset's steps and epsilon in its marcher settings."""
    if name not in PRESETS:
        raise ValueError(f"unknown quality {name!r}; presets: {', '.join(PRESETS)}")
    preset = PRESETS[name]
    marcher = dataclasses.replace(scene.settings.marcher, steps=preset.steps, epsilon=preset.epsilon)
    return dataclasses.replace(scene, settings=dataclasses.replace(scene.settings, marcher=marcher))
