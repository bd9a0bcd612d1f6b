"""The analysis verified numerically against an independent truth (tests/analysis_truth.py).

For every catalogue entry (its example), every example scene and random compositions
(hypothesis): ``exact`` sides match the distance to the brute-force surface, ``bound``
sides never exceed it (the ball test), L bounds |f(p)| / d(p) and |f(p) - f(q)| / |p - q|
for q on the surface, and the locally corrected field never exceeds the distance.
The tightness of L (sampled max / L) is printed at the end of the run; for twist and
deform a bound more than 3x loose fails.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

import sdflang
from conftest import REPORT_LINES as TIGHTNESS
from analysis_truth import Report, Truth, analytic_segment, check_node, probes, surface, window_of
from sdflang.catalogue import ENTRIES
from sdflang.scene import ShapeNode, walk

ROOT = Path(__file__).parent.parent
EXAMPLES = sorted((ROOT / "examples").rglob("*.sdf"))
CELLS = {2: 400, 3: 64}


def truth_for(info, cells: int, window=None) -> Truth:
    node = info.node
    dim = node.dim
    lo, hi = window if window is not None else window_of(info.bbox, dim)
    if isinstance(node, ShapeNode) and node.entry.name in ("segment", "line"):
        a = np.array(node.prepared_argument("a").values())
        b = np.array(node.prepared_argument("b").values())
        if node.entry.name == "line":
            a, b = a - 10 * (b - a), b + 10 * (b - a)
        cloud = analytic_segment(a, b, 200000)
        cloud = cloud[np.all((cloud >= lo) & (cloud <= hi), axis=1)]
        return Truth(cloud, cKDTree(cloud), lo, hi, float(np.linalg.norm(b - a)) / 200000 * 2)
    if isinstance(node, ShapeNode) and node.entry.name == "bezier":
        a, b, c = (np.array(node.prepared_argument(name).values()) for name in ("a", "b", "c"))
        t = np.linspace(0.0, 1.0, 200001)[:, None]
        cloud = (1 - t) ** 2 * a + 2 * t * (1 - t) * b + t ** 2 * c
        gap = 2 * max(np.linalg.norm(b - a), np.linalg.norm(c - b)) / 200000
        cloud = cloud[np.all((cloud >= lo) & (cloud <= hi), axis=1)]
        return Truth(cloud, cKDTree(cloud), lo, hi, gap)
    extent = np.array([b - a if math.isfinite(b - a) else np.inf for a, b in zip(info.bbox.lo, info.bbox.hi)])
    return surface(node, lo, hi, cells, finest=np.maximum(extent / 3, 1e-3))


def run_checks(text: str, label: str, cells=None, count: int = 3000, window=None, all_nodes: bool = False,
               record: bool = False, filename: str = "<input>") -> Report:
    result = sdflang.compile(text, target="sdf", filename=filename)  # an example's imports resolve beside it
    analysis = result.analysis
    root = analysis.root
    dim = result.scene.dim
    cells = cells or CELLS[dim]
    truth = truth_for(root, cells, window)
    if len(truth.cloud) == 0 and _unsigned(result.scene.root):
        pytest.skip(f"{label}: an unsigned field (no sign change: its surface is a curve); "
                    "the segment and line entries are checked against their analytic curves")
    assert len(truth.cloud) > 20, f"{label}: no surface found"
    points = probes(truth, count, seed=len(text))
    report = check_node(root, truth, points, corrections=analysis.corrections("auto"))
    if all_nodes:
        for node in walk(result.scene.root):
            if node is result.scene.root or not isinstance(node, ShapeNode):
                continue
            info = analysis.node(node)
            if info.node.entry.name in ("segment", "line", "bezier") or not info.bbox.is_bounded:
                continue
            sub = truth_for(info, cells // 2 if dim == 3 else cells // 2)
            if len(sub.cloud) > 20:
                check_node(info, sub, probes(sub, count // 2, seed=3))
    if record:
        TIGHTNESS.append(f"{label}: ratio {report.ratio:.3f}, pairs {report.gradient:.3f}, L {report.lipschitz:.3f}"
                         f" -> {report.tightness:.2f}")
    return report


def _unsigned(node) -> bool:
    """An isometry of an unsigned primitive (segment, line): its field never changes sign."""
    while isinstance(node, ShapeNode) and node.entry.rules.exactness.kind == "keep" and node.children:
        node = node.children[0]
    return isinstance(node, ShapeNode) and node.entry.name in ("segment", "line", "bezier")


def _entry_id(entry) -> str:
    return f"{entry.dim}D {entry.signature}"


@pytest.mark.parametrize("entry", ENTRIES, ids=_entry_id)
def test_every_entry_against_the_truth(entry):
    report = run_checks(entry.example, _entry_id(entry), record=entry.rules.lipschitz.kind not in ("one", "keep", "max"))
    # (where the bound's region is finite, the window covers it; the thesis's deform, whose
    # surface is unbounded, is measured over its whole region below)
    bounded = sdflang.compile(entry.example, target="sdf").analysis.bbox.is_bounded
    if entry.name in ("twist", "deform") and bounded:
        assert report.tightness > 1 / 3, f"{entry.example}: L is more than 3x loose ({report})"


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_scenes_against_the_truth(path):
    run_checks(path.read_text(), path.name, all_nodes=True, filename=str(path),
               record="twist" in path.read_text() or "deform" in path.read_text())


def test_twisted_cube_bound_is_tight():
    # The bound 3.73 of figure 5.27's twist against the sampled stretch of its field.
    report = run_checks((ROOT / "examples" / "fig5_27_twisted_cube.sdf").read_text(), "fig5_27 twisted cube (k=10)",
                        cells=96, count=6000, record=True)
    assert report.lipschitz == pytest.approx(3.732, abs=1e-3)
    assert report.tightness > 1 / 3


@pytest.mark.parametrize("k", [2.0, 5.0, 20.0])
def test_twist_bound_tightness_over_k(k):
    report = run_checks(f"twist(box((0.3, 0.2, 0.05)), {k})", f"twist(box((0.3, 0.2, 0.05)), k={k:g})",
                        count=4000, record=True)
    assert report.tightness > 1 / 3


def test_thesis_deformation_over_its_whole_region():
    # fig. 5.15: g = (x cos(pi y), y sin(pi y)) on circle(0.1); blobs near (0, n) for every
    # integer n, thinner and steeper as |n| grows: L ~ 4 pi from the ones near |y| = 4.
    text = "deform(circle(0.1), (x * cos(y * pi), y * sin(y * pi)))"
    report = run_checks(text, "deform fig 5.15 (2D), |y| <= 4", cells=1600, count=20000,
                        window=(np.array([-0.4, -4.0]), np.array([0.4, 4.0])), record=True)
    assert report.tightness > 1 / 3


@pytest.mark.parametrize("text", [
    "deform(sphere(0.2), (x, y + 0.1 * sin(10 * x), z))",
    "deform(box(0.2), (x * (1 + 0.5 * y), y, z))",
    "deform(sphere(0.25), (x + 0.2 * sin(4 * y), y, z + 0.2 * cos(4 * y)))",
    "deform(torus(0.25, 0.06), (x, 2 * y, z))",
])
def test_deform_bound_tightness(text):
    report = run_checks(text, text, count=4000, record=True)
    assert report.tightness > 1 / 3


# --- random compositions ---------------------------------------------------------------------

_RADII = st.sampled_from([0.1, 0.15, 0.2, 0.25])
_OFFSETS = st.sampled_from([-0.2, -0.1, 0.0, 0.1, 0.2])
_ANGLES = st.sampled_from([0.3, math.pi / 4, 1.0, 2.0])


def _vector(draw) -> str:
    return f"({draw(_OFFSETS)}, {draw(_OFFSETS)}, {draw(_OFFSETS)})"


@st.composite
def shapes(draw, depth: int = 3) -> str:
    if depth == 0 or draw(st.integers(0, 3)) == 0:
        kind = draw(st.sampled_from(["sphere", "box", "torus", "capsule", "cylinder"]))
        r = draw(_RADII)
        if kind == "sphere":
            return f"sphere({r})"
        if kind == "box":
            return f"box(({r}, {draw(_RADII)}, {draw(_RADII) / 2}))"
        if kind == "torus":
            return f"torus({r}, {r / 3:.3f})"
        if kind == "capsule":
            return f"capsule({_vector(draw)}, {_vector(draw)}, {r / 2})"
        return f"cylinder({r / 2}, {r})"
    inner = shapes(depth - 1)
    op = draw(st.sampled_from(["translate", "rot", "scale", "union", "intersect", "subtract", "smooth_union",
                               "inflate", "onion", "twist", "invert_subtract", "deform"]))
    s = draw(inner)
    if op == "translate":
        return f"translate({s}, {_vector(draw)})"
    if op == "rot":
        return f"{draw(st.sampled_from(['rotXY', 'rotYZ', 'rotXZ']))}({s}, {draw(_ANGLES)})"
    if op == "scale":
        return f"scale({s}, {draw(st.sampled_from([0.5, 1.5]))})"
    if op in ("union", "intersect", "subtract", "smooth_union"):
        other = f"translate({draw(inner)}, {_vector(draw)})"
        extra = ", k: 0.1" if op == "smooth_union" else ""
        return f"{op}({s}, {other}{extra})"
    if op == "inflate":
        return f"inflate({s}, {draw(st.sampled_from([-0.03, 0.05]))})"
    if op == "onion":
        return f"onion({s}, 0.03)"
    if op == "twist":
        return f"twist({s}, {draw(st.sampled_from([2, 6, -4]))})"
    if op == "invert_subtract":
        return f"subtract(box(0.35), {s})"
    return f"deform({s}, (x, y + {draw(st.sampled_from([0.05, 0.1]))} * sin({draw(st.sampled_from([5, 10]))} * x), z))"


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(text=shapes())
def test_random_compositions_against_the_truth(text):
    result = sdflang.compile(text, target="sdf")
    if not result.analysis.bbox.is_bounded:
        return
    truth = truth_for(result.analysis.root, 48)
    if len(truth.cloud) < 50:
        return  # an empty or sub-grid shape (e.g. an intersection that misses)
    points = probes(truth, 2000, seed=1)
    check_node(result.analysis.root, truth, points, corrections=result.analysis.corrections("auto"),
               exact_checks=False)
