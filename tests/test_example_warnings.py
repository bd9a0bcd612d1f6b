"""Examples compile without warnings, except those that exist to show one.

A newcomer's first run of a shipped example should be quiet; a warning there reads as a
fault of the example. The examples below are about inexact distances (the thesis's
twist and deform, the artefacts of chapter 6), so the analysis's warning is their point:
each must still give a warning that names what it shows.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import sdflang

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

# example -> (a word one of its warnings contains, why the example warns)
MEANT_TO_WARN = {
    "deform_2d.sdf": ("deform", "shows deform, an arbitrary warp: it overestimates distances"),
    "fig5_27_twisted_cube.sdf": ("twist", "figure 5.27's twist is inexact: the analysis says so"),
    "thesis/fig05_15_deformation.sdf": ("deform", "figure 5.15: the thesis's inexact deformation"),
    "thesis/fig05_27_twist.sdf": ("twist", "figure 5.27: the twist, an inexact deformation"),
    "thesis/fig06_02a_marcher_signed_hit.sdf": ("step factor", "figure 6.2: the thesis's full steps on the twist"),
    "thesis/fig06_02b_marcher_abs_hit.sdf": ("step factor", "figure 6.2: the thesis's full steps on the twist"),
    "thesis/fig06_03a_step_factor_1.sdf": ("step factor", "figure 6.3: step factor 1, too large for the twist"),
    "thesis/fig06_03b_step_factor_0_75.sdf": ("step factor", "figure 6.3: step factor 0.75, too large for the twist"),
    "thesis/fig06_03c_step_factor_0_5.sdf": ("step factor", "figure 6.3: step factor 0.5, too large for the twist"),
}
SCENES = sorted(path.relative_to(EXAMPLES).as_posix() for path in EXAMPLES.rglob("*.sdf"))


def warnings_of(name: str) -> list[str]:
    result = sdflang.compile((EXAMPLES / name).read_text(encoding="utf-8"), filename=str(EXAMPLES / name))
    return [d.message for d in result.diagnostics if d.severity == "warning"]


def test_every_example_meant_to_warn_exists():
    assert set(MEANT_TO_WARN) <= set(SCENES)


@pytest.mark.parametrize("name", [n for n in SCENES if n not in MEANT_TO_WARN])
def test_example_compiles_without_warnings(name):
    assert warnings_of(name) == []


@pytest.mark.parametrize("name", sorted(MEANT_TO_WARN))
def test_example_meant_to_warn_warns_about_what_it_shows(name):
    word, _reason = MEANT_TO_WARN[name]
    messages = warnings_of(name)
    assert messages, f"{name} no longer warns: take it off the list"
    assert any(word in message for message in messages), messages
