"""A warning where the camera's eye is inside the solid.

Every ray then starts inside the scene's solid, and the marcher draws what it finds behind the
eye as background: the picture shows nothing but the background, and no other diagnostic says
why. The usual cause is a floor written with the wrong sign, ``plane((0, 1, 0), 0.3)``, whose
solid is y <= 0.3, the side behind its normal: an eye at y = 0 is inside it.

The eye is tested only where it is one point: a stated or default eye that does not move and
no orbit camera. The field is the float64 reference at time 0 (Shadertoy's first frame and
``render``'s default), so a scene that moves says so.
"""

from __future__ import annotations

import numpy as np

from . import ray_bounds, reference
from .diagnostics import Diagnostic
from .expr import Const, Vec
from .scene import Material, SceneNode, ShapeNode


def camera_warnings(analysis) -> tuple[Diagnostic, ...]:
    """The warning of the analysed scene (:class:`sdflang.analysis.SceneAnalysis`), if any."""
    scene = analysis.scene
    if scene.dim != 3:
        return ()
    camera = scene.settings.camera
    if camera.orbit or any(name == "eye" for name, _ in camera.motion):
        return ()
    eye = np.array([camera.eye], dtype=np.float64)
    if not ray_bounds.inside(ray_bounds.scene_bounds(analysis), eye)[0]:
        return ()  # outside every region that holds the solid: no need to evaluate a large scene there
    inside = float(reference.distance(scene, eye, time=0.0)[0])
    if not inside < 0.0:
        return ()
    holder = _operand_holding(scene.root, eye)
    shown = "(" + ", ".join(f"{v:g}" for v in camera.eye) + ")"
    whose = "the camera's eye" if camera.span is not None else "the default camera's eye"
    message = (f"{whose} {shown} is inside the solid (distance {inside:.3g} there"
               + (" at time 0" if scene.uses_time else "") + "): every ray starts inside it, and the picture "
               "shows only the background")
    if holder is not None and holder is not scene.root:
        message += "; the eye is inside this part"
    message += _plane_hint(holder, eye)
    return (Diagnostic("warning", message, (holder or scene.root).span),)


def _operand_holding(root: SceneNode, eye: np.ndarray):
    """The operand of the scene's top-level union that the eye is inside (the first), else None."""
    node = root.shape if isinstance(root, Material) else root
    if not (isinstance(node, ShapeNode) and node.entry.name == "union"):
        return root
    for child in node.children:
        if float(reference.distance(child, eye, time=0.0)[0]) < 0.0:
            return child
    return None


def _plane_hint(node, eye: np.ndarray) -> str:
    """For a plane that holds the eye: which side its solid is, and the offset that puts it below."""
    plane = node.shape if isinstance(node, Material) else node
    if not (isinstance(plane, ShapeNode) and plane.entry.name == "plane" and plane.entry.dim == 3):
        return ""
    prepared = dict(plane.prepared)
    normal, offset = prepared["normal"], prepared["offset"]
    if not (isinstance(normal, Vec) and normal.is_constant and isinstance(offset, Const)):
        return ""
    height = float(np.dot(np.array(normal.values()), eye[0]))
    offset = offset.value
    hint = (f": a plane's solid is the side behind its normal, dot(p, normal) <= offset ({offset:g}), "
            f"and the eye is at {height:g}")
    if -offset < height:
        hint += f"; for a floor under the eye write the offset {-offset:g}"
    return hint
