"""Random valid scenes built from the catalogue: each compiles, passes glslangValidator, its
``sceneSDF`` on real GL agrees with the float64 reference evaluator at random points, and the
complete shader (shadertoy target) renders at a small size with no NaN or Inf.

The strategy reads :data:`sdflang.catalogue.ENTRIES` (roles, parameter types and
constraints), so a new entry is exercised without touching this file. Scenes are
depth-limited, in 2D and 3D; numbers respect each parameter's constraint, and some
unconstrained numbers are animated (linear in time inside sin/cos, or plain time).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sdflang
from sdflang import catalogue as cat
from hard_render import render_frame
from sdflang import gl, reference, validate

MAX_DEPTH = 3
VECTOR_DIMS = {cat.VEC2: 2, cat.VEC3: 3}

PRIMITIVES = {dim: [e for e in cat.ENTRIES if e.kind == "primitive" and e.dim == dim] for dim in (2, 3)}
COMPOSITES = {dim: [e for e in cat.ENTRIES if e.kind != "primitive" and e.dim == dim] for dim in (2, 3)}


def _number(value: float) -> str:
    text = f"{value:.4g}"
    return f"({text})" if text.startswith("-") else text


@st.composite
def numbers(draw, constraint=None, animated=True):
    """The text of a number argument that satisfies ``constraint``."""
    if constraint == cat.NONNEG:
        return _number(draw(st.one_of(st.just(0.0), st.floats(0.0, 0.4))))
    if constraint == cat.POSITIVE:
        return _number(draw(st.floats(0.05, 0.5)))
    if constraint == cat.NONZERO:
        return _number(draw(st.floats(0.3, 2.0)) * draw(st.sampled_from([1.0, -1.0])))
    if constraint in cat.WHOLE_CONSTRAINTS:
        return str(draw(st.integers(cat.WHOLE_CONSTRAINTS[constraint], 7)))
    value = draw(st.floats(-0.5, 0.5))
    if animated and draw(st.integers(0, 4)) == 0:
        k = draw(st.sampled_from([1.0, 2.5, -3.0]))
        return draw(st.sampled_from([
            f"{_number(value)} * sin({_number(k)} * time + 0.5)",
            f"{_number(value)} + 0.1 * cos({_number(k)} * time)",
            f"{_number(value)} * time",
        ]))
    return _number(value)


@st.composite
def vectors(draw, dim, constraint=None):
    if constraint == cat.NONZERO:
        items = [draw(st.floats(-1.0, 1.0)) for _ in range(dim)]
        items[draw(st.integers(0, dim - 1))] = draw(st.floats(0.3, 1.0))
        return "(" + ", ".join(_number(v) for v in items) + ")"
    return "(" + ", ".join(draw(numbers(constraint, animated=False)) for _ in range(dim)) + ")"


@st.composite
def maps(draw, dim):
    """A deform map: the identity plus a bounded sine warp of one axis by another, or a scale."""
    axes = "xyz"[:dim]
    items = list(axes)
    warped, by = draw(st.permutations(range(dim)))[:2]
    amplitude, frequency = draw(st.floats(-0.15, 0.15)), draw(st.floats(1.0, 8.0))
    items[warped] = f"{axes[warped]} + {_number(amplitude)} * sin({_number(frequency)} * {axes[by]})"
    if draw(st.booleans()):
        axis = draw(st.integers(0, dim - 1))
        items[axis] = f"{_number(draw(st.floats(0.5, 2.0)))} * ({items[axis]})"
    return "(" + ", ".join(items) + ")"


@st.composite
def argument(draw, param: cat.Param, dim: int):
    kind = param.type
    if kind == cat.NUMBER:
        return draw(numbers(param.constraint))
    if kind in (cat.VEC2, cat.VEC3):
        return draw(vectors(2 if kind == cat.VEC2 else 3, param.constraint))
    if kind in (cat.SIZE2, cat.SIZE3):
        size_dim = 2 if kind == cat.SIZE2 else 3
        if draw(st.booleans()):
            return draw(numbers(param.constraint, animated=False))
        return draw(vectors(size_dim, param.constraint))
    if kind in (cat.MAP2, cat.MAP3):
        return draw(maps(cat.MAP_TYPES[kind]))
    raise AssertionError(f"no strategy for parameter type {kind}")


@st.composite
def shapes(draw, dim: int, depth: int = 0):
    """The text of a random valid shape of dimension ``dim``."""
    composite = depth < MAX_DEPTH and draw(st.integers(0, 2)) > 0
    entry = draw(st.sampled_from(COMPOSITES[dim] if composite else PRIMITIVES[dim]))
    texts: list[str] = []
    values: dict[str, str] = {}
    for param in entry.params:
        if param.type == cat.POINTS2:  # a polygon: points on a circle at increasing angles (a simple chain)
            count = draw(st.integers(param.minimum_count, 7))
            angles = sorted(draw(st.lists(st.floats(0.0, 6.2), min_size=count, max_size=count, unique=True)))
            radii = [draw(st.floats(0.1, 0.5)) for _ in range(count)]
            texts.extend(f"({_number(r * math.cos(a))}, {_number(r * math.sin(a))})" for a, r in zip(angles, radii))
        elif param.type in cat.VARIADIC_TYPES:
            count = draw(st.integers(max(2, param.minimum_count), 3))
            texts.extend(draw(shapes(cat.SHAPE_TYPES[param.type], depth + 1)) for _ in range(count))
        elif param.is_shape:
            texts.append(draw(shapes(cat.SHAPE_TYPES[param.type], depth + 1)))
        elif param.required or draw(st.booleans()):  # sometimes leave a defaulted argument out
            values[param.name] = draw(argument(param, dim))
            if any(d.second == param.name for d in entry.distinct):
                # Distinct points (line, mirror line): the second is the first moved off it.
                first = next(d.first for d in entry.distinct if d.second == param.name)
                offset = draw(vectors(VECTOR_DIMS[param.type], cat.NONZERO))
                values[param.name] = f"{values[first]} + {offset}"
            text = values[param.name]
            texts.append(f"{param.name}: {text}" if param.named_only or not param.required else text)
    return f"{entry.name}({', '.join(texts)})"


def _check_scene(text: str, seed: int, time: float) -> None:
    result = sdflang.compile(text, target="sdf", filename="random.sdf")
    validation = validate.validate_sdf(result.glsl, result.source_map)
    assert validation.ok, f"glslang rejected the GLSL of {text}:\n{validation.log}"
    dim = result.scene.dim
    points = np.random.default_rng(seed).uniform(-0.8, 0.8, (512, dim)).astype(np.float32).astype(np.float64)
    swizzle = "xy" if dim == 2 else "xyz"
    on_gl = gl.evaluate_points(result.glsl, f"sceneSDF(q.{swizzle})", points, time=time).astype(np.float64)
    assert np.all(np.isfinite(on_gl)), f"non-finite sceneSDF for {text}"
    # sceneSDF carries the analysis's local Lipschitz corrections; the reference applies the same.
    expected = reference.distance(result.scene, points, time=float(np.float32(time)),
                                  corrections=result.analysis.corrections())
    error = np.abs(on_gl - expected)
    # float32 against float64 through a few levels of composition: a relative error of a few
    # 1e-6 of the values involved, which stay within ~10 of the unit box for these parameters.
    allowed = 2e-5 + 2e-5 * np.abs(expected)
    worst = int(np.argmax(error - allowed))
    assert np.all(error <= allowed), (
        f"{text} at time {time}: sceneSDF {on_gl[worst]} vs reference {expected[worst]} at {points[worst].tolist()}"
    )


# 30 examples per dimension keep the file near 10 s; SDFLANG_RANDOM_EXAMPLES=400 hunts harder.
SETTINGS = settings(max_examples=int(os.environ.get("SDFLANG_RANDOM_EXAMPLES", "30")), deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
TIMES = st.sampled_from([0.0, 0.5, 3.7, -2.0, 1000.25])


@pytest.mark.parametrize("dim", [2, 3])
def test_random_scene_compiles_validates_and_matches_reference(dim):
    @SETTINGS
    @given(text=shapes(dim), seed=st.integers(0, 2**16), time=TIMES)
    def check(text, seed, time):
        _check_scene(text, seed, time)

    check()


RENDER_SETTINGS = settings(max_examples=max(1, int(os.environ.get("SDFLANG_RANDOM_EXAMPLES", "30")) // 3), deadline=None,
                           suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@pytest.mark.parametrize("dim", [2, 3])
def test_random_scene_renders_without_nan(dim):
    @RENDER_SETTINGS
    @given(text=shapes(dim), time=TIMES)
    def check(text, time):
        result = sdflang.compile(text, target="shadertoy", filename="random.sdf")
        assert validate.validate_shadertoy(result.glsl, result.source_map).ok, f"glslang rejected the shader of {text}"
        if dim == 2:
            outputs = {"color": gl.render_shadertoy(result.glsl, (32, 24), gl.ShadertoyInputs(time=time), float_output=True)}
        else:
            frame = render_frame(text, (32, 24), time=time)
            outputs = {"color": frame.color, "steps": frame.steps, "depth": frame.depth, "normal": frame.normal}
        for name, values in outputs.items():
            assert np.all(np.isfinite(values)), f"non-finite {name} rendering {text} at time {time}"

    check()


def test_strategy_reaches_every_entry():
    """Every catalogue entry is reachable: as a primitive leaf or a composite node."""
    reachable = {id(e) for dim in (2, 3) for e in PRIMITIVES[dim] + COMPOSITES[dim]}
    assert reachable == {id(e) for e in cat.ENTRIES}
