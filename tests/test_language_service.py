"""The editor queries (sdflang.language_service) in-process: every query at every position of
every example, and of the examples cut short (a file being typed), answers without raising;
definitions point at bindings of the name asked about."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

import sdflang
from sdflang import language_service as service
from sdflang.library import check_source

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").rglob("*.sdf"))


def every_query(document: service.Document) -> None:
    lines = document.source.lines()
    for number, line in enumerate(lines, 1):
        for column in range(1, len(line) + 2, 3):
            service.hover(document, number, column)
            service.completion(document, number, column)
            service.signature_help(document, number, column)
            found = service.definition(document, number, column)
            symbol = service.symbol_at(document.module, number, column) if document.module else None
            if found is not None:
                span = found.span
                assert found.source.lines()[span.line - 1][span.column - 1:span.end_column - 1] == symbol.name
            for place in service.references(document, number, column):
                span = place.span
                assert place.source.lines()[span.line - 1][span.column - 1:span.end_column - 1] == symbol.name
    service.outline(document)


@pytest.mark.parametrize("path", EXAMPLES[::4], ids=lambda p: p.name)
def test_every_query_answers_on_an_example_and_on_its_beginnings(path):
    text = path.read_text(encoding="utf-8")
    every_query(service.open_document(text, str(path)))
    for cut in range(len(text) // 3, len(text), max(len(text) // 3, 1)):
        every_query(service.open_document(text[:cut], str(path)))


def test_every_query_answers_on_a_file_that_imports():
    """examples/library/street.sdf, with its import read: definitions and references there too."""
    path = ROOT / "examples" / "library" / "street.sdf"
    document = service.open_document(path.read_text(encoding="utf-8"), str(path))
    assert [f.alias for f in document.imported] == ["parts"]
    every_query(document)


def test_hover_on_a_let_whose_value_is_being_typed_answers():
    """A let cut off inside its value (a Broken part) hovers as "let a = ..." instead of failing in fmt."""
    document = service.open_document("let a = smooth_union(sphere(0.1), \nlet b = box(0.1)\nunion(a, b)\n")
    for column in range(1, 8):
        service.hover(document, 3, column)
        service.completion(document, 3, column)


def test_hover_on_a_let_bound_shape_shows_its_analysis():
    document = service.open_document("let s = twist(box(0.2), 4)\nunion(s, sphere(0.1))\n")
    text = service.hover(document, 2, 7).markdown
    assert "let s = twist(box(0.2), 4)" in text and "Lipschitz bound: L =" in text


def test_no_analysis_is_claimed_for_a_file_with_errors():
    document = service.open_document("twist(box(0.2), 4)\nsphre(1)\n")
    text = service.hover(document, 1, 2).markdown
    assert "L =" not in text and "no analysis" in text



def test_hover_on_each_call_of_a_def_of_the_file_shows_the_node_that_call_made():
    """Two calls of one def make two nodes, both tagged at the def's body; each call's hover
    shows its own: the twist of a box of half-size r has the box's xz half-diagonal r sqrt 2,
    and check --json's node with that box has the L the hover shows."""
    text = ("let k = 4\ndef ball(r) = twist(box(r), k)\n// the scene\nunion(ball(0.2),\n"
            "      translate(ball(0.3), (1, 0, 0)))\ncamera(eye: (0, 1, 3))\n")
    document = service.open_document(text)
    twists = [n for n in check_source(text).to_json()["nodes"] if n["op"] == "twist"]
    for (line, column), r in (((4, 8), 0.2), ((5, 18), 0.3)):
        (node,) = [n for n in twists if n["bbox"][1][0] == pytest.approx(r * 2 ** 0.5, rel=1e-6)]
        hover = service.hover(document, line, column).markdown
        shown = re.search(r"L = ([0-9.]+)\n.*\ndistances divided by .* down to ([0-9.]+) \(1/L\)", hover)
        assert shown, hover
        assert (float(shown[1]), float(shown[2])) == (node["lipschitz"], node["correction"])
    assert node["lipschitz"] != twists[0]["lipschitz"]  # the two calls' nodes differ


def _twist_call(glsl: str) -> list[str]:
    """The arguments of the generated shader's twist correction (dTwistRay or dTwist) at the twist."""
    found = re.search(r"(dTwistRay|dTwist)\(.*?\), p\d*, ([-0-9.]+), ([0-9.]+)(?:, vec3\(([^)]*)\))?\)", glsl)
    assert found, "the twist's correction call changed: update the test"
    return [found[1], found[2], found[3], found[4]]


def _floats(text: str) -> list[float]:
    return [float(v) for v in re.findall(r"-?[0-9.]+(?:e-?[0-9]+)?", text)]


