"""``--quality`` presets fill only what a scene's marcher leaves unstated; a note names what they left alone."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from sdflang.compiler import compile_source
from sdflang.quality import PRESETS
from sdflang.render import render_result
from sdflang.source import SourceFile

ROOT = Path(__file__).parent.parent
LINE = ROOT / "examples" / "thesis" / "fig05_18a_line.sdf"  # states epsilon 0.01: its line has radius 0


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_the_thesis_line_figure_keeps_its_line_under_every_preset(name):
    result = compile_source(SourceFile(LINE.read_text(), "line.sdf"), quality=name, view="steps")
    marcher = result.scene.settings.marcher
    assert (marcher.epsilon, marcher.steps) == (0.01, PRESETS[name].steps)
    hits = render_result(result, size=(160, 90), raw=True)[..., 1] > 0.5
    # The line is the X axis across the picture: a stroke through the middle rows, in every column.
    assert hits.any(axis=0).all()
    assert not hits[:30].any() and not hits[-30:].any()


def test_each_stated_setting_the_preset_leaves_alone_gets_a_note_at_its_value(tmp_path):
    scene = tmp_path / "scene.sdf"
    scene.write_text("marcher(steps: 99, far: 7, epsilon: 0.01)\nsphere(0.2)\n")
    done = subprocess.run([sys.executable, "-P", "-m", "sdflang", "compile", "scene.sdf", "--quality", "exact"],
                          capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "const int STEPS = 99;" in done.stdout and "const float EPSILON = 0.01;" in done.stdout
    notes = [line for line in done.stderr.splitlines() if ": note: " in line]
    assert notes == [
        "scene.sdf:1:16: note: --quality exact leaves steps: 99 as the scene states it "
        "(the preset's is 512; settings a scene states win over presets)",
        "scene.sdf:1:37: note: --quality exact leaves epsilon: 0.01 as the scene states it "
        "(the preset's is 0.0001; settings a scene states win over presets)",
    ]


def test_a_preset_fills_what_the_scene_does_not_state():
    result = compile_source(SourceFile("marcher(epsilon: 0.01)\nsphere(0.2)\n", "s.sdf"), quality="balanced")
    assert (result.scene.settings.marcher.steps, result.scene.settings.marcher.epsilon) == (512, 0.01)
    assert [d.severity for d in result.diagnostics] == ["note"]
    plain = compile_source(SourceFile("sphere(0.2)\n", "s.sdf"), quality="exact")
    assert (plain.scene.settings.marcher.steps, plain.scene.settings.marcher.epsilon) == (512, 1e-4)
    assert plain.diagnostics == ()
