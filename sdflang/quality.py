"""Quality presets (``sdflang compile --quality draft|balanced|exact``): the marcher's step limit
and hit tolerance, chosen from ``sdflang bench`` measurements (docs/accuracy.md shows what
each costs and how far each is from a strict reference render).

Settings a scene states win: a preset fills only the steps and epsilon that the scene's
``marcher(...)`` leaves unstated, and a note at each stated one says the preset left it
alone. A scene states a setting for a reason the preset cannot know (the thesis's line
figures state epsilon 0.01 because their line has radius 0: a smaller tolerance loses it).
The step factor, far plane and background always stay as the scene says.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .diagnostics import NOTE, Diagnostic
from .scene import Scene


@dataclass(frozen=True)
class Preset:
    steps: int
    epsilon: float
    doc: str


# Chosen from the presets run of docs/accuracy.md (figure 4.5 at 1280x720 on an H100; the grid
# steps 64/128/512 x epsilon 0.003/0.001/0.0001): each preset is on that run's Pareto front.
# 64 steps left rays near the horizon at the limit (2.6% of pixels wrong at epsilon 0.003), and
# raising the limit from 128 to 512 cost 4% of the frame while it cut the wrong pixels from 1% to 0.1%.
PRESETS: dict[str, Preset] = {
    "draft": Preset(128, 3e-3, "for editing: a hit tolerance of 0.003 (about half a pixel at 320x180)"),
    "balanced": Preset(512, 1e-3, "the thesis's tolerance (0.001) with a step limit rays near a horizon rarely reach"),
    "exact": Preset(512, 1e-4, "for final pictures: a tenth of the thesis's tolerance"),
}


def apply_quality(scene: Scene, name: str) -> Scene:
    """``scene`` with the preset's steps and epsilon where its marcher does not state them.

    Each stated one is kept, with a note in the scene's diagnostics (located at its value).
    """
    if name not in PRESETS:
        raise ValueError(f"unknown quality {name!r}; presets: {', '.join(PRESETS)}")
    preset = PRESETS[name]
    marcher = scene.settings.marcher
    stated = dict(marcher.stated)
    wanted = {"steps": preset.steps, "epsilon": preset.epsilon}
    filled = {option: value for option, value in wanted.items() if option not in stated}
    notes = tuple(
        Diagnostic(NOTE, f"--quality {name} leaves {option}: {getattr(marcher, option):g} as the scene states it "
                         f"(the preset's is {value:g}; settings a scene states win over presets)", stated[option])
        for option, value in wanted.items() if option in stated)
    settings = dataclasses.replace(scene.settings, marcher=dataclasses.replace(marcher, **filled))
    return dataclasses.replace(scene, settings=settings, diagnostics=tuple(scene.diagnostics) + notes)
