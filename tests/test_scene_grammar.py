"""A property test over random scenes from a seeded recursive grammar of the whole catalogue.

Different from tests/test_random_scenes.py (hypothesis strategies over a few shapes): here a
plain seeded generator walks :data:`sdflang.catalogue.ENTRIES` itself, so every entry (2D and
3D, primitives, operators incl. twist, deform, repeat, revolve, extrude, the smooth
combinators) is drawn with arguments of its parameters' types, nested a few levels deep.

For each scene the analysis's claims are checked against brute force on the float64 reference:

* the scene's L (1 for exact and bound fields): |f(p)| <= L d(p), the form the docs claim
  (|f(p) - f(q)| <= L |p - q| for q on the surface, q the nearest), except where L is said to
  hold only near a deform's surface (its guard box);
* the corrected field (what ``sceneSDF`` is with the default local correction), where the
  analysis calls it exact, bound or corrected: |f_corrected(p)| <= d(p);
* the bounding box: every surface point found lies in it.

d(p) is bounded from above by the distance to surface points found by brute force (sign changes
of the field on a grid, bisected: every such point is on the surface), so a violation is a real
refutation. Scenes the analysis disclaims (a warning that a bound is not guaranteed somewhere)
are skipped for the claims that warning covers. Besides plain draws, motifs put the rules'
corner cases in (a repeat of a thin shape turned by a huge angle, a deform of a shape moved far
away): on the main before issue 19's fixes, scenes 185, 189, 209, 215 and 233 of the default
draw are refuted. Sized to run in CI in well under a minute (240 scenes); set
``SDFLANG_GRAMMAR_SCENES`` to draw more.
"""

from __future__ import annotations

import math
import os
import random

import numpy as np
import pytest

import sdflang
from sdflang import catalogue as cat
from sdflang import reference
from sdflang.diagnostics import CompileError

from analysis_truth import surface

SCENES = int(os.environ.get("SDFLANG_GRAMMAR_SCENES", "240"))
MAX_DEPTH = 3
WINDOW = 1.0
LIMIT = 10.0

MAPS = {
    2: ["(x, y + 0.15 * sin(5 * x))", "(x * (1 + 0.4 * y), y)", "(x + 0.3 * y, y)", "(1.5 * x, y)",
        "(x * cos(y) - y * sin(y) * 0.3, y)", "(x, y + 0.1 * time)"],
    3: ["(x, y + 0.1 * sin(10 * x), z)", "(x * (1 + 0.5 * y), y, z)", "(x + 0.2 * sin(4 * y), y, z + 0.2 * cos(4 * y))",
        "(x, 2 * y, z)", "(0.7 * x, 0.7 * y, 0.7 * z)", "(x + 0.3 * z, y, z)"],
}
WEIGHTS = {"repeat": 4.0, "deform": 3.0, "twist": 2.0, "rotate": 2.0, "rotXY": 2.0, "torus": 2.0}
ANGLES = ["pi / 2 * 1e15", "pi / 2", "pi", "0.3", "1.1", "-2", "pi * 1e17", "1e22", "3 * pi / 2", "0.4 * sin(time)"]


def _number(rng: random.Random, low: float, high: float) -> str:
    return f"{rng.uniform(low, high):.3f}"


def _vector(rng: random.Random, dim: int, low: float, high: float) -> str:
    return "(" + ", ".join(_number(rng, low, high) for _ in range(dim)) + ")"


