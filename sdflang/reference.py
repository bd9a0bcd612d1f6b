"""The float64 reference evaluator: the scene's distance (and material id) at points, in numpy.

It interprets the checked IR with the catalogue's reference implementations, so
it shares no code with the GLSL generator: tests compare the two to catch
generator bugs, and compare the reference with independent ground truth to catch
formula mistakes.
"""

from __future__ import annotations

import numpy as np

from .corrections import BoxedCorrection, GuardedCorrection, ScaledCorrection, TwistCorrection
from .expr import Vec, evaluate
from .scene import Material, Scene, SceneNode, ShapeNode


def _argument_values(node: ShapeNode, names, time: float) -> dict:
    prepared = dict(node.prepared)
    values = {}
    for name in names:
        value = prepared[name]
        if isinstance(value, Vec):
            values[name] = np.array([float(v) for v in value.evaluate(time)], dtype=np.float64)
        else:
            values[name] = float(evaluate(value, time))
    return values


def _evaluate(node: SceneNode, points: np.ndarray, time: float, with_ids: bool, corrections=None):
    """(distance, material id or None) at ``points`` of shape (N, dim)."""
    distance, ids = _evaluate_node(node, points, time, with_ids, corrections or {})
    correction = (corrections or {}).get(id(node))
    if isinstance(correction, ScaledCorrection):
        distance = distance * float(evaluate(correction.factor, time))
    elif isinstance(correction, GuardedCorrection):
        distance = _guarded(correction, distance, points, time)
    elif isinstance(correction, BoxedCorrection):
        distance = _boxed(correction, distance, points, time)
    elif isinstance(correction, TwistCorrection):
        distance = _twisted(correction, distance, points, time)
    elif correction is not None:
        raise TypeError(f"not a correction (sdflang.corrections): {correction!r}")
    return distance, ids


def _guarded(correction: GuardedCorrection, distance: np.ndarray, points: np.ndarray, time: float) -> np.ndarray:
    """Within the grown guard box the distance times the factor; outside, the distance to the box."""
    centre, half = correction.centre_half()
    q = np.abs(points - np.asarray(centre)) - np.asarray(half)
    outside = np.sqrt(np.sum(np.maximum(q, 0.0) ** 2, axis=-1))
    factor = float(np.asarray(evaluate(correction.factor, time)))
    return np.where(np.max(q, axis=-1) > correction.margin, np.sign(distance) * outside, distance * factor)


def _boxed(correction: BoxedCorrection, distance: np.ndarray, points: np.ndarray, time: float) -> np.ndarray:
    """The distance times the factor, never below the signed distance to the box."""
    centre, half = correction.centre_half()
    q = np.abs(points - np.asarray(centre)) - np.asarray(half)
    box = np.sqrt(np.sum(np.maximum(q, 0.0) ** 2, axis=-1)) + np.minimum(np.max(q, axis=-1), 0.0)
    factor = float(np.asarray(evaluate(correction.factor, time)))
    return np.maximum(distance * factor, box)


def twist_lipschitz(correction: TwistCorrection, distance: np.ndarray, points: np.ndarray, time: float,
                    ray: np.ndarray | None = None) -> np.ndarray:
    """The local Lipschitz bound of :class:`sdflang.corrections.TwistBound` at the points: sigma(k rho)
    in every direction, or where ``ray`` (unit directions, one a point, in the scene's coordinates)
    is given and the correction has a ray axis, the largest stretch along the ray,
    sqrt(1 + (s c)^2 + 2 s c sqrt(1 - c^2)) with s = k rho and c = |v . axis|."""
    rho = np.hypot(points[..., 0], points[..., 2])
    k = abs(float(np.asarray(evaluate(correction.bound.rate, time))))
    s = k * np.minimum(rho + np.abs(distance), np.maximum(rho, correction.bound.radius))
    bound = 0.5 * (s + np.sqrt(4.0 + s * s))
    if ray is not None and correction.ray_axis is not None:
        c = np.minimum(np.abs(ray @ np.asarray(correction.ray_axis, dtype=np.float64)), 1.0)
        bound = np.sqrt(1.0 + s * c * (s * c + 2.0 * np.sqrt(1.0 - c * c)))
    return bound


def _twisted(correction: TwistCorrection, distance: np.ndarray, points: np.ndarray, time: float) -> np.ndarray:
    """The distance over the twist's local bound in every direction, never below the signed distance to the box."""
    out = distance / twist_lipschitz(correction, distance, points, time)
    if correction.boxed:
        centre, half = correction.centre_half()
        q = np.abs(points - np.asarray(centre)) - np.asarray(half)
        out = np.maximum(out, np.sqrt(np.sum(np.maximum(q, 0.0) ** 2, axis=-1)) + np.minimum(np.max(q, axis=-1), 0.0))
    return out


def _evaluate_node(node: SceneNode, points: np.ndarray, time: float, with_ids: bool, corrections: dict):
    if isinstance(node, Material):
        distance, _ = _evaluate(node.shape, points, time, False, corrections)
        return distance, (np.full(distance.shape, float(node.material_id)) if with_ids else None)
    entry = node.entry
    if entry.is_primitive:
        mapping = entry.primitive_mapping(dict(node.prepared))
        distance = np.asarray(mapping.reference(points, **_argument_values(node, mapping.args, time)), dtype=np.float64)
        return distance, (np.zeros(distance.shape) if with_ids else None)
    if entry.combine is not None:
        mapping = entry.combine
        values = _argument_values(node, mapping.args, time)
        distance, ids = _evaluate(node.children[0], points, time, with_ids, corrections)
        for child in node.children[1:]:
            other, other_ids = _evaluate(child, points, time, with_ids, corrections)
            if with_ids:
                ids = np.where(entry.pick_first[1](distance, other), ids, other_ids)
            distance = mapping.reference(distance, other, **values)
        return distance, ids
    inner = points
    if entry.custom_point is not None:
        inner = entry.custom_point(dict(node.prepared), "").reference(points, time=time)
    elif entry.point is not None:
        inner = entry.point.reference(points, **_argument_values(node, entry.point.args, time))
    distance, ids = _evaluate(node.children[0], np.asarray(inner, dtype=np.float64), time, with_ids, corrections)
    if entry.distance is not None:
        distance = entry.distance.reference(distance, points, **_argument_values(node, entry.distance.args, time))
    return distance, ids


def distance(scene: Scene | SceneNode, points, time: float = 0.0, corrections: dict | None = None) -> np.ndarray:
    """The float64 signed distance of the scene at ``points`` (an (N, dim) array).

    ``corrections`` (``id(node)`` -> :data:`sdflang.corrections.Correction`, as for the GLSL
    generator) corrects those nodes' distances: the analysis's local correction
    (:meth:`sdflang.analysis.SceneAnalysis.corrections`).
    """
    root = scene.root if isinstance(scene, Scene) else scene
    points = np.atleast_2d(np.asarray(points, dtype=np.float64))
    if points.shape[-1] != root.dim:
        raise ValueError(f"points have {points.shape[-1]} coordinates, the scene is {root.dim}D")
    return _evaluate(root, points, time, False, corrections)[0]


def distance_and_id(scene: Scene | SceneNode, points, time: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Distance and material id at ``points``; the id is that of the closest part (0 when untagged)."""
    root = scene.root if isinstance(scene, Scene) else scene
    points = np.atleast_2d(np.asarray(points, dtype=np.float64))
    return _evaluate(root, points, time, True)
