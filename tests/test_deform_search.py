"""The deform analysis never concludes "absent" from "outside the search box", and its work is
bounded by a budget after which it still answers soundly, with a warning (issue 19, findings 2, 5).

Truth: the surface found by brute force on the float64 reference (sign changes, bisected) in a
window around where the operand's image is; the claimed L and the corrected field are checked
against it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sdflang
from sdflang import deform_search, reference

from analysis_truth import surface


def compiled(text: str):
    return sdflang.compile(text, target="sdf")


def _check_claims(text: str, centre, half: float, dim: int, seed: int = 0):
    """The largest sampled |f| / d over L, and the same for the corrected field (must be <= 1)."""
    result = compiled(text)
    analysis = result.analysis
    root = analysis.scene.root
    half = np.broadcast_to(np.asarray(half, dtype=np.float64), (dim,))
    lo, hi = np.array(centre) - half, np.array(centre) + half
    truth = surface(root, lo, hi, cells=200 if dim == 2 else 64, finest=half / (100 if dim == 2 else 25))
    assert len(truth.cloud) > 100, "the window must hold the surface"
    rng = np.random.default_rng(seed)
    points = rng.uniform(lo + 0.2 * half, hi - 0.2 * half, size=(3000, dim))
    d = truth.distance(points)
    keep = truth.trusted(points, d) & (d > 1e-3)
    raw = np.abs(reference.distance(root, points))[keep] / d[keep]
    corrected = np.abs(reference.distance(root, points, corrections=analysis.corrections("auto")))[keep] / d[keep]
    return analysis, float(raw.max()), float(corrected.max())


# (scene with the operand moved to {x}, dimension, where the surface is: the preimage of the
# operand's centre, and a half-size of the window that holds it)
SHIFTED = [
    ("deform(translate(sphere(0.2), ({x}, 0, 0)), (x * (1 + 0.5 * y), y, z))", 3,
     lambda x: (x, 0.0, 0.0), lambda x: (0.5 + 0.12 * x, 0.5, 0.5)),
    ("deform(translate(circle(0.2), ({x}, 0)), (x * (1 + 0.5 * y), y))", 2,
     lambda x: (x, 0.0), lambda x: (0.5 + 0.12 * x, 0.5)),
    ("deform(translate(box(0.2), (0, {x}, 0)), (x, y * (1 + 0.3 * sin(x)), z))", 3,
     lambda x: (0.0, x, 0.0), lambda x: (0.5, 0.5 + 0.07 * x, 0.5)),
]


@pytest.mark.parametrize("x", [3, 6, 12, 50])
@pytest.mark.parametrize("template, dim, centre, half", SHIFTED)
def test_a_deformed_shape_beyond_the_first_search_cube_keeps_a_sound_claim(template, dim, centre, half, x):
    text = template.format(x=x)
    analysis, raw, corrected = _check_claims(text, centre(x), half(x), dim)
    assert analysis.lipschitz > 1.0 and math.isfinite(analysis.lipschitz), text
    # The claimed L is not refuted, and the corrected field is a bound, however far the shape is.
    assert raw <= analysis.lipschitz * (1 + 1e-6), (text, raw, analysis.lipschitz)
    assert corrected <= 1.0 + 1e-6, (text, corrected)


def test_the_search_grows_rather_than_concluding_absent():
    # The case: at x = 6 the first cube [-4, 4]^3 holds no cell meeting the operand.
    text = "deform(translate(sphere(0.2), (6, 0, 0)), (x * (1 + 0.5 * y), y, z))"
    analysis = compiled(text).analysis
    root = analysis.scene.root
    box = analysis.root.bbox
    assert not box.is_empty and box.lo[0] <= 6 / 1.1 and box.hi[0] >= 6.2 / 0.9
    # The stretch there: |d(x (1 + y/2))/dy| = x/2 >= 2.6 near the surface.
    assert analysis.lipschitz >= 2.6
    assert reference.distance(root, np.array([[6.0, 0.0, 0.0]]))[0] < 0


def test_a_surface_beyond_every_search_cube_gets_no_bound_it_cannot_keep():
    text = "deform(translate(sphere(0.2), (5e7, 0, 0)), (x * (1 + 0.5 * y), y, z))"
    analysis = compiled(text).analysis
    words = " ".join(d.message for d in analysis.diagnostics)
    # Either no bound (unbounded L, said so) or one that says where it does not hold.
    assert analysis.lipschitz == math.inf or "not guaranteed" in words or "beyond" in words, words
    assert analysis.exactness == "overestimate"


def test_no_deform_is_called_exact_or_bound_without_a_search_that_found_it():
    # A contracting map far away: the global bound holds everywhere, no search needed.
    far = compiled("deform(translate(sphere(0.2), (60, 0, 0)), (0.5 * x, 0.5 * y, 0.5 * z))").analysis
    assert far.lipschitz == pytest.approx(0.5, rel=1e-6) or far.lipschitz <= 1.0


def _product(factors: int) -> str:
    return " * ".join(["(1 + 0.001 * y)"] * factors)


def test_a_huge_map_is_bounded_within_the_work_budget_with_a_warning():
    text = f"deform(sphere(0.2), (x * {_product(150)}, y, z))"
    result = compiled(text)
    analysis = result.analysis
    words = [d.message for d in analysis.diagnostics]
    assert any("work budget" in w for w in words), words
    # Sound: the true stretch near the sphere is at least d/dx = prod(1 + 0.001 y) at y = 0.2.
    assert analysis.lipschitz >= (1 + 0.0002) ** 150 * (1 - 1e-9)
    _, raw, corrected = _check_claims(text, (0.0, 0.0, 0.0), 0.5, 3)
    assert raw <= analysis.lipschitz * (1 + 1e-6) and corrected <= 1.0 + 1e-6


def test_the_budget_counts_work_not_time(monkeypatch):
    # The same scene under a smaller budget: a looser (larger or equal) but still sound L.
    text = "deform(sphere(0.25), (x + 0.2 * sin(4 * y), y, z + 0.2 * cos(4 * y)))"
    full = compiled(text).analysis
    monkeypatch.setattr(deform_search, "WORK_BUDGET", 20_000)
    small = compiled(text).analysis
    assert small.lipschitz >= full.lipschitz * (1 - 1e-9)
    assert any("work budget" in d.message for d in small.diagnostics)
    assert not any("work budget" in d.message for d in full.diagnostics)
    monkeypatch.setattr(deform_search, "WORK_BUDGET", 20_000)
    _, raw, corrected = _check_claims(text, (0.0, 0.0, 0.0), 0.6, 3)
    assert raw <= small.lipschitz * (1 + 1e-6) and corrected <= 1.0 + 1e-6


def test_nested_deforms_each_stay_within_the_budget():
    scene = "sphere(0.2)"
    for _ in range(30):
        scene = f"deform({scene}, (x * (1 + 0.01 * y), y, z))"
    analysis = compiled(scene).analysis
    assert math.isfinite(analysis.lipschitz) and analysis.lipschitz >= 1.0
