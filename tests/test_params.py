"""``param NAME = VALUE in [LOW, HIGH] step S`` (sdflang/params.py) end to end.

The Shadertoy and sdf outputs are those of ``let NAME = VALUE``; over the ranges (check,
``vary_params``) the params are uniforms and the analysis holds for every value: for 32
random parameter vectors per scene, the corrected field with the range's corrections never
exceeds the distance to the brute-force surface of the scene at those values
(tests/analysis_truth.py), and real GL computes that same corrected field from the uniforms.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import sdflang
from analysis_truth import probes, surface, window_of
from sdflang import gl, reference
from sdflang.expr import param_values

# A twist, a deform and a smooth union whose parameters are params.
SCENES = {
    "twist": """param k = 3 in [0, 8] step 0.5
param half = 0.2 in [0.1, 0.3]
twist(box((half, 0.25, half)), k)
""",
    "deform": """param amount = 1 in [0, 2.5]
param radius = 0.25 in [0.15, 0.3]
deform(sphere(radius), (x + 0.1 * amount * sin(6 * y), y * (1 + 0.3 * amount), z))
""",
    "smooth_union": """param blend = 0.1 in [0.01, 0.3]
param offset = 0.25 in [0.1, 0.4]
param size = 0.12 in [0.05, 0.2]
smooth_union(sphere(0.2), translate(box(size), (offset, -0.1, 0)), k: blend)
""",
}
VECTORS = 32
PROBES = 100_000


def as_lets(text: str, values: dict | None = None) -> str:
    """The scene with each param written as a let of its value (or of ``values``' one)."""
    lines = []
    for line in text.splitlines():
        if line.startswith("param "):
            name = line.split()[1]
            value = line.split("=", 1)[1].split(" in ")[0].strip()
            value = repr(values[name]) if values and name in values else value
            line = f"let {name} = {value}"
        lines.append(line)
    return "\n".join(lines) + "\n"


def ranges(result) -> dict:
    return {p.name: (p.low, p.high) for p in result.compiled.scene.params}


@pytest.mark.parametrize("name", SCENES)
@pytest.mark.parametrize("target", ["shadertoy", "sdf"])
def test_output_is_that_of_a_let(name, target):
    text = SCENES[name]
    with_params = sdflang.compile_text(text, "scene.sdf", target=target)
    with_lets = sdflang.compile_text(as_lets(text), "scene.sdf", target=target)
    assert with_params.ok and with_lets.ok
    assert with_params.glsl == with_lets.glsl
    values = {p.name: (p.low + p.high) / 2 for p in with_params.compiled.scene.params}
    given = sdflang.compile_text(text, "scene.sdf", target=target, params=values)
    assert given.glsl == sdflang.compile_text(as_lets(text, values), "scene.sdf", target=target).glsl
    assert given.glsl != with_params.glsl


@pytest.mark.parametrize("name", SCENES)
def test_varying_params_are_uniforms_in_valid_glsl(name):
    result = sdflang.compile_text(SCENES[name], "scene.sdf", vary_params=True, validate=True)
    assert result.ok and not result.internal_errors
    names = [p.name for p in result.compiled.scene.params]
    for index, param in enumerate(result.compiled.scene.params):
        assert param.uniform == f"sdfParam{index}"
        assert f"uniform float sdfParam{index};" in result.glsl
    for param_name in names:  # no name of the user's reaches GLSL
        assert not any(param_name in line.split("//")[0] for line in result.glsl.splitlines()
                       if line.startswith("uniform float sdfParam"))


def test_check_json_reports_the_ranges_and_the_analysis_over_them():
    text = SCENES["twist"]
    report = sdflang.check_source(text, "twist.sdf").to_json()
    assert report["params"] == [
        {"name": "k", "value": 3.0, "low": 0.0, "high": 8.0, "step": 0.5, "uniform": "sdfParam0", "line": 1, "column": 1},
        {"name": "half", "value": 0.2, "low": 0.1, "high": 0.3, "step": None, "uniform": "sdfParam1", "line": 2, "column": 1},
    ]
    # L over the range is that of the range's worst corner (k = 8, half = 0.3), not of the value.
    worst = sdflang.check_source(as_lets(text, {"k": 8.0, "half": 0.3}), "twist.sdf").to_json()
    at_value = sdflang.check_source(as_lets(text), "twist.sdf").to_json()
    assert report["lipschitz"] == pytest.approx(worst["lipschitz"], rel=1e-6)
    assert report["lipschitz"] > at_value["lipschitz"]
    assert report["bbox"] == worst["bbox"]


def _corrected_never_exceeds_the_distance(name: str, seed: int) -> int:
    """Violations of |corrected field| <= distance over VECTORS random vectors of the params."""
    text = SCENES[name]
    over = sdflang.compile_text(text, "scene.sdf", target="sdf", vary_params=True)
    analysis = over.compiled.analysis
    corrections = analysis.corrections("auto")
    lo, hi = window_of(analysis.bbox, 3)
    rng = np.random.default_rng(seed)
    violations = 0
    for vector in range(VECTORS):
        values = {p: float(rng.uniform(a, b)) for p, (a, b) in ranges(over).items()}
        at_values = sdflang.compile_text(as_lets(text, values), "scene.sdf", target="sdf")
        truth = surface(at_values.compiled.scene.root, lo, hi, 48)
        assert len(truth.cloud) > 100, f"{name} at {values}: no surface found"
        points = probes(truth, PROBES // 2, seed=vector)
        distance = truth.distance(points)
        with param_values(values):
            raw = reference.distance(over.compiled.scene, points)
            corrected = reference.distance(over.compiled.scene, points, corrections=corrections)
        # The range scene read at these values is the scene written with them.
        np.testing.assert_allclose(raw, reference.distance(at_values.compiled.scene, points), rtol=1e-12, atol=1e-12)
        violations += int(np.sum(np.abs(corrected) > distance + 1e-9 + 1e-9 * np.abs(corrected)))
    return violations


@pytest.mark.parametrize("name", SCENES)
def test_corrected_field_never_exceeds_the_distance_for_every_slider_position(name):
    assert _corrected_never_exceeds_the_distance(name, seed=len(name)) == 0


@pytest.mark.parametrize("name", SCENES)
def test_gl_computes_the_corrected_field_from_the_uniforms(name):
    over = sdflang.compile_text(SCENES[name], "scene.sdf", target="sdf", vary_params=True)
    corrections = over.compiled.analysis.corrections("auto")
    rng = np.random.default_rng(3)
    points = rng.uniform(-0.6, 0.6, (4000, 3))
    for _ in range(4):
        values = {p: float(rng.uniform(a, b)) for p, (a, b) in ranges(over).items()}
        uniforms = {p.uniform: values[p.name] for p in over.compiled.scene.params}
        on_gl = gl.evaluate_points(over.glsl, "sceneSDF(q.xyz)", points, uniforms=uniforms)
        with param_values(values):
            expected = reference.distance(over.compiled.scene, points, corrections=corrections)
        np.testing.assert_allclose(on_gl, expected, atol=2e-5, rtol=1e-4)


def _sdflang(*args, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sdflang", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def test_render_takes_param_values(tmp_path):
    (tmp_path / "scene.sdf").write_text(SCENES["smooth_union"])
    (tmp_path / "lets.sdf").write_text(as_lets(SCENES["smooth_union"], {"offset": 0.35}))
    given = _sdflang("render", "scene.sdf", "--param", "offset=0.35", "--raw", "a.npy", "--size", "48x27", cwd=tmp_path)
    assert given.returncode == 0, given.stderr
    lets = _sdflang("render", "lets.sdf", "--raw", "b.npy", "--size", "48x27", cwd=tmp_path)
    assert lets.returncode == 0, lets.stderr
    np.testing.assert_array_equal(np.load(tmp_path / "a.npy"), np.load(tmp_path / "b.npy"))


@pytest.mark.parametrize("command", ["render", "bench"])
def test_bad_param_options(tmp_path, command):
    (tmp_path / "scene.sdf").write_text(SCENES["smooth_union"])
    extra = ["-o", "out.png"] if command == "render" else ["--frames", "1", "--warmup", "1", "--quiet"]
    unknown = _sdflang(command, "scene.sdf", "--param", "offst=0.3", *extra, cwd=tmp_path)
    assert unknown.returncode == 2
    assert "--param offst: the scene has no param 'offst' (its params are blend, offset, size)" in unknown.stderr
    for bad, message in (("offset=abc", "--param offset: 'abc' is not a number"),
                         ("offset", "--param takes NAME=VALUE"), ("offset=nan", "must be a finite number")):
        result = _sdflang(command, "scene.sdf", "--param", bad, *extra, cwd=tmp_path)
        assert result.returncode == 2 and message in result.stderr, result.stderr
    twice = _sdflang(command, "scene.sdf", "--param", "size=0.1", "--param", "size=0.2", *extra, cwd=tmp_path)
    assert twice.returncode == 2 and "--param size is given twice" in twice.stderr
    outside = _sdflang(command, "scene.sdf", "--param", "offset=0.9", *extra, cwd=tmp_path)
    assert outside.returncode == 1
    assert outside.stderr.startswith("scene.sdf:2:16: error: --param offset=0.9 is outside the range [0.1, 0.4] "
                                     "of param 'offset'\n")
    assert "Traceback" not in outside.stderr
    assert not (tmp_path / "out.png").exists()


def test_check_json_of_a_file_without_params_lists_none(tmp_path):
    report = sdflang.check_source("sphere(0.2)").to_json()
    assert report["params"] == []
    json.dumps(report)