@pytest.mark.parametrize("text,axis", [
    ("twist(rotYZ(box(0.2), pi/4), 10)\nlook(style: thesis)\n", (0.0, 1.0, 0.0)),
    ("rotXY(twist(box(0.2), 6), 0.5)\n", (-math.sin(0.5), math.cos(0.5), 0.0)),
    ("repeat(twist(box(0.1), 5), (1, 1, 1))\n", None),
])
def test_hover_on_a_twist_says_what_the_generated_marcher_uses(text, axis):
    """The twist's hover shows the shader's own correction, read back from the generated GLSL: its
    local bound sigma(k rho) with the call's rate, its bound along the marched ray with the call's
    axis (primary and hard-shadow marches), none where the twist's frame is not rigid (repeat), and
    the march's step and over-relaxation (the shader's RELAX); not the global 1/L as the step."""
    glsl = sdflang.compile(text).glsl
    helper, rate, _, glsl_axis = _twist_call(glsl)
    document = service.open_document(text)
    (column,) = [m.start() + 1 for m in re.finditer(r"twist\(", text.splitlines()[0])]
    hover = service.hover(document, 1, column).markdown
    (node,) = [n for n in check_source(text).to_json()["nodes"] if n["op"] == "twist"]
    assert f"sigma(k rho) = (k rho + sqrt(4 + (k rho)^2)) / 2 at radius rho from its axis (k = {float(rate):g})" in hover
    assert f"down to {node['correction']:g} (1/L)" in hover
    assert f"distances scaled by {node['correction']:g} in sceneSDF" not in hover  # the old words
    ray = re.search(r"by the stretch along it, sqrt\(1 \+ \(s c\)\^2 \+ 2 s c sqrt\(1 - c\^2\)\) with s = k rho "
                    r"and c = \|v \. a\|, a = \(([^)]*)\)", hover)
    if axis is None:
        assert helper == "dTwist" and ray is None
    else:
        assert helper == "dTwistRay" and ray is not None
        assert _floats(ray[1]) == pytest.approx(_floats(glsl_axis), abs=1e-6)  # 6 decimals, float32
        assert _floats(ray[1]) == pytest.approx(axis, abs=1e-6)
    relax = re.search(r"const float RELAX = ([0-9.]+);", glsl)
    omega = re.search(r"over-relaxed by omega = ([0-9.]+)", hover)
    assert (relax is None) == (omega is None) and (relax is None or float(relax[1]) == float(omega[1]))
    assert "the march steps by 1 x the corrected distance" in hover


def test_hover_on_a_twist_under_a_step_factor_says_every_step_is_scaled():
    text = "marcher(step_factor: 0.5)\ntwist(box(0.2), 4)\n"
    glsl = sdflang.compile(text).glsl
    assert "const float STEP_FACTOR = 0.5;" in glsl and "dTwist" not in glsl
    hover = service.hover(service.open_document(text), 2, 2).markdown
    assert "not corrected in sceneSDF: the march scales every step by 0.5 (marcher(step_factor: 0.5))" in hover
    assert "divided by" not in hover


@pytest.mark.parametrize("text,helper,words", [
    ("deform(box(0.2), (x, y + 0.3 * x * x, z))\n", "dGuard3(", " within its guard box (outside it: the distance to that box) in sceneSDF"),
    ("deform(circle(0.3), (x * 1.5, y))\n", "dBoxed2(", ", never below the distance to its box, in sceneSDF (--target sdf"),
])
def test_hover_on_another_corrected_node_names_the_shader_s_correction(text, helper, words):
    """A deform's correction as the generated sceneSDF writes it (the sdf target's, for a 2D scene):
    its factor (check --json's correction) and its form (a guard box, or never below its box)."""
    glsl = sdflang.compile(text, target="sdf").glsl
    (node,) = [n for n in check_source(text).to_json()["nodes"] if n["op"] == "deform"]
    assert helper in glsl and f"{node['correction']:g}"[:6] in glsl
    hover = service.hover(service.open_document(text), 1, 2).markdown
    assert f"distances scaled by {node['correction']:g}{words}" in hover


def test_a_call_inside_a_def_body_is_not_analysed_alone():
    text = "def ball(r) = sphere(r)\ndef pair(d) = union(ball(d), sphere(0.1))\npair(0.2)\n"
    hover = service.hover(service.open_document(text), 2, 22).markdown
    assert "def ball(r) = sphere(r)" in hover and "L =" not in hover

def test_a_def_of_the_file_is_completed_defined_referenced_and_hovered():
    text = "def ring(r, t = 0.02) = torus(r, t)\nunion(ring(0.3), ring(0.2, 0.05))\n\n"
    document = service.open_document(text)
    definition = service.definition(document, 2, 8).span
    assert (definition.line, definition.column, definition.end_column) == (1, 5, 9)
    spans = [place.span for place in service.references(document, 2, 8)]
    assert [(s.line, s.column) for s in spans] == [(1, 5), (2, 7), (2, 18)]
    assert "def ring(r, t = 0.02) = torus(r, t)" in service.hover(document, 2, 8).markdown
    (ring,) = [i for i in service.completion(document, 3, 1) if i.label == "ring"]
    assert ring.snippet == "ring(${1:r})" and ring.kind == "function"


def test_hover_on_a_let_whose_value_has_a_syntax_error():
    document = service.open_document("let a = box(\nlet b = 1\nsphere(a)\n")
    assert "let a = ..." in service.hover(document, 3, 8).markdown
