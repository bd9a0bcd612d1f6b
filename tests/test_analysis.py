"""The analysis's report: rules for every entry, warnings at the source span, check --json, policies.

The numbers themselves are verified against independent truth in
tests/test_analysis_numerics.py; here: what the user sees, and the rules' bookkeeping.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sdflang
from sdflang import analysis, reference
from sdflang.catalogue import ENTRIES
from sdflang.compiler import generate_sdf

ROOT = Path(__file__).parent.parent
TWISTED_CUBE = ROOT / "examples" / "fig5_27_twisted_cube.sdf"


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sdflang", *args], capture_output=True, text=True, cwd=ROOT)


def analysed(text: str) -> analysis.SceneAnalysis:
    return sdflang.compile(text, target="sdf").analysis


def test_every_entry_states_its_three_rules_with_reasons():
    for entry in ENTRIES:
        rules = entry.rules
        assert rules is not None, entry.name
        for rule in (rules.exactness, rules.lipschitz, rules.bbox):
            assert rule.kind and len(rule.reason) > 10, (entry.name, rule)


def test_twist_warning_at_the_operator_with_the_real_numbers():
    # R = |(0.2, 0.2 sqrt 2)| = 0.346 (the rotated cube's radial extent), kR = 3.46,
    # L = (kR + sqrt(4 + (kR)^2)) / 2 = 3.732, 1/L = 0.268
    process = run_cli("check", str(TWISTED_CUBE.relative_to(ROOT)))
    assert process.returncode == 0
    first = process.stderr.splitlines()[0]
    assert first == ("examples/fig5_27_twisted_cube.sdf:2:1: warning: twist(k=10) can overestimate distances by "
                     "up to 3.73x (Lipschitz bound over its radius 0.35); its distances are scaled by 1 / its local bound "
                     "at each point, at least 0.27")
    assert process.stderr.splitlines()[1].strip() == "twist(rotYZ(box(0.2), pi / 4), 10)"


def test_check_json_reports_the_analysis():
    process = run_cli("check", "--json", str(TWISTED_CUBE))
    report = json.loads(process.stdout)
    assert report["exactness"] == "overestimate"
    kr = 10 * math.hypot(0.2, 0.2 * math.sqrt(2))
    assert report["lipschitz"] == pytest.approx((kr + math.sqrt(4 + kr * kr)) / 2, rel=1e-6)
    assert report["step_factor"] == 1.0  # the local correction makes full steps safe
    assert report["global_step_factor"] == pytest.approx(1 / report["lipschitz"], rel=1e-6)
    assert report["sdf"] == "corrected"
    lo, hi = report["bbox"]
    assert hi[0] == pytest.approx(0.3464, abs=1e-4) and hi[1] == pytest.approx(0.2828, abs=1e-4)
    ops = [(n["op"], n["line"], n["column"]) for n in report["nodes"]]
    assert ops == [("twist", 2, 1), ("rotYZ", 2, 7), ("box", 2, 13)]
    box = report["nodes"][2]
    assert box["exactness"] == {"inside": "exact", "outside": "exact"} and box["lipschitz"] == 1.0
    assert report["nodes"][0]["correction"] == pytest.approx(1 / report["lipschitz"], rel=1e-5)
    assert [d["severity"] for d in report["diagnostics"]] == ["warning"]


def test_check_json_for_bad_input_has_the_fields():
    process = run_cli("check", "--json", "-")
    report = json.loads(process.stdout)
    assert process.returncode == 1 and report["exactness"] is None and report["nodes"] == []


@pytest.mark.parametrize("text, inside, outside", [
    ("sphere(0.2)", "exact", "exact"),
    ("union(sphere(0.2), translate(box(0.1), (0.3, 0, 0)))", "bound", "exact"),
    ("intersect(sphere(0.2), translate(box(0.1), (0.1, 0, 0)))", "exact", "bound"),
    ("invert(union(sphere(0.2), translate(box(0.1), (0.3, 0, 0))))", "exact", "bound"),
    ("subtract(box(0.2), sphere(0.25))", "exact", "bound"),
    ("smooth_union(sphere(0.2), box(0.1), k: 0.1)", "bound", "bound"),
    ("inflate(box(0.2), 0.05)", "bound", "exact"),
    ("inflate(box(0.2), -0.05)", "exact", "bound"),
    ("onion(sphere(0.2), 0.02)", "bound", "exact"),
    ("revolve(circle(0.05), 0.3)", "exact", "exact"),
    ("revolve(circle(0.2), 0.1)", "bound", "bound"),  # the profile crosses the axis
    ("extrude(rect(0.1), 0.2)", "exact", "exact"),
    ("scale(rotXZ(box(0.2), 1), 3)", "exact", "exact"),
    ("repeat(sphere(0.1), 0.5)", "exact", "exact"),
    ("repeat(translate(sphere(0.1), (0.1, 0, 0)), 0.5)", "overestimate", "overestimate"),
    ("twist(box(0.2), 3)", "overestimate", "overestimate"),
    ("twist(box(0.2), 0)", "exact", "exact"),
    ("deform(sphere(0.2), (x, y, z))", "bound", "bound"),
    ("deform(sphere(0.2), (2 * x, y, z))", "overestimate", "overestimate"),
])
def test_classes(text, inside, outside):
    root = analysed(text).root
    assert (root.inside, root.outside) == (inside, outside)


def test_repeat_asymmetric_bound_and_unfit_warning():
    # extent e = 0.2 from the cell centre, half cell 0.25: (0.25 + 0.2) / (0.25 - 0.2) = 9
    result = analysed("repeat(translate(sphere(0.1), (0.1, 0, 0)), 0.5)")
    assert result.lipschitz == pytest.approx(9.0, rel=1e-6)
    unfit = analysed("repeat(sphere(0.3), 0.5)")
    assert unfit.lipschitz == math.inf
    assert "does not fit in its cell" in unfit.diagnostics[0].message
    assert unfit.step_factor("auto").warning


@pytest.mark.parametrize("text, reach", [
    ("scale(translate(box(0.1), (0.1, 0, 0)), sin(time))", 0.2),  # k through 0: the solid shrinks to a point
    ("scale(translate(sphere(0.1), (0.2, 0.1, 0)), 2 + sin(time))", 0.9),
])
def test_a_scale_over_time_keeps_its_solid_in_its_box(text, reach):
    result = analysed(text)
    lo, hi = np.array(result.bbox.lo), np.array(result.bbox.hi)
    assert np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and hi[0] == pytest.approx(reach, abs=1e-6)
    points = np.random.default_rng(0).uniform(-1.0, 1.0, (20000, 3))
    for time in np.linspace(-3.0, 3.0, 25):
        solid = points[reference.distance(result.scene, points, time=time) <= 0.0]
        assert np.all((solid >= lo) & (solid <= hi)), time


def test_time_dependent_parameters_are_bounded_over_all_time():
    bounded = analysed("twist(box(0.2), 5 + 5 * sin(time))")
    kr = 10 * math.hypot(0.2, 0.2)
    assert bounded.lipschitz == pytest.approx((kr + math.sqrt(4 + kr * kr)) / 2, rel=1e-6)
    assert "over time" in bounded.diagnostics[0].message
    moving = analysed("translate(sphere(0.1), (sin(time), 0, 2 * cos(time)))")
    lo, hi = moving.bbox.lo, moving.bbox.hi
    assert hi[0] == pytest.approx(1.1, abs=1e-6) and hi[2] == pytest.approx(2.1, abs=1e-6)
    # k unbounded over time: the correction is computed at run time, on iTime
    unbounded = analysed("twist(box(0.2), time)")
    assert unbounded.lipschitz == math.inf
    assert "computed at run time" in unbounded.diagnostics[0].message
    glsl = sdflang.compile("twist(box(0.2), time)", target="sdf").glsl
    line = next(line for line in glsl.splitlines() if "(Lipschitz correction" in line)
    assert "iTime" in line


def test_step_factor_policies():
    result = analysed(TWISTED_CUBE.read_text())
    assert result.step_factor("auto").value == 1.0
    global_factor = result.step_factor("global")
    assert global_factor.value == pytest.approx(1 / result.lipschitz) and global_factor.warning is None
    assert result.step_factor(0.2).warning is None
    assert "larger than the safe one" in result.step_factor(0.9).warning
    assert result.corrections("auto") and not result.corrections("global") and not result.corrections(0.5)
    exact = analysed("sphere(0.2)")
    assert exact.step_factor("global").value == 1.0 and not exact.corrections("auto")


def test_banner_states_what_scene_sdf_is():
    assert "exact signed distance" in sdflang.compile("sphere(0.2)", target="sdf").glsl
    assert "a bound of the distance" in sdflang.compile("union(sphere(0.2), box(0.1))", target="sdf").glsl
    twisted = sdflang.compile(TWISTED_CUBE.read_text(), target="sdf")
    assert "corrected to a bound" in twisted.glsl and "Lipschitz correction" in twisted.glsl
    raw = generate_sdf(twisted.scene, twisted.analysis, policy="global")
    assert "overestimates distances" in raw and "Lipschitz correction" not in raw


def test_correction_waits_above_operators_that_read_values():
    # inflate reads the twist's level set r: scaling the twist would move that surface,
    # so the correction is applied to the inflate's result instead.
    result = analysed("union(inflate(twist(box(0.2), 3), 0.05), translate(sphere(0.1), (1, 0, 0)))")
    corrected = {result.node(n).op for n in _nodes(result) if id(n) in result.local}
    assert corrected == {"inflate"}
    assert "the enclosing inflate at 1:7" in result.diagnostics[0].message


def _nodes(result):
    from sdflang.scene import walk

    return list(walk(result.scene.root))


def test_marcher_policies_in_the_warnings():
    number = sdflang.compile("marcher(step_factor: 0.9)\ntwist(box(0.2), 10)\n", target="sdf")
    messages = sorted((d.span.line, d.message) for d in number.diagnostics)
    assert messages[0][0] == 1 and "step factor 0.9 is larger than the safe one (0.318)" in messages[0][1]
    assert messages[1][0] == 2 and "marcher(step_factor: 0.9) scales every step by 0.9" in messages[1][1]
    # the sdf target is for other renderers: it stays corrected whatever the marcher setting
    assert "Lipschitz correction" in number.glsl
    shader = sdflang.compile("marcher(step_factor: global)\ntwist(box(0.2), 10)\n", target="shadertoy")
    assert "scales every step by 0.32" in shader.diagnostics[0].message
    assert "Lipschitz correction" not in shader.glsl and "STEP_FACTOR = 0.3178" in shader.glsl
    auto = sdflang.compile("twist(box(0.2), 10)\n", target="shadertoy")
    assert "Lipschitz correction" in auto.glsl and "STEP_FACTOR" not in auto.glsl


def test_warnings_name_a_bend_rate_or_a_repeat_period_that_varies_as_a_bound_over_its_range():
    # They read "bend(k=3)" for k = 2 + sin(time), and "repeat(period=0.05, ...)" for a param in [0.05, 0.3].
    def warning(text):
        # (Copies 0.05 apart of a sphere of radius 0.1 fill space: the eye is inside them too.)
        [found] = [d.message for d in sdflang.check_source(text, "scene.sdf").diagnostics
                   if d.severity == "warning" and "camera's eye" not in d.message]
        return found

    assert warning("bend(box((0.2, 0.05, 0.05)), 2 + sin(time))").startswith("bend(k up to 3 over time) can")
    assert warning("bend(box((0.2, 0.05, 0.05)), 3)").startswith("bend(k=3) can")
    assert warning("param p = 0.1 in [0.05, 0.3]\nrepeat(sphere(0.1), p)").startswith(
        "repeat(period down to 0.05 over the ranges of its params): the shape")
    assert warning("repeat(sphere(0.1), 0.05)").startswith("repeat(period=0.05): the shape")
    assert warning("repeat(sphere(0.1), (0.05, 0.1, 0.05))").startswith("repeat(period=0.05, 0.1, 0.05): the shape")
    # 0.7 + 0.7 sin(time) reaches 0; interval arithmetic's outward rounding gives a tiny negative end.
    assert warning("repeat(sphere(0.1), 0.7 + 0.7 * sin(time))").startswith("repeat(period down to 0 over time): the shape")
