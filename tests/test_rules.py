"""Analysis rules declared on each catalogue entry (sdflang/rules.py): complete, checked at load,
and enough to add a primitive by adding one entry.

Numbers are checked against brute force on the float64 reference (tests/analysis_truth.py: the
surface as the field's sampled sign changes, bisected), never against the rule's own formula.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import sdflang
from sdflang import catalogue as cat
from sdflang import reference
from sdflang import rules as R
from sdflang.catalogue import NUMBER, Entry, GlslFunction, Mapping, Param

from analysis_truth import surface


def analysed(text: str):
    return sdflang.compile(text, target="sdf").analysis


def test_every_entry_declares_five_rule_objects_that_fit_it():
    for entry in cat.ENTRIES:
        R.check_entry(entry)
        for slot, rule in entry.rules.slots():
            assert isinstance(rule.rule_kind, R.RuleKind) and rule.rule_kind.slot == slot, (entry.name, slot)
            assert callable(rule.implementation)


# --- a throwaway primitive: the upper half of a ball (y >= 0), symmetric in x and z only ---------


def _half_ball_reference(p, r):
    rho = np.sqrt(p[..., 0] ** 2 + p[..., 2] ** 2)
    y = p[..., 1]
    upper = np.maximum(np.sqrt(rho * rho + y * y) - r, -y)
    lower = np.where(rho <= r, -y, np.sqrt((rho - r) ** 2 + y * y))
    return np.where(y >= 0, upper, lower)


_HALF_BALL_GLSL = GlslFunction("sdHalfBall", """// The half y >= 0 of a ball of radius r at the origin. Exact.
float sdHalfBall(vec3 p, float r) {
    float rho = length(p.xz);
    if (p.y >= 0.0) return max(length(vec2(rho, p.y)) - r, -p.y);
    return rho <= r ? -p.y : length(vec2(rho - r, p.y));
}""")


def half_ball(symmetry: R.Rule | None = None, **changes) -> Entry:
    entry = Entry(
        "half_ball", 3, "primitive",
        (Param("r", NUMBER, "radius", constraint=cat.NONNEG),),
        "The half y >= 0 of a ball of radius r (a test entry).",
        "half_ball(0.3)",
        rules=R.Rules(
            R.EXACT_BY_FORMULA("the distance to the cap above, to the flat face below"),
            R.ONE_LIPSCHITZ("an exact distance changes by at most the distance moved"),
            R.BALL_BOX("inside the ball of radius r"),
            R.NO_ANCHOR("a primitive reads no operand"),
            symmetry or R.SYMMETRIC_AXES("a function of |p.xz| and y: symmetric in x and z", 0, 2),
        ),
        primitive=Mapping(_HALF_BALL_GLSL, _half_ball_reference, ("r",)),
    )
    return dataclasses.replace(entry, **changes)


def _refuting_ratio(scene_text: str, lo, hi, seed: int) -> tuple[float, float]:
    """(claimed L, largest sampled |f(p)| / d(p) over L): d from the brute-force surface."""
    result = analysed(scene_text)
    root = result.scene.root
    truth = surface(root, np.array(lo), np.array(hi), cells=72)
    rng = np.random.default_rng(seed)
    points = rng.uniform(lo, hi, size=(4000, 3))
    d = truth.distance(points)
    f = np.abs(reference.distance(root, points))
    keep = truth.trusted(points, d) & (d > 1e-3)
    return result.lipschitz, float(np.max(f[keep] / d[keep]) / result.lipschitz)


def test_a_new_asymmetric_primitive_is_one_entry_and_repeat_gives_it_l_above_one():
    entry = half_ball()
    with cat.registered(entry):
        assert cat.variants("half_ball") == (entry,)
        # The whole compiler takes it: checker, analysis, GLSL, reference.
        glsl = sdflang.compile("repeat(half_ball(0.3), 1)", target="sdf").glsl
        assert "float sdHalfBall(vec3 p, float r)" in glsl and "pRepeat3" in glsl
        alone = analysed("half_ball(0.3)")
        assert (alone.root.inside, alone.root.outside, alone.lipschitz) == ("exact", "exact", 1.0)
        repeated = analysed("repeat(half_ball(0.3), 1)")
        # Symmetric in x and z, not in y: a neighbouring copy (below) can be nearer.
        assert repeated.exactness == "overestimate"
        assert repeated.lipschitz == pytest.approx((0.5 + 0.3) / (0.5 - 0.3), rel=1e-6)
        # The claim holds on the float64 reference, and is needed (the raw field overestimates).
        L, ratio = _refuting_ratio("repeat(half_ball(0.3), 1)", (-0.9, -0.9, -0.9), (0.9, 0.9, 0.9), seed=1)
        assert ratio <= 1.0 + 1e-6, (L, ratio)
        assert ratio * L > 1.05
    assert "half_ball" not in cat.CATALOGUE and entry not in cat.ENTRIES


def test_the_same_shape_from_sphere_and_plane_agrees():
    # intersect(sphere, plane(-y)) is the half ball: its structural symmetry gives the same L.
    built = analysed("repeat(intersect(sphere(0.3), plane((0, -1, 0))), 1)")
    entry = half_ball()
    with cat.registered(entry):
        declared = analysed("repeat(half_ball(0.3), 1)")
    assert built.lipschitz == pytest.approx(declared.lipschitz)


@pytest.mark.parametrize("change, words", [
    ({"rules": None}, "no analysis rules"),
    ({"rules": "ball"}, "no analysis rules"),
])
def test_an_entry_without_rules_is_refused_naming_it(change, words):
    with pytest.raises(R.CatalogueError, match=rf"catalogue entry 'half_ball' \(3D primitive, half_ball\(r\)\): {words}"):
        cat.register(half_ball(**change))
    assert "half_ball" not in cat.CATALOGUE


def _with_rule(slot: str, rule) -> Entry:
    entry = half_ball()
    return dataclasses.replace(entry, rules=dataclasses.replace(entry.rules, **{slot: rule}))


@pytest.mark.parametrize("slot, rule, words", [
    ("symmetry", None, "its symmetry rule is None, not a rule of sdflang.rules"),
    ("bbox", "ball", "its bbox rule is 'ball', not a rule of sdflang.rules"),
    ("bbox", R.SYMMETRIC_AXES("a symmetry where a box belongs"), "its bbox rule 'axes' is a symmetry rule"),
    ("exactness", R.KEEP_CLASS("the operand's class, but there is none"), "is for entries with one shape operand"),
    ("bbox", R.BOX_BOX("reads a half_size the entry lacks"), "reads the parameter\\(s\\) half_size"),
    ("symmetry", R.SYMMETRIC_AXES("axis 5 of a 3D shape", 5), "needs axes of 3D"),
    ("anchor", R.RuleKind("made_up", "anchor", lambda *a: None)("a kind outside the vocabulary"),
     "is not one of sdflang.rules.KINDS"),
])
def test_a_missing_wrong_or_unknown_rule_is_refused_naming_the_entry(slot, rule, words):
    with pytest.raises(R.CatalogueError, match=r"catalogue entry 'half_ball' .*" + words):
        cat.register(_with_rule(slot, rule))
    assert "half_ball" not in cat.CATALOGUE


def test_loading_checks_every_entry():
    # The module adds its entries with _add, which checks each one: a bad entry stops the import.
    before = list(cat.ENTRIES)
    with pytest.raises(R.CatalogueError, match="catalogue entry 'half_ball'.*its symmetry rule is None"):
        cat._add(_with_rule("symmetry", None))
    assert cat.ENTRIES == before


# --- stated conditions of the rules (issue 19, finding 6) -------------------------------------------


@pytest.mark.parametrize("text, inside, outside", [
    ("torus(0.3, 0.1)", "exact", "exact"),
    ("torus(0.3, 0.3)", "exact", "exact"),
    ("torus(0.1, 0.3)", "bound", "exact"),
    ("invert(torus(0.1, 0.3))", "exact", "bound"),
    ("torus(0.3, 0.1 + 0.3 * sin(time))", "bound", "exact"),
])
def test_torus_is_exact_inside_only_when_minor_is_at_most_major(text, inside, outside):
    result = analysed(text)
    assert (result.root.inside, result.root.outside) == (inside, outside)


def test_torus_minor_above_major_depth_at_the_origin():
    # The claim checked against the reference: at the origin |f| = 0.2, the depth is
    # sqrt(0.3^2 - 0.1^2) = 0.283 (the nearest point of the surface is on the Y axis).
    result = analysed("torus(0.1, 0.3)")
    f = reference.distance(result.scene.root, np.zeros((1, 3)))[0]
    assert f == pytest.approx(-0.2)
    assert abs(f) < np.sqrt(0.3 ** 2 - 0.1 ** 2) - 1e-3 and result.root.inside == "bound"


PRIMITIVE_SAMPLES = [
    "circle(0.3)", "rect((0.3, 0.1))", "triangle((-0.3, -0.2), (0.3, -0.2), (0, 0.3))",
    "sphere(0.3)", "box((0.3, 0.2, 0.1))", "capsule((0, -0.2, 0), (0.1, 0.2, 0), 0.1)",
    "torus(0.3, 0.1)", "torus(0.1, 0.3)", "torus(0.2, 0.2)", "torus(0.05, 0.4)", "torus(0, 0.3)",
    "cylinder(0.2, 0.3)", "inflate(box(0.2), 0.1)", "inflate(box(0.2), -0.05)", "onion(sphere(0.3), 0.05)",
    "revolve(rect((0.1, 0.2)), 0.2)", "revolve(translate(circle(0.2), (0.1, 0)), 0.05)",
    "extrude(circle(0.2), 0.2)", "subtract(box(0.3), sphere(0.35))", "invert(torus(0.1, 0.3))",
]


@pytest.mark.parametrize("text", PRIMITIVE_SAMPLES)
def test_every_exact_claim_holds_on_both_sides(text):
    """Where the analysis says exact (inside or outside), |f| equals the brute-force distance up to
    the surface cloud's gap: a stated condition the analysis does not check shows up here."""
    result = analysed(text)
    root = result.scene.root
    dim = root.dim
    lo, hi = np.full(dim, -0.8), np.full(dim, 0.8)
    truth = surface(root, lo, hi, cells=160 if dim == 2 else 64)
    rng = np.random.default_rng(7)
    points = rng.uniform(-0.6, 0.6, size=(3000, dim))
    d = truth.distance(points)
    f = reference.distance(root, points)
    keep = truth.trusted(points, d)
    for side, mask, claim in (("inside", f < 0, result.root.inside), ("outside", f > 0, result.root.outside)):
        chosen = keep & mask
        assert np.all(np.abs(f[chosen]) <= d[chosen] + 1e-9), (text, side)
        if claim == "exact":
            assert np.all(np.abs(f[chosen]) >= d[chosen] - 1.5 * truth.gap), (text, side)


