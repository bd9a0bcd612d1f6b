"""The ``shadertoy`` target: one Image-tab shader with marcher, normals, lighting, shadows and materials.

The shader is assembled from templates (``templates/*.glsl.j2``), each rendered with
values folded at compile time, and only the parts the scene uses are written: no
shadow march without a shadow-casting light, no specular term without a specular
material, no material lookup for a single material, no texture code without textures,
no ``iMouse`` without an orbit camera. 2D scenes get the thesis's field view instead.
The parts a setting turns on or selects are effects (:mod:`sdflang.effects`, one module
and one template each); this module writes the frame around them: constants, the
scene's functions, the material lookup, ``shade()`` with one block per light, and
``mainImage`` with the camera.

Each part is a :class:`~sdflang.source_map.Chunk` that remembers the statement that
asked for it (the ``light`` for its lighting lines, ``marcher(...)`` for the march; the
scene expression where the part comes from a default), so that a GL compiler's error in
any output line maps back to a line of the .sdf file (:mod:`sdflang.source_map`). What
the analysis asks of the shader (step factor, local corrections) comes in a
:class:`~sdflang.march_plan.MarchPlan`, computed once per compile.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Optional

from .check_settings import scene_material_ids
from .emit_sdf import emit_scene_functions, scene_chunks
from .expr import glsl_float
from . import effects as shader_effects
from .effects import Frame, Surfaces, vec3_literal
from .effects import texture as texture_effect
from .march_plan import MarchPlan
from .options import value_of
from .output_name import output_name
from .params import uniform_chunks
from .scene import Scene
from .settings import POINT, Camera, Light, MaterialSpec, Settings
from .source import Span
from .source_map import Chunk, Generated, SpanMarks, assemble
from .template_loader import comment_safe, render
from .version import __version__

COMMENT_COLUMN = 52
COEFFICIENTS = ("ambient", "diffuse", "specular", "exponent")


# --- GLSL literals ------------------------------------------------------------------------


def _shown(values) -> str:
    return "(" + ", ".join(f"{v:g}" for v in values) + ")"


def _tag(span: Optional[Span], label: str) -> str:
    if span is None:
        return ""
    return f"  // {span.line}:{span.column} {label}"


# --- materials ------------------------------------------------------------------------------


def _look(material: MaterialSpec) -> tuple:
    """What a material looks like (its id, name and span aside): equal looks need no lookup."""
    return (material.color, material.ambient, material.diffuse, material.specular, material.exponent, material.texture)


def _surfaces(scene: Scene) -> Surfaces:
    settings: Settings = scene.settings
    ids = sorted(scene_material_ids(scene.root))
    materials = [settings.material(i) for i in ids]
    looks = {_look(m) for m in materials}
    fields = [name for name in COEFFICIENTS if len({getattr(m, name) for m in materials}) > 1]
    specular = any(m.specular > 0 for m in materials)
    if not specular and "exponent" in fields:
        fields.remove("exponent")
    if not specular and "specular" in fields:
        fields.remove("specular")
    return Surfaces(tuple(materials), len(looks) > 1, tuple(fields), specular)


def _base_color(material: MaterialSpec) -> str:
    color = vec3_literal(material.color)
    if material.texture is None:
        return color
    call = f"{texture_effect.function_name(material)}(p, n)"
    return call if material.color == (1.0, 1.0, 1.0) else f"{color} * {call}"


def _surface_value(material: MaterialSpec, surfaces: Surfaces) -> str:
    color = _base_color(material)
    if not surfaces.fields:
        return color
    values = ", ".join(glsl_float(getattr(material, name)) for name in surfaces.fields)
    return f"Surface({color}, {values})"


def _materials_chunk(surfaces: Surfaces, default_span: Span) -> Chunk:
    marks = SpanMarks()  # each stated material's case line maps to its statement
    cases = []
    for material in surfaces.materials:
        label = f"material '{material.name}'" if material.name else f"material {material.material_id}"
        if material.span is None:
            label = f"palette colour of id {material.material_id}"
        tag = _tag(material.span, label) + marks(material.span) if material.span else f"  // {label}"
        cases.append(dict(id=material.material_id, value=_surface_value(material, surfaces), tag=tag))
    text = render("materials.glsl.j2", fields=surfaces.fields, cases=cases,
                  type="Surface" if surfaces.fields else "vec3")
    stated = [m.span for m in surfaces.materials if m.span is not None]
    return Chunk.marked(text, stated[0] if stated else default_span, marks)


# --- lights -----------------------------------------------------------------------------------


def _light_chunk(index: int, light: Light, frame: Frame, effects) -> Chunk:
    surfaces = frame.surfaces
    rgb = tuple(c * light.intensity for c in light.color)
    if light.kind == POINT:
        description = f"light {index}: point at {_shown(light.vector)}"
    else:
        description = f"light {index}: directional, towards {_shown(light.vector)}"
    if light.shadow != "none":
        description += f", {light.shadow} shadow"
    if surfaces.specular and not light.specular:
        description += ", no specular term"
    if light.span is not None:
        description += f" ({light.span.line}:{light.span.column})"
    else:
        description += " (the default light)"

    # The effects' lines: factors of the contribution (a shadow's lit) first, then terms beside diffuse.
    factor_lines = [part for effect in effects for part in effect.light_factors(frame, light)]
    term_lines = [part for effect in effects for part in effect.light_terms(frame, light)]
    diffuse = surfaces.coefficient("diffuse")
    terms = ["diffuse" if diffuse == "1.0" else f"{diffuse} * diffuse"] + [part.name for part in term_lines]
    factors = [] if rgb == (1.0, 1.0, 1.0) else [vec3_literal(rgb)]
    sum_text = " + ".join(terms)
    factors.append(f"({sum_text})" if len(terms) > 1 else sum_text)
    factors += [part.name for part in factor_lines]
    contribution = " * ".join(factors)
    if light.kind == POINT and light.attenuated:
        kc, kl, kq = light.attenuation
        parts = [glsl_float(kc)] if kc else []
        if kl:
            parts.append("dist" if kl == 1.0 else f"{glsl_float(kl)} * dist")
        if kq:
            parts.append("dist * dist" if kq == 1.0 else f"{glsl_float(kq)} * dist * dist")
        contribution += f" / ({' + '.join(parts)})"
    text = render(
        "light.glsl.j2",
        description=description,
        point=light.kind == POINT,
        needs_distance=light.attenuated,
        position=vec3_literal(light.vector),
        direction=vec3_literal(light.vector),
        lines=[part.line for part in factor_lines + term_lines],
        contribution=contribution,
    )
    return Chunk(text, light.span or frame.default_span)


# --- camera ---------------------------------------------------------------------------------


def _normalize(v):
    length = math.sqrt(sum(c * c for c in v))
    return tuple(c / length for c in v)


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def camera_basis(eye, target):
    """(right, up, forward) of a camera at ``eye`` looking at ``target`` (world up +Y, or +Z looking straight up/down)."""
    forward = _normalize(tuple(t - e for t, e in zip(target, eye)))
    world_up = (0.0, 1.0, 0.0) if abs(forward[1]) < 0.999 else (0.0, 0.0, 1.0)
    right = _normalize(_cross(world_up, forward))
    up = _cross(forward, right)
    return right, up, forward


def _camera_lines(camera: Camera) -> list[str]:
    if camera.is_thesis:
        return [
            "vec3 ro = vec3(0.0, 0.0, -1.0);                   // the thesis's camera: the eye at z = -1,",
            "vec3 rd = normalize(vec3(uv, 0.0) - ro);          // the screen on the plane z = 0",
        ]
    focal = glsl_float(camera.focal)
    if not camera.orbit:
        right, up, forward = camera_basis(camera.eye, camera.target)
        return [
            f"vec3 ro = {vec3_literal(camera.eye)};",
            f"mat3 view = mat3({vec3_literal(right)}, {vec3_literal(up)}, {vec3_literal(forward)});",
            f"vec3 rd = normalize(view * vec3(uv, {focal}));   // fov {camera.fov:g} degrees",
        ]
    offset = tuple(e - t for e, t in zip(camera.eye, camera.target))
    radius = math.sqrt(sum(c * c for c in offset))
    pitch = math.asin(max(-1.0, min(1.0, offset[1] / radius)))
    yaw = math.atan2(offset[0], -offset[2])
    target = vec3_literal(camera.target)
    return [
        "// Orbit: dragging the mouse turns the eye around the target (before any click, the stated eye).",
        "vec2 drag = iMouse.xy == vec2(0.0) ? vec2(0.0) : iMouse.xy / iResolution.xy - 0.5;",
        f"float yaw = {glsl_float(yaw)} - 6.283185 * drag.x;",
        f"float pitch = clamp({glsl_float(pitch)} - 3.141593 * drag.y, -1.5, 1.5);",
        f"vec3 target = {target};",
        f"vec3 ro = target + {glsl_float(radius)} * vec3(cos(pitch) * sin(yaw), sin(pitch), -cos(pitch) * cos(yaw));",
        "vec3 forward = normalize(target - ro);",
        "vec3 right = normalize(cross(vec3(0.0, 1.0, 0.0), forward));",
        f"vec3 rd = normalize(mat3(right, cross(forward, right), forward) * vec3(uv, {focal}));",
    ]


# --- the whole shader -------------------------------------------------------------------------


def _constants(scene: Scene, plan: MarchPlan) -> list[str]:
    marcher = scene.settings.marcher
    rows = [
        (f"const int STEPS = {marcher.steps};", "the marcher's step limit"),
        (f"const float EPSILON = {glsl_float(marcher.epsilon)};", "hit tolerance at distance 1; it grows with distance"),
        (f"const float FAR = {glsl_float(marcher.far)};", "the far plane"),
    ]
    if plan.hit_scale != 1.0:
        rows.append((f"const float HIT_SCALE = {glsl_float(plan.hit_scale)};",
                     "the hit tolerance on the corrected field is 1/L of the true field's"))
    footprint = value_of(marcher, "footprint")
    if footprint > 0.0:
        focal = 1.0 if scene.settings.camera.is_thesis else scene.settings.camera.focal
        rows.append((f"const float FOOTPRINT = {glsl_float(footprint / focal)};",
                     "hit where |d| < FOOTPRINT * t / min(iResolution.xy): that share of a pixel"))
    if plan.relax != 1.0:
        rows.append((f"const float RELAX = {glsl_float(plan.relax)};", "over-relaxation omega of the march (Keinert)"))
    if plan.step_factor != 1.0:
        rows.append((f"const float STEP_FACTOR = {glsl_float(plan.step_factor)};", "t += STEP_FACTOR * d (thesis 6)"))
    width = max(len(code) for code, _ in rows) + 1
    return [f"{code.ljust(width)}// {comment}" for code, comment in rows]


def _tolerance(scene: Scene, plan: MarchPlan) -> str:
    """The primary hit test's tolerance (a, b) on the true field: a hit where |d| < max(a, b t) (the
    corrected field's d times HIT_SCALE; see the marcher's template)."""
    if value_of(scene.settings.marcher, "footprint") > 0.0:
        return "FOOTPRINT / min(iResolution.x, iResolution.y) * vec2(1e-4, 1.0)"
    return "vec2(EPSILON)"


def generate_shadertoy(scene: Scene, plan: MarchPlan, view: Optional[str] = None) -> Generated:
    """The ``shadertoy`` target (see the module's docstring); ``plan`` from
    :func:`sdflang.march_plan.plan_shadertoy`.

    ``view`` (a name of :data:`sdflang.views.VIEWS`) adds the debug views, selected by
    ``#define SDF_VIEW n`` with ``view`` as the default, so that they work on Shadertoy too.
    """
    settings = scene.settings
    default_span = scene.root.span
    chunks: list[Chunk] = []
    banner_name = comment_safe(output_name(scene.source.filename))  # no absolute path (output_name)
    if scene.dim == 2:
        if view not in (None, "color"):
            raise ValueError("the debug views are for 3D scenes; a 2D scene is drawn as its field view")
        # The field view draws the field itself, uncorrected: nothing is marched, and the
        # thesis's figures (5.15) show an inexact field as it is.
        helpers, functions = emit_scene_functions(scene, corrections=plan.corrections)
        chunks.append(Chunk(render("shadertoy.glsl.j2", version=__version__, filename=banner_name,
                                   summary="the 2D distance field view", uses_time=scene.uses_time, channels=""), None))
        chunks.extend(uniform_chunks(scene.params, scene.params_vary))
        chunks.extend(scene_chunks(helpers, functions))
        chunks.append(Chunk(render("field2d.glsl.j2"), default_span))
        return assemble(chunks)

    surfaces = _surfaces(scene)
    step = "d" if plan.step_factor == 1.0 else "STEP_FACTOR * d"
    frame = Frame(scene, surfaces, step, view, default_span, bounds=plan.bounds,
                  tolerance=_tolerance(scene, plan), hit_scale=plan.hit_scale != 1.0, relax=plan.relax != 1.0)
    effects = [effect for effect in shader_effects.EFFECTS if effect.used(frame)]
    frame = replace(frame, used=frozenset(effect.name for effect in effects))
    textured = texture_effect.textured(frame)
    channels = sorted({c for m in textured for c in m.texture.channels})
    marcher_span = settings.marcher.span or default_span

    summary = ", ".join(["sphere tracing, Phong lighting", *dict.fromkeys(e.summary for e in effects if e.summary)])
    chunks.append(Chunk(render("shadertoy.glsl.j2", version=__version__, filename=banner_name,
                               summary=summary, uses_time=scene.uses_time,
                               channels=", ".join(f"iChannel{c}" for c in channels)), None))
    chunks.extend(uniform_chunks(scene.params, scene.params_vary))
    chunks.append(Chunk(render("constants.glsl.j2", lines=_constants(scene, plan)), marcher_span))
    helpers, functions = emit_scene_functions(scene, with_material=surfaces.lookup, corrections=plan.corrections)
    chunks.extend(scene_chunks(helpers, functions))
    for effect in effects:
        chunks.extend(effect.functions(frame))
    if surfaces.lookup:
        chunks.append(_materials_chunk(surfaces, default_span))

    prologue = []
    if surfaces.lookup:
        kind = "Surface" if surfaces.fields else "vec3"
        variable = "s" if surfaces.fields else "base"
        prologue.append(f"{kind} {variable} = sceneSurface(sceneMaterial(p), p, n);  // the id, once, at the hit")
        base = "s.color" if surfaces.fields else "base"
    else:
        base = _base_color(surfaces.materials[0])
    prologue += [line for effect in effects for line in effect.prologue(frame)]
    first_material_span = next((m.span for m in surfaces.materials if m.span is not None), default_span)
    chunks.append(Chunk(render("shade_begin.glsl.j2", prologue=list(dict.fromkeys(prologue)),
                               ambient=surfaces.coefficient("ambient"), specular="specular" in frame.used),
                        first_material_span))
    for index, light in enumerate(settings.lights, start=1):
        chunks.append(_light_chunk(index, light, frame, effects))
    chunks.append(Chunk(render("shade_end.glsl.j2", base=base), first_material_span))
    view_id = "sceneMaterial(p)" if surfaces.lookup else glsl_float(float(surfaces.materials[0].material_id))
    chunks.append(Chunk(render("image3d.glsl.j2", camera=_camera_lines(settings.camera),
                               background=vec3_literal(settings.marcher.background), views="views" in frame.used,
                               view_id=view_id, after_shade=[line for e in effects for line in e.after_shade(frame)]),
                        settings.camera.span or default_span))
    return assemble(chunks)

