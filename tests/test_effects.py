"""Effects (sdflang/effects/) and their options: adding one is one module, one template and one declaration."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pytest

import sdflang
from sdflang import bench, docs, effects, validate
from sdflang.source import SourceFile
from sdflang.effects import Effect, Frame
from sdflang.expr import glsl_float
from sdflang.options import CONSTRUCTORS, NUMBER, Option, value_of
from sdflang.render import render_result
from sdflang.template_loader import environment

GLOW_TEMPLATE = """
// Glow: the shaded colour lifted by {{ amount }} towards white with the hit's distance t.
vec3 glow(vec3 color, float t) {
    return mix(color, vec3(1.0), {{ amount }} * clamp(t, 0.0, 1.0));
}
"""


@dataclass(frozen=True)
class Glow(Effect):
    """The throwaway effect: written when marcher(glow: ...) is above 0."""

    def used(self, frame: Frame) -> bool:
        return value_of(frame.scene.settings.marcher, "glow") > 0

    def context(self, frame: Frame) -> dict:
        return {"amount": glsl_float(value_of(frame.scene.settings.marcher, "glow"))}

    def span(self, frame: Frame):
        return frame.scene.settings.marcher.span

    def after_shade(self, frame: Frame) -> list[str]:
        return ["color = glow(color, t);"]


@pytest.fixture
def glow(tmp_path, monkeypatch):
    """The effect's module (the class above), its template (in its own folder) and its option's declaration."""
    (tmp_path / "glow.glsl.j2").write_text(GLOW_TEMPLATE)
    effect = Glow("glow", "lifts far surfaces towards white", "glow.glsl.j2", folder=tmp_path,
                  when="marcher(glow: ...) above 0")
    option = Option("glow", NUMBER, "how much the surfaces glow with distance", 0.0, minimum=0, maximum=1,
                    sweep=(0.0, 0.5), strict=0.0, effects=("glow",))
    marcher = CONSTRUCTORS["marcher"]
    monkeypatch.setitem(CONSTRUCTORS, "marcher", replace(marcher, options=(*marcher.options, option)))
    monkeypatch.setattr(effects, "EFFECTS", [*effects.EFFECTS, effect])
    yield effect
    environment.cache_clear()


def test_a_new_option_is_checked(glow):
    with pytest.raises(sdflang.CompileError) as raised:
        sdflang.compile("marcher(glow: 2)\nsphere(0.2)\n")
    [error] = raised.value.diagnostics
    assert error.message == "option 'glow' of marcher() must be <= 1, got 2"
    assert (error.span.line, error.span.column) == (1, 15)
    with pytest.raises(sdflang.CompileError) as raised:
        sdflang.compile("marcher(glwo: 0.5)\nsphere(0.2)\n")
    assert "did you mean 'glow'?" in raised.value.diagnostics[0].message


def test_a_new_effect_is_emitted_only_where_its_option_turns_it_on(glow):
    plain = sdflang.compile("marcher(steps: 128)\nsphere(0.2)\n").glsl
    assert "glow" not in plain
    assert sdflang.compile("marcher(glow: 0)\nsphere(0.2)\n").glsl == plain
    result = sdflang.compile("marcher(glow: 0.5)\nsphere(0.2)\n", filename="glow.sdf")
    assert "return mix(color, vec3(1.0), 0.5 * clamp(t, 0.0, 1.0));" in result.glsl
    assert "        color = glow(color, t);\n" in result.glsl
    line = result.glsl.splitlines().index("vec3 glow(vec3 color, float t) {") + 1
    assert result.source_map.locate(line).line == 1  # the marcher(...) statement asked for it
    if validate.glslang_available():
        validation = validate.validate_result(result)
        assert validation.ok, validation.log


def test_a_new_effect_changes_the_picture(glow):
    """On real GL: the sphere's pixels are lifted towards white; the background is not."""
    thesis = "look(style: thesis)\n"  # display values: the glow's white is white (no tone mapping after it)
    plain = render_result(sdflang.compile(thesis + "sphere(0.3)\n"), size=(48, 48)).astype(float)
    glowing = render_result(sdflang.compile(thesis + "marcher(glow: 1)\nsphere(0.3)\n"), size=(48, 48)).astype(float)
    hit = plain[24, 24, :3]
    assert np.all(glowing[24, 24, :3] >= hit) and glowing[24, 24, :3].sum() > hit.sum() + 30
    assert np.array_equal(glowing[0, 0], plain[0, 0])


def test_a_new_effect_and_option_are_documented(glow):
    markdown = docs.catalogue_markdown()
    assert "| `glow` | number | `0` | >= 0, <= 1 | how much the surfaces glow with distance | effect `glow`" in markdown
    assert "| `glow` | `glow.glsl.j2` | lifts far surfaces towards white | marcher(glow: ...) above 0 | `marcher(glow:)` |" \
        in markdown
    assert "glow" in docs.keyword_groups()["settings"]


def test_a_new_option_with_sweep_values_is_swept_by_bench(glow):
    backend = bench.default_backend()
    source = SourceFile("sphere(0.2)\n", "glow.sdf")
    settings = bench.default_sweep(backend, source)
    assert {s["glow"] for s in settings} == {0.0, 0.5}
    glowing = next(s for s in settings if s["glow"] == 0.5)
    assert "color = glow(color, t);" in backend.build(source, glowing, "color", raw=False)
    assert bench.parse_sweep(["glow=0.25,1"], backend) == {"glow": (0.25, 1.0)}


def test_every_effect_an_option_names_exists():
    names = {e.name for e in effects.EFFECTS}
    for constructor in CONSTRUCTORS.values():
        for option in constructor.options:
            assert set(option.effects) <= names, f"{constructor.name}({option.name}:) names {option.effects}"


@pytest.mark.parametrize("effect", effects.EFFECTS, ids=lambda e: e.name)
def test_every_effect_has_its_template_and_docs(effect):
    assert environment(effect.folder).get_template(effect.template) is not None
    assert effect.doc and effect.when