def _argument(rng: random.Random, entry: cat.Entry, param: cat.Param, depth: int) -> str:
    name, kind = param.name, param.type
    if param.is_shape:
        dim = cat.SHAPE_TYPES[kind]
        if kind in cat.VARIADIC_TYPES:
            count = rng.randint(max(param.minimum_count, 2), 3)
            return ", ".join(scene(rng, dim, depth - 1) for _ in range(count))
        return scene(rng, dim, depth - 1)
    if kind in cat.MAP_TYPES:
        return rng.choice(MAPS[cat.MAP_TYPES[kind]])
    if param.angle:
        return rng.choice(ANGLES)
    if param.constraint in cat.WHOLE_CONSTRAINTS:
        least = cat.WHOLE_CONSTRAINTS[param.constraint]
        if kind in (cat.SIZE2, cat.SIZE3) and rng.random() < 0.5:
            return "(" + ", ".join(str(rng.randint(least, 4)) for _ in range(2 if kind == cat.SIZE2 else 3)) + ")"
        return str(rng.randint(least, 7))
    if kind in (cat.VEC2, cat.VEC3):
        dim = 2 if kind == cat.VEC2 else 3
        if param.constraint == cat.NONZERO:
            return _vector(rng, dim, -1.0, 1.0).replace("(0.000", "(0.300")
        if entry.name == "translate":
            # Now and then far away (a deform's search must still find it).
            reach = 7.0 if rng.random() < 0.1 else 0.35
            return _vector(rng, dim, -reach, reach)
        return _vector(rng, dim, -0.3, 0.3)
    if kind in (cat.SIZE2, cat.SIZE3):
        dim = 2 if kind == cat.SIZE2 else 3
        return _number(rng, 0.05, 0.3) if rng.random() < 0.4 else _vector(rng, dim, 0.03, 0.3)
    # numbers, by what they are
    table = {
        ("repeat", "period"): (0.5, 1.2), ("scale", "k"): (0.6, 1.8), ("twist", "k"): (0.0, 6.0),
        ("inflate", "r"): (-0.04, 0.1), ("onion", "thickness"): (0.005, 0.04), ("revolve", "offset"): (-0.1, 0.35),
        ("torus", "major"): (0.05, 0.35), ("torus", "minor"): (0.03, 0.3), ("plane", "offset"): (-0.3, 0.3),
    }
    low, high = table.get((entry.name, name), (0.05, 0.3) if name != "k" else (0.03, 0.2))
    value = _number(rng, low, high)
    if entry.name == "scale" and rng.random() < 0.3:
        value = "-" + value
    return value


def _motif(rng: random.Random, dim: int, depth: int) -> str:
    """Compositions where the analysis's rules meet their corner cases: a repeat of a thin shape
    turned by a huge angle (quarter turn or not), a deform of a shape moved far away."""
    if rng.random() < 0.5:
        thin = "rect((0.3, 0.02))" if dim == 2 else "box((0.3, 0.02, 0.02))"
        turn = "rotate" if dim == 2 else rng.choice(["rotXY", "rotXZ", "rotYZ"])
        return f"repeat({turn}({thin}, {rng.choice(ANGLES)}), {_number(rng, 0.8, 1.2)})"
    offset = [rng.uniform(3.0, 7.0)] + [0.0] * (dim - 1)
    moved = f"translate({scene(rng, dim, min(depth - 2, 0))}, ({', '.join(f'{v:.3f}' for v in offset)}))"
    return f"deform({moved}, {rng.choice(MAPS[dim][:3])})"


def scene(rng: random.Random, dim: int, depth: int) -> str:
    """A random scene of the given dimension, at most ``depth`` operators deep."""
    if depth >= 2 and rng.random() < 0.15:
        return _motif(rng, dim, depth)
    choices = [e for e in cat.ENTRIES if e.dim == dim and (depth > 0 or e.kind == "primitive")]
    if depth > 0 and rng.random() < 0.3:
        choices = [e for e in choices if e.kind == "primitive"] or choices
    # The operators whose rules need derivations come up more often.
    weights = [WEIGHTS.get(e.name, 1.0) for e in choices]
    entry = rng.choices(choices, weights)[0]
    parts = []
    for param in entry.params:
        if not param.required and rng.random() < 0.4:
            continue
        text = _argument(rng, entry, param, depth)
        parts.append(f"{param.name}: {text}" if param.named_only else text)
    return f"{entry.name}({', '.join(parts)})"


def _window(lo: float, hi: float) -> tuple[float, float]:
    """One axis of the sampled window: the box's extent plus a margin, 2 * WINDOW long on a side
    that is infinite, never beyond LIMIT from the origin."""
    if not math.isfinite(lo) and not math.isfinite(hi):
        return -WINDOW, WINDOW
    if not math.isfinite(hi):
        lo = max(lo - 0.4, -LIMIT)
        return lo, min(lo + 2 * WINDOW, LIMIT)
    if not math.isfinite(lo):
        hi = min(hi + 0.4, LIMIT)
        return max(hi - 2 * WINDOW, -LIMIT), hi
    return max(lo - 0.4, -LIMIT), min(hi + 0.4, LIMIT)


def _disclaimed(analysis) -> bool:
    """Whether a warning says a bound is not guaranteed somewhere (the claim is not made there)."""
    words = ("not guaranteed", "holds only within")
    return any(any(w in d.message for w in words) for d in analysis.diagnostics)