# --- angles judged by their cos and sin (finding 7) --------------------------------------------------


@pytest.mark.parametrize("text", [
    "repeat(rotate(rect((0.4, 0.02)), pi * 1e17), 1)",
    "repeat(rotXY(box((0.4, 0.02, 0.02)), pi / 2 * 1e15), 1)",
    "repeat(rotXZ(box((0.4, 0.02, 0.02)), 1e22), 1)",
    "repeat(rotYZ(translate(box((0.02, 0.3, 0.02)), (0, 0.1, 0)), pi * 1e16), 1)",
])
def test_huge_angles_are_not_taken_for_quarter_turns(text):
    result = analysed(text)
    root = result.scene.root
    rotation = root.children[0]
    turns = R.quarter_turns(rotation.prepared_argument("angle").value)
    if turns is None:
        assert result.exactness == "overestimate" and result.lipschitz > 1.0
    # Either way the claim is not refuted by brute force on the reference.
    lo, hi = np.full(root.dim, -0.9), np.full(root.dim, 0.9)
    truth = surface(root, lo, hi, cells=240 if root.dim == 2 else 64)
    rng = np.random.default_rng(3)
    points = rng.uniform(-0.7, 0.7, size=(4000, root.dim))
    d = truth.distance(points)
    keep = truth.trusted(points, d) & (d > 1e-3)
    f = np.abs(reference.distance(root, points))
    assert np.max(f[keep] / d[keep]) <= result.lipschitz * (1 + 1e-6)


@pytest.mark.parametrize("angle, turns", [
    (0.0, 0), (np.pi / 2, 1), (np.pi, 2), (-np.pi / 2, 3), (3 * np.pi / 2, 3), (2 * np.pi * 3, 0),
    (np.pi * 1e17, None), (np.pi / 2 * 1e15, None), (1e30, None), (0.3, None),
])
def test_quarter_turns_by_cos_and_sin(angle, turns):
    assert R.quarter_turns(angle) == turns
