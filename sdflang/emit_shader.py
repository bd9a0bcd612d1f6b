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
from .options import value_of
from .emit_sdf import SdfEmitter, emit_scene_functions, emit_shader_functions, scene_chunks
from .catalogue import expression_helpers
from .expr import Vec, glsl_float, to_glsl, vec_glsl
from . import effects as shader_effects
from .effects import Frame, Surfaces, vec3_literal
from .effects import ambient_occlusion as ao_effect
from .effects import antialias as antialias_effect
from .effects import pattern as pattern_effect
from .effects import texture as texture_effect
from .march_plan import MarchPlan
from .options import value_of
from .output_name import output_name
from .params import uniform_chunks
from .scene import Scene
from .settings import MODERN_LIGHTS, POINT, Camera, Light, MaterialSpec, Settings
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
    return (material.color, material.ambient, material.diffuse, material.specular, material.exponent, material.texture,
            material.motion, material.extra)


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
    if specular and not settings.look.thesis and len({_specular_color(m) for m in materials if m.specular > 0}) > 1:
        fields += list(SPECULAR_COLOR_FIELDS)  # the highlights' colour differs: three fields of the Surface
    return Surfaces(tuple(materials), len(looks) > 1, tuple(fields), specular)


SPECULAR_COLOR_FIELDS = ("specular_r", "specular_g", "specular_b")


def _specular_color(material: MaterialSpec) -> tuple:
    return tuple(value_of(material, "specular_color"))


def _coefficient(material: MaterialSpec, name: str) -> float:
    """A Surface field's value: a Phong coefficient, or a component of the highlights' colour."""
    if name in SPECULAR_COLOR_FIELDS:
        return _specular_color(material)[SPECULAR_COLOR_FIELDS.index(name)]
    return getattr(material, name)


def _specular_color_factor(surfaces: Surfaces) -> str:
    """What multiplies the modern style's highlights: the Surface's colour fields, one colour, or nothing (white)."""
    if SPECULAR_COLOR_FIELDS[0] in surfaces.fields:
        return "vec3(s.specular_r, s.specular_g, s.specular_b) * "
    colors = {_specular_color(m) for m in surfaces.materials if m.specular > 0}
    color = colors.pop() if colors else (1.0, 1.0, 1.0)
    return "" if color == (1.0, 1.0, 1.0) else f"{vec3_literal(color)} * "


def _base_color(material: MaterialSpec) -> str:
    moving = shader_effects.moving_glsl(material, "color")
    color = moving or vec3_literal(material.color)
    if material.texture is not None:
        call = f"{texture_effect.function_name(material)}(p, n)"
        color = call if material.color == (1.0, 1.0, 1.0) and not moving else f"{color} * {call}"
    return pattern_effect.pattern_color(material, color)


def _surface_value(material: MaterialSpec, surfaces: Surfaces) -> str:
    color = _base_color(material)
    if not surfaces.fields:
        return color
    values = ", ".join(glsl_float(_coefficient(material, name)) for name in surfaces.fields)
    return f"Surface({color}, {values})"