def _check(text: str, seed: int) -> str | None:
    """None if every claim holds; else what was refuted."""
    try:
        result = sdflang.compile(text, target="sdf")
    except CompileError:
        return None  # a drawn argument the checker refuses (e.g. a degenerate mirror line)
    analysis = result.analysis
    root = analysis.scene.root
    dim = root.dim
    if _disclaimed(analysis):
        return None
    rng = np.random.default_rng(seed)
    time = float(rng.uniform(0.0, 3.0))
    # The window: around the scene's bounding box (where finite; at most 10 from the origin).
    box = analysis.bbox
    cells = 160 if dim == 2 else 44
    if box.is_empty:
        # Claimed to have no surface: look for one wherever the generator can put it.
        lo, hi = np.full(dim, -LIMIT), np.full(dim, LIMIT)
        cells = 500 if dim == 2 else 100
    else:
        lo, hi = np.array([_window(a, b) for a, b in zip(box.lo, box.hi)]).T
        if np.any(hi - lo < 0.5):
            return None
    truth = surface(root, lo, hi, cells=cells, time=time)
    if len(truth.cloud) == 0:
        return None  # no sign change in the window (an unsigned field, or nothing there)
    # The bounding box claims where the surface can be.
    slack = 1e-6 * (1.0 + np.abs(truth.cloud))
    outside = np.any((truth.cloud < np.array(box.lo) - slack) | (truth.cloud > np.array(box.hi) + slack), axis=1)
    if box.is_empty or outside.any():
        return f"the bounding box {box} misses the surface point {truth.cloud[np.argmax(outside)]}"
    margin = 0.1 * (hi - lo)
    points = rng.uniform(lo + margin, hi - margin, size=(1500, dim))
    d = truth.distance(points)
    lipschitz = analysis.lipschitz
    f = np.abs(reference.distance(root, points, time))
    # A deform's L holds within its guard box (the region near its surface); beyond it the
    # corrected field steps by the distance to that box instead: only the corrected claim is made.
    if math.isfinite(lipschitz) and not analysis.root.region_limited:
        excess = f - lipschitz * d * (1 + 1e-6) - 1e-7
        if np.any(excess > 0):
            i = int(np.argmax(excess))
            return (f"L = {lipschitz:.4g} refuted at {points[i]}: |f| = {f[i]:.6g}, "
                    f"a surface point at distance {d[i]:.6g} (ratio {f[i] / d[i] / lipschitz:.4g} L)")
    if analysis.sdf_exactness("auto") in ("exact", "bound", "corrected"):
        corrected = np.abs(reference.distance(root, points, time, corrections=analysis.corrections("auto")))
        excess = corrected - d * (1 + 1e-6) - 1e-7
        if np.any(excess > 0):
            i = int(np.argmax(excess))
            return (f"sceneSDF called {analysis.sdf_exactness('auto')} but |f| = {corrected[i]:.6g} at {points[i]}, "
                    f"a surface point at distance {d[i]:.6g}")
    return None


def drawn_scenes(count: int, seed: int = 19):
    rng = random.Random(seed)
    for index in range(count):
        dim = 3 if index % 3 else 2
        yield index, scene(rng, dim, rng.randint(1, MAX_DEPTH))


def test_the_grammar_reaches_every_entry():
    """Over the drawn scenes (and a longer run of the same generator) every entry appears. With
    about a hundred entries the seeded run covers them all by its 677th scene; 1,500 leaves room
    for entries to come."""
    names = set()
    for _, text in drawn_scenes(1500):
        names.update(e.name for e in cat.ENTRIES if e.name + "(" in text)
    assert names == {e.name for e in cat.ENTRIES}


@pytest.mark.parametrize("index, text", list(drawn_scenes(SCENES)))
def test_no_claim_of_the_analysis_is_refuted(index, text):
    problem = _check(text, seed=index)
    assert problem is None, f"{text}: {problem}"


def test_the_check_refutes_a_wrong_declaration():
    """The check has teeth: a test entry that wrongly declares the half ball mirror-symmetric in
    every axis makes the analysis call its repeat exact, and the brute force refutes it."""
    from sdflang import rules as R
    from test_rules import half_ball

    wrong = half_ball(symmetry=R.SYMMETRIC_AXES("wrongly declared symmetric in every axis"))
    with cat.registered(wrong):
        assert sdflang.compile("repeat(half_ball(0.3), 1)", target="sdf").analysis.exactness == "exact"
        problem = _check("repeat(half_ball(0.3), 1)", seed=0)
    assert problem is not None and "refuted" in problem
    right = half_ball()
    with cat.registered(right):
        assert _check("repeat(half_ball(0.3), 1)", seed=0) is None
