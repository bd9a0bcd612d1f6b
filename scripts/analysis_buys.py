"""What the analysis buys the marcher: CPU counts for docs/accuracy.md ("What the analysis buys").

Counts do not depend on the machine: evaluations per pixel of the primary march (the steps
view), the twisted cube's shadow marches' evaluations, hard and soft (the cost view's counter across
shading, :func:`shading_evaluations`), rays stopped by the step limit, and errors against independent
truth: for figure 4.5 the analytic ray-sphere and ray-plane intersections (the thesis's camera),
for the twisted cube a strict render (step factor 0.25 < 1/L, epsilon 1e-5, 4096 steps). Writes JSON:

    python scripts/analysis_buys.py docs/accuracy/cpu/analysis_buys.json [--before PATH]

``--before PATH`` also measures another copy of sdflang (a folder holding ``sdflang/``,
``templates/`` and ``grammar/``, e.g. ``git archive`` of an older commit) on the plain scenes,
in a subprocess, as the "before" rows. ``--before-from OLD.json`` instead keeps the "before"
rows of an earlier run (the older copy cannot compile scenes that use later language, such as
today's examples' ``look(...)`` line and imports). ``--shadows-before PATH``
(``--shadows-before-code TEXT`` says what it is) measures the twisted cube's shadow counts with
another copy too, one that has the cost view, as their "before" column; ``--shadows-from
OLD.json`` keeps an earlier run's. ``--soft-shadows-before PATH`` (``--soft-shadows-before-code``)
and ``--soft-shadows-from OLD.json`` do the same for the soft shadows' counts.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
FIG45 = ROOT / "examples" / "fig4_5_shadows.sdf"
TWIST = ROOT / "examples" / "fig5_27_twisted_cube.sdf"
STRICT = "marcher(step_factor: 0.25, steps: 4096, epsilon: 0.00001)\n"
SIZE = (480, 270)


def _views(text: str, size, time: float = 0.0, filename: str = "scene.sdf"):
    import sdflang
    from sdflang import gl, views

    viewed = sdflang.compile(text, target="shadertoy", filename=filename, view="color").glsl
    inputs = gl.ShadertoyInputs(time=time)
    steps = gl.render_shadertoy(views.view_defines("steps", raw=True) + viewed, size, inputs, float_output=True)
    depth = gl.render_shadertoy(views.view_defines("depth", raw=True) + viewed, size, inputs, float_output=True)
    return steps, depth


def _thesis_rays(width: int, height: int):
    columns, rows = np.arange(width) + 0.5, np.arange(height)[::-1] + 0.5
    x, y = np.meshgrid(columns, rows)
    scale = min(width, height)
    target = np.stack([(x - width / 2) / scale, (y - height / 2) / scale, np.zeros_like(x)], axis=-1)
    eye = np.array([0.0, 0.0, -1.0])
    directions = target - eye
    return eye, directions / np.linalg.norm(directions, axis=-1, keepdims=True)


def fig45_truth(size) -> np.ndarray:
    """Hit mask of figure 4.5 by analytic intersection: the sphere r = 0.2 at the origin, the plane y = -0.3, t < 20."""
    eye, d = _thesis_rays(*size)
    b = d @ eye
    disc = b * b - (eye @ eye - 0.04)
    sphere = np.where(disc >= 0, -b - np.sqrt(np.maximum(disc, 0.0)), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        plane = np.where(d[..., 1] < 0, (-0.3 - eye[1]) / d[..., 1], np.inf)
    return np.minimum(np.where(sphere > 0, sphere, np.inf), plane) < 20.0


def _counts(steps) -> dict:
    return {"evaluations_per_pixel": float(steps[..., 0].mean()), "step_limit_share": float((steps[..., 2] > 0.5).mean())}


def fig45(prefix: str = "", size=SIZE) -> dict:
    steps, depth = _views(prefix + FIG45.read_text(encoding="utf-8"), size)
    hit, truth = depth[..., 1] > 0.5, fig45_truth(size)
    return {**_counts(steps), "wrong_share": float((hit != truth).mean()), "hole_share": float((truth & ~hit).mean())}


def twist(prefix: str = "", size=SIZE, strict_hit=None) -> dict:
    text = TWIST.read_text(encoding="utf-8")
    steps, depth = _views(prefix + text, size)
    if strict_hit is None:
        strict_hit = _views(STRICT + text, size)[1][..., 1] > 0.5
    hit = depth[..., 1] > 0.5
    return {**_counts(steps), "differ_share": float((hit != strict_hit).mean()),
            "hole_share": float((strict_hit & ~hit).mean()), "extra_share": float((hit & ~strict_hit).mean())}


# The twisted cube over a floor that its shadow falls on, lit by one light that casts hard (or soft)
# shadows: directional from these elevations (degrees), and a point light. Shadow rays that leave the cube's
# surface or the floor along a slope |v_y| near 1 gain least from the twist's bound along the ray
# (sqrt(1 + (s c)^2 + 2 s c sqrt(1 - c^2)), s = k rho, c = |v_y|: at c = 1 it is sqrt(1 + s^2), a
# little below sigma(s)); flatter ones step up to sigma(k rho) times further.
SHADOW_ELEVATIONS = (10, 30, 50, 70)
TWIST_OVER_FLOOR = "union(twist(rotYZ(box(0.2), pi/4), 10), plane((0, 1, 0), -0.45))\n"
SHADOW_POINT = (1.2, 0.4, -1.0)
SHADOWS = ("hard", "soft")  # soft: the default softness, 8
# Where each kind of shadow's counts go in the JSON.
SHADOW_KEYS = {"twist_shadows": "hard", "twist_soft_shadows": "soft"}


def _directional(elevation: float, shadow: str = "hard") -> str:
    a = np.radians(elevation)
    return (f"light directional(direction: ({-0.8 * np.cos(a):.4f}, {np.sin(a):.4f}, {-0.6 * np.cos(a):.4f}), "
            f"shadow: {shadow})\n")


def _point(shadow: str = "hard") -> str:
    return f"light point(position: ({SHADOW_POINT[0]}, {SHADOW_POINT[1]}, {SHADOW_POINT[2]}), shadow: {shadow})\n"


def shading_evaluations(text: str, size, time: float = 0.0) -> np.ndarray:
    """Per pixel, the scene evaluations of shading the hit (the shadow marches: shade() minus what
    the primary march and the normal took), counted by the cost view's counter ``sdfCost`` in the
    colour path: the cost view's shader with SDF_VIEW 0 and the pixel's colour replaced by the
    counter's growth across ``shade()``. On a scene of one primitive (the twisted cube) one
    evaluation adds 1."""
    import re

    import sdflang
    from sdflang import gl

    glsl = sdflang.compile(text, target="shadertoy", view="cost").glsl
    shade = re.compile(r"^(\s*)color = shade\(p, n, rd, eps\);$", re.MULTILINE)
    encode = re.compile(r"^(\s*)fragColor = vec4\((?:color|linearToSrgb\(color\)), 1\.0\);$", re.MULTILINE)
    assert len(shade.findall(glsl)) == 1 and len(encode.findall(glsl)) == 1, "the colour path is not the one counted"
    glsl = shade.sub(lambda m: f"{m[1]}int before = sdfCost;\n{m[1]}color = shade(p, n, rd, eps);\n"
                               f"{m[1]}sdfCost -= before;", glsl)
    glsl = glsl.replace("    float t = march(ro, rd);", "    float t = march(ro, rd);\n    sdfCost = 0;", 1)
    glsl = encode.sub(lambda m: f"{m[1]}fragColor = vec4(t >= 0.0 ? float(sdfCost) : 0.0, t >= 0.0 ? 1.0 : 0.0, 0.0, 1.0);",
                      glsl)
    image = gl.render_shadertoy("#define SDF_VIEW 0\n" + glsl, size, gl.ShadertoyInputs(time=time), float_output=True)
    return image[..., :2]


def twist_shadows(prefix: str = "", size=SIZE, shadow: str = "hard") -> dict:
    """The twisted cube's shadow evaluations per pixel and per shaded pixel (a hit), over a floor, for
    each light of :data:`SHADOW_ELEVATIONS` and the point light at :data:`SHADOW_POINT`, casting
    SHADOW shadows (one of :data:`SHADOWS`)."""
    lights = {**{f"directional, elevation {e}": _directional(e, shadow) for e in SHADOW_ELEVATIONS},
              "point (1.2, 0.4, -1)": _point(shadow)}
    found = {}
    for label, light in lights.items():
        counted = shading_evaluations(prefix + light + TWIST_OVER_FLOOR, size)
        hits = counted[..., 1] > 0.5
        found[label] = {"shadow_evaluations_per_pixel": float(counted[..., 0].mean()),
                        "shadow_evaluations_per_hit": float(counted[..., 0][hits].mean()),
                        "hit_share": float(hits.mean())}
    return found


def gallery(prefix: str = "") -> dict:
    import sdflang

    found = {}
    for path in sorted((ROOT / "examples").rglob("*.sdf")):
        text = path.read_text(encoding="utf-8")
        if sdflang.compile(text, filename=str(path)).scene.dim != 3:  # the path: imports are found beside it
            continue
        steps, _ = _views(text, (320, 180), time=1.0, filename=str(path))
        found[str(path.relative_to(ROOT / "examples"))] = _counts(steps)
    return found


PLAIN = ["fig45", "twist", "gallery"]


def measure_plain() -> dict:
    return {"fig45": fig45(), "twist": twist(), "gallery": gallery()}


def measure_settings() -> dict:
    text = TWIST.read_text(encoding="utf-8")
    strict = {size: _views(STRICT + text, size)[1][..., 1] > 0.5 for size in (SIZE, (320, 180), (1920, 1080))}
    settings = {"default": "", "bounds: off": "marcher(bounds: off)\n",
                **{f"relax: {r}": f"marcher(relax: {r})\n" for r in ("1", "1.2", "1.5", "1.8")},
                # the unsafe raw field (no correction, full steps), the twisted cube's GPU goal's reference
                "step_factor: 1": "marcher(step_factor: 1)\n"}
    rows = {"fig45": {}, "twist": {}}
    for label, prefix in settings.items():
        rows["fig45"][label] = fig45(prefix)
        rows["twist"][label] = twist(prefix, strict_hit=strict[SIZE])
    footprint = {}
    for size in ((320, 180), (1920, 1080)):
        for k in ("0", "0.25", "0.5", "1"):
            prefix = "" if k == "0" else f"marcher(footprint: {k})\n"
            footprint[f"{size[0]}x{size[1]} footprint: {k}"] = {"fig45": fig45(prefix, size),
                                                                 "twist": twist(prefix, size, strict[size])}
    shadows = {key: {label: twist_shadows(prefix, shadow=shadow) for label, prefix in
                     (("default", ""), ("step_factor: 1", "marcher(step_factor: 1)\n"))}
               for key, shadow in SHADOW_KEYS.items()}
    return {"size": list(SIZE), "settings": rows, "footprint": footprint, **shadows, "gallery": gallery()}


def _shadows_of_copy(copy: str, shadow: str, output: str) -> dict:
    """:func:`twist_shadows` measured with the sdflang in the folder COPY (this script, run in a
    subprocess with COPY first on the path)."""
    counts = Path(output).with_suffix(f".{shadow}-shadows.tmp")
    code = (f"import sys; sys.path.insert(0, {copy!r}); sys.argv = ['x', {str(counts)!r}, '--shadows', {shadow!r}]; "
            f"__file__ = {__file__!r}; exec(open(__file__).read())")
    subprocess.run([sys.executable, "-P", "-c", code], check=True)
    found = json.loads(counts.read_text())
    counts.unlink()
    return found


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("output")
    parser.add_argument("--before", help="a folder with an older sdflang/, templates/, grammar/")
    parser.add_argument("--before-from", help="keep the 'before' rows of this earlier JSON")
    parser.add_argument("--shadows-before", metavar="PATH",
                        help="a folder with an older sdflang (one with the cost view) whose shadow counts of the "
                             "twisted cube are the 'before' column of that table")
    parser.add_argument("--shadows-before-code", metavar="TEXT", help="what --shadows-before is, for the report")
    parser.add_argument("--shadows-from", help="keep the shadow counts' 'before' column of this earlier JSON")
    parser.add_argument("--soft-shadows-before", metavar="PATH",
                        help="as --shadows-before, for the soft shadows' counts of the twisted cube")
    parser.add_argument("--soft-shadows-before-code", metavar="TEXT", help="what --soft-shadows-before is")
    parser.add_argument("--soft-shadows-from", help="keep the soft shadows' 'before' column of this earlier JSON")
    parser.add_argument("--plain", action="store_true", help=argparse.SUPPRESS)  # the --before subprocess
    # the --shadows-before and --soft-shadows-before subprocess: which shadows it counts
    parser.add_argument("--shadows", choices=SHADOWS, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.plain:
        Path(args.output).write_text(json.dumps(measure_plain(), indent=1) + "\n")
        return 0
    if args.shadows:
        Path(args.output).write_text(json.dumps(twist_shadows(shadow=args.shadows), indent=1) + "\n")
        return 0
    from sdflang import gl

    document = {"device": gl.renderer_name(), **measure_settings()}
    if args.before_from:
        earlier = json.loads(Path(args.before_from).read_text())
        if "before" not in earlier:
            parser.error(f"{args.before_from} holds no 'before' rows")
        document["before"] = earlier["before"]
    if args.before:
        before = Path(args.output).with_suffix(".before.tmp")
        code = (f"import sys; sys.path.insert(0, {args.before!r}); sys.argv = ['x', {str(before)!r}, '--plain']; "
                f"__file__ = {__file__!r}; exec(open(__file__).read())")
        subprocess.run([sys.executable, "-P", "-c", code], check=True)
        document["before"] = {"code": args.before, **json.loads(before.read_text())}
        before.unlink()
    for key, kept, copy, code in (("twist_shadows", args.shadows_from, args.shadows_before, args.shadows_before_code),
                                  ("twist_soft_shadows", args.soft_shadows_from, args.soft_shadows_before,
                                   args.soft_shadows_before_code)):
        if kept:
            earlier = json.loads(Path(kept).read_text()).get(key, {})
            if "before" not in earlier:
                parser.error(f"{kept} holds no '{key}' 'before' column")
            document[key]["before"] = earlier["before"]
        if copy:
            document[key]["before"] = {"code": code or copy, **_shadows_of_copy(copy, SHADOW_KEYS[key], args.output)}
    Path(args.output).write_text(json.dumps(document, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