def _materials_chunk(surfaces: Surfaces, default_span: Span, blended: bool = False) -> Chunk:
    marks = SpanMarks()  # each stated material's case line maps to its statement
    cases = []
    for material in surfaces.materials:
        label = f"material '{material.name}'" if material.name else f"material {material.material_id}"
        if material.span is None:
            label = f"palette colour of id {material.material_id}"
        tag = _tag(material.span, label) + marks(material.span) if material.span else f"  // {label}"
        cases.append(dict(id=material.material_id, value=_surface_value(material, surfaces), tag=tag))
    text = render("materials.glsl.j2", fields=surfaces.fields, cases=cases,
                  type="Surface" if surfaces.fields else "vec3", blended=blended)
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
    if light.motion:
        description += " at time 0, moving (" + ", ".join(name for name, _ in light.motion) + ")"
    if light.shadow != "none":
        description += f", {light.shadow} shadow"
    if surfaces.specular and not light.specular:
        description += ", no specular term"
    if light.span is not None:
        description += f" ({light.span.line}:{light.span.column})"
    elif light in MODERN_LIGHTS:
        description += " (the modern look's " + ("key light" if light == MODERN_LIGHTS[0] else "fill light") + ")"
    else:
        description += " (the default light)"

    # The effects' lines: factors of the contribution (a shadow's lit) first, then terms beside diffuse.
    factor_lines = [part for effect in effects for part in effect.light_factors(frame, light)]
    term_lines = [part for effect in effects for part in effect.light_terms(frame, light)]
    diffuse = surfaces.coefficient("diffuse")
    terms = ["diffuse" if diffuse == "1.0" else f"{diffuse} * diffuse"] + [part.name for part in term_lines]
    attenuation = ""
    if light.kind == POINT and light.attenuated:
        kc, kl, kq = light.attenuation
        parts = [glsl_float(kc)] if kc else []
        if kl:
            parts.append("dist" if kl == 1.0 else f"{glsl_float(kl)} * dist")
        if kq:
            parts.append("dist * dist" if kq == 1.0 else f"{glsl_float(kq)} * dist * dist")
        attenuation = f" / ({' + '.join(parts)})"

    moving_rgb = shader_effects.light_rgb_glsl(light)

    def contribution(sum_terms) -> str:
        factors = [moving_rgb] if moving_rgb else [] if rgb == (1.0, 1.0, 1.0) else [vec3_literal(rgb)]
        sum_text = " + ".join(sum_terms)
        factors.append(f"({sum_text})" if len(sum_terms) > 1 else sum_text)
        factors += [part.name for part in factor_lines]
        return " * ".join(factors) + attenuation

    if frame.scene.settings.look.thesis:
        sums = [("intensity", contribution(terms))]  # one sum, clamped at the end (thesis 4)
    else:
        sums = [("diffuseLight", contribution(terms[:1]))]
        if len(terms) > 1:
            sums.append(("specularLight", contribution(terms[1:])))
    text = render(
        "light.glsl.j2",
        description=description,
        point=light.kind == POINT,
        needs_distance=light.attenuated,
        position=shader_effects.light_vector_glsl(light),
        direction=shader_effects.light_vector_glsl(light),
        lines=[part.line for part in factor_lines + term_lines],
        sums=sums,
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


def _moving_camera_lines(camera: Camera) -> list[str]:
    """A camera whose eye or target depends on time: its basis computed per pixel (world up +Y, or +Z
    looking straight up or down, as camera_basis)."""
    eye = shader_effects.moving_glsl(camera, "eye") or vec3_literal(camera.eye)
    target = shader_effects.moving_glsl(camera, "target") or vec3_literal(camera.target)
    return [
        "// The camera moves: its eye and target at iTime, its basis from them.",
        f"vec3 ro = {eye};",
        f"vec3 forward = normalize({target} - ro);",
        "vec3 right = normalize(cross(abs(forward.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(0.0, 0.0, 1.0), forward));",
        f"vec3 rd = normalize(mat3(right, cross(forward, right), forward) * vec3(uv, {glsl_float(camera.focal)}));"
        f"  // fov {camera.fov:g} degrees",
    ]


def _moving_orbit_camera_lines(camera: Camera) -> list[str]:
    """An orbit camera whose eye or target depends on time: the mouse turns the eye of the moment around
    the target of the moment (its yaw, pitch and distance computed per pixel, as the fixed orbit's are
    in Python)."""
    eye = shader_effects.moving_glsl(camera, "eye") or vec3_literal(camera.eye)
    target = shader_effects.moving_glsl(camera, "target") or vec3_literal(camera.target)
    return [
        "// Orbit: dragging the mouse turns the eye around the target (before any click, the stated eye);",
        "// both move with iTime, so the turn applies to the eye and target of the moment.",
        "vec2 drag = iMouse.xy == vec2(0.0) ? vec2(0.0) : iMouse.xy / iResolution.xy - 0.5;",
        f"vec3 target = {target};",
        f"vec3 offset = {eye} - target;",
        "float radius = max(length(offset), 1e-6);",
        "float yaw = atan(offset.x, -offset.z) - 6.283185 * drag.x;",
        "float pitch = clamp(asin(clamp(offset.y / radius, -1.0, 1.0)) - 3.141593 * drag.y, -1.5, 1.5);",
        "vec3 ro = target + radius * vec3(cos(pitch) * sin(yaw), sin(pitch), -cos(pitch) * cos(yaw));",
        "vec3 forward = normalize(target - ro);",
        "vec3 right = normalize(cross(vec3(0.0, 1.0, 0.0), forward));",
        f"vec3 rd = normalize(mat3(right, cross(forward, right), forward) * vec3(uv, {glsl_float(camera.focal)}));"
        f"  // fov {camera.fov:g} degrees",
    ]


def _camera_lines(camera: Camera) -> list[str]:
    if camera.motion and camera.orbit:
        return _moving_orbit_camera_lines(camera)
    if camera.motion:
        return _moving_camera_lines(camera)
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


def _moving_settings_helpers(settings: Settings) -> list:
    """The expression helpers (timePhase, ...) that the GLSL of time-dependent settings calls, each with
    the span of the statement that needs it."""
    found = []
    for item in (settings.camera, *settings.lights, *settings.materials, settings.look):
        needs: set = set()
        for _, expression in item.motion:
            if isinstance(expression, Vec):
                vec_glsl(expression, needs=needs)
            else:
                to_glsl(expression, needs=needs)
        found += [(helper, item.span) for helper in expression_helpers(needs)]
    return found


def _constants(scene: Scene, plan: MarchPlan) -> list[str]:
    marcher = scene.settings.marcher
    steps = plan.steps or marcher.steps
    limit = ("the marcher's step limit" if steps == marcher.steps else
             f"the marcher's step limit: {marcher.steps} full steps, {steps // marcher.steps}x for the corrected field's 1/L steps")
    rows = [
        (f"const int STEPS = {steps};", limit),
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
    """The primary hit test's tolerance (a, b) on the true field: a hit where |d| < max(a, b t) (on a
    corrected field, the raw one divided by up to L, |d| < HIT_SCALE * max(a, b t); see the marcher's
    template)."""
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
                                   summary="the 2D clean view" if value_of(settings.look, "view") == "clean"
                                   else "the 2D distance field view", uses_time=scene.uses_time, channels=""), None))
        chunks.extend(uniform_chunks(scene.params, scene.params_vary))
        chunks.extend(scene_chunks(helpers, functions))
        chunks.append(Chunk(render("field2d.glsl.j2", **_view2d_context(settings)), settings.look.span or default_span))
        return assemble(chunks)

    surfaces = _surfaces(scene)
    step = "d" if plan.step_factor == 1.0 else "STEP_FACTOR * d"
    lipschitz = max((1.0 / c.value for c in plan.corrections.values() if c.value > 0), default=1.0)
    frame = Frame(scene, surfaces, step, view, default_span, bounds=plan.bounds,
                  tolerance=_tolerance(scene, plan), hit_scale=plan.hit_scale != 1.0, relax=plan.relax != 1.0,
                  correction_lipschitz=lipschitz, ray_field=plan.ray_field)
    effects = [effect for effect in shader_effects.EFFECTS if effect.used(frame)]
    frame = replace(frame, used=frozenset(effect.name for effect in effects))
    textured = texture_effect.textured(frame)
    channels = sorted({c for m in textured for c in m.texture.channels})
    marcher_span = settings.marcher.span or default_span

    summary = ", ".join(["sphere tracing, Phong lighting", *dict.fromkeys(e.summary for e in effects if e.summary)])
    chunks.append(Chunk(render("shadertoy.glsl.j2", version=__version__, filename=banner_name,
                               summary=summary, uses_time=scene.uses_time or settings.moving,
                               channels=", ".join(f"iChannel{c}" for c in channels)), None))
    chunks.extend(uniform_chunks(scene.params, scene.params_vary))
    chunks.append(Chunk(render("constants.glsl.j2", lines=_constants(scene, plan)), marcher_span))
    surface_type = "Surface" if surfaces.fields else "vec3"
    helpers, functions, blended = emit_shader_functions(scene, with_material=surfaces.lookup, corrections=plan.corrections,
                                                        surface_type=surface_type, hierarchies=plan.hierarchies,
                                                        count_cost=view is not None, instances=plan.instances)
    if ao_effect.EFFECT.used(frame) and ao_effect.reads_as_written(frame):
        functions.append(SdfEmitter(scene, helpers).function(ao_effect.AS_WRITTEN, with_ids=False))
    for helper, span in _moving_settings_helpers(settings):
        helpers.add(helper, span)
    chunks.extend(scene_chunks(helpers, functions))
    for effect in effects:
        chunks.extend(effect.functions(frame))
    if surfaces.lookup:
        chunks.append(_materials_chunk(surfaces, default_span, blended is not None))
    if blended is not None:
        chunks.append(blended.chunk())

    prologue = []
    if surfaces.lookup:
        variable = "s" if surfaces.fields else "base"
        if blended is not None:
            prologue.append(f"{surface_type} {variable} = sceneBlendedSurface(p, n);  // the materials at the hit, "
                            "blended where the scene blends them")
        else:
            prologue.append(f"{surface_type} {variable} = sceneSurface(sceneMaterial(p), p, n);  // the id, once, at the hit")
        base = "s.color" if surfaces.fields else "base"
    else:
        base = _base_color(surfaces.materials[0])
    prologue += [line for effect in effects for line in effect.prologue(frame)]
    first_material_span = next((m.span for m in surfaces.materials if m.span is not None), default_span)
    modern = not settings.look.thesis
    ambient = surfaces.coefficient("ambient")
    occlusion = "ambient_occlusion" in frame.used
    ambient_light = "skyLight(n)" if ambient == "1.0" else f"{ambient} * skyLight(n)"
    if occlusion:
        ambient_light += " * occlusion(p, n)"
        ambient = f"{ambient} * occlusion(p, n)"
    chunks.append(Chunk(render("shade_begin.glsl.j2", prologue=list(dict.fromkeys(prologue)), modern=modern,
                               ambient=ambient, ambient_light=ambient_light, specular="specular" in frame.used,
                               occlusion=occlusion),
                        first_material_span))
    for index, light in enumerate(settings.lights, start=1):
        chunks.append(_light_chunk(index, light, frame, effects))
    chunks.append(Chunk(render("shade_end.glsl.j2", base=base, modern=modern, specular="specular" in frame.used,
                               specular_color=_specular_color_factor(surfaces)), first_material_span))
    chunks.append(_image_chunk(frame, effects))
    return assemble(chunks)


CLEAN_BACKGROUND = (0.97, 0.96, 0.93)  # the clean 2D view's paper, where no background is stated


def _view2d_context(settings: Settings) -> dict:
    look = settings.look
    outline = float(value_of(look, "outline"))
    background = value_of(look, "background")
    if background is None:
        background = settings.marcher.background if "background" in dict(settings.marcher.stated) else CLEAN_BACKGROUND
    return dict(clean=value_of(look, "view") == "clean", fill=vec3_literal(value_of(look, "fill")),
                background=vec3_literal(background), outline=outline > 0, outline_text=f"{outline:g}",
                half_outline=glsl_float(outline / 2), outline_color=vec3_literal(value_of(look, "outline_color")))


def _footprint(camera: Camera, samples: int) -> str:
    """GLSL of a pixel's (or a sample's) width at distance t: t / (focal x the shorter side in pixels)."""
    scale = 1.0 / (camera.focal * samples)
    return f"t * {glsl_float(scale)} / min(iResolution.x, iResolution.y)"


def _image_chunk(frame: Frame, effects) -> Chunk:
    """``mainImage``: the camera's ray, the march, the shaded hit; the anti-aliasing loop around them."""
    settings = frame.scene.settings
    surfaces = frame.surfaces
    modern = not settings.look.thesis
    count = antialias_effect.samples(frame)
    encode = "linearToSrgb(color)" if modern else "color"
    view_id = "sceneMaterial(p)" if surfaces.lookup else glsl_float(float(surfaces.materials[0].material_id))
    main_image = antialias_effect.EFFECT.main_image(frame, encode) if count > 1 else ""
    # Adaptive: most pixels take the centre ray alone, so a pattern is filtered over the whole pixel.
    adaptive = antialias_effect.adaptive(frame)
    text = render("image3d.glsl.j2", camera=_camera_lines(settings.camera),
                  background="skyColor(rd)" if modern else vec3_literal(settings.marcher.background),
                  views="views" in frame.used, view_id=view_id, modern=modern, samples=count, encode=encode,
                  edge_key=adaptive, main_image=main_image,
                  footprint=_footprint(settings.camera, 1 if adaptive else count) if "pattern" in frame.used else "",
                  after_shade=[line for e in effects for line in e.after_shade(frame)])
    return Chunk(text, settings.camera.span or frame.default_span)

