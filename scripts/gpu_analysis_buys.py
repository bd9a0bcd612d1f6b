"""GPU timings for docs/accuracy.md ("What the analysis buys"), in two steps so that the GPU machine
needs nothing but moderngl:

    python scripts/gpu_analysis_buys.py prepare BUNDLE --old OLD [--main MAIN]   # here: compile every case
    python BUNDLE/gpu_analysis_buys.py time BUNDLE [SECONDS]       # on the GPU: time them
    python scripts/gpu_analysis_buys.py record GPU_TIMES.json NOTE  # here: keep the run for docs/accuracy.md

``prepare`` writes BUNDLE/cases/NAME.glsl for each case (the thesis's own figure 4.5 shader,
docs/accuracy/scenes/thesis_fig4_5.glsl; figure 4.5 and the twisted cube compiled by this copy
of sdflang at several settings and by OLD, a folder holding an older sdflang/, templates/ and
grammar/, e.g. ``git archive 96f8ef8 sdflang templates grammar``: the marcher before it used the
analysis; MAIN, optional, another copy, as main_*), plus probes: the default twisted-cube shader with one part changed, to find where its
frame time goes. It copies itself and sdflang/gl.py beside them.

``record`` appends the run that ``time`` wrote ($OUT/gpu_times.json) to
docs/accuracy/gpu/analysis_buys.json as its last run (the one docs/accuracy.md's goals read, with
this version's defaults ``fig45`` and ``twist``), and drops the note that this version's twisted
cube was not timed; then run ``python scripts/accuracy_report.py report``.

``time`` renders every case at 1920x1080 (SDF_SIZE=WxH to change), interleaved in one process
(3 frames of each per round, GL timer queries), and prints and writes ($OUT/gpu_times.json) the
medians and their ratios to the thesis's shader of the same run.
"""
import json
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


def _compile(code: str, text: str) -> str:
    """GLSL of ``text`` compiled by the sdflang in folder ``code`` (a subprocess: two copies)."""
    done = subprocess.run([sys.executable, "-P", "-c", "import sys; sys.path.insert(0, sys.argv[1]); import sdflang; "
                           "print(sdflang.compile(sys.stdin.read()).glsl)", code],
                          input=text, capture_output=True, text=True, check=True)
    return done.stdout


def _before_look(text: str) -> str:
    """The scene without its ``look(style: thesis)`` line, which the older copy does not know (its
    only look was the thesis's)."""
    kept = [line for line in text.splitlines(keepends=True) if not line.startswith("look(style: thesis)")]
    if len(kept) == len(text.splitlines()):
        raise SystemExit("the scene no longer states look(style: thesis)")
    return "".join(kept)


def _probe(glsl: str, old: str, new: str, what: str):
    """The shader with ``old`` replaced, or None (with a note) where the shader no longer holds it."""
    if old not in glsl:
        print(f"probe {what} left out: the default shader no longer holds {old!r}", file=sys.stderr)
        return None
    return glsl.replace(old, new)


# Probes on the default twisted-cube shader: each changes one part (they measure, they are not
# pictures anyone should use; "flatnormal" draws a different picture).
PROBES = {
    # the box term of the correction off: d / L alone (a bound too, slower in empty space; where
    # every ray is clipped inside the box sdflang now emits this itself, and the probe is left out)
    "probe_twist_noguard": ("return max(d * f, length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0));",
                            "return d * f;"),
    # the step limit of a raw march (the corrected march's is ceil(L) = 4 times it)
    "probe_twist_steps128": ("const int STEPS = 512;", "const int STEPS = 128;"),
    # the twist's local correction without its bound along the ray: sigma(k rho) in every direction
    "probe_twist_isotropic": ("if (dot(sdfRay, sdfRay) == 0.0) return", "if (true) return"),
    # the twist's correction as before its local bound: the global 1/L (d / L alone)
    "probe_twist_global": ("float dTwistRay(float d, vec3 p, float k, float r, vec3 a) {\n",
                           "float dTwistRay(float d, vec3 p, float k, float r, vec3 a) {\n    return d * 0.2679492;\n"),
    # no shading work after the march: the normal's 4 evaluations replaced by the eye's direction
    "probe_twist_flatnormal": ("vec3 n = sceneNormal(p, max(0.5 * eps, 1e-6 * length(p)), rd);", "vec3 n = -rd;"),
}


def prepare(bundle: str, old: str, main: str = None) -> None:
    cases = os.path.join(bundle, "cases")
    os.makedirs(cases, exist_ok=True)
    new = REPO
    fig45 = open(os.path.join(REPO, "examples", "fig4_5_shadows.sdf")).read()
    twist = open(os.path.join(REPO, "examples", "fig5_27_twisted_cube.sdf")).read()
    glsl = {
        "thesis_fig45": open(os.path.join(REPO, "docs", "accuracy", "scenes", "thesis_fig4_5.glsl")).read(),
        "old_fig45": _compile(old, _before_look(fig45)),
        "fig45": _compile(new, fig45),
        "fig45_relax15": _compile(new, "marcher(relax: 1.5)\n" + fig45),
        "fig45_footprint05": _compile(new, "marcher(footprint: 0.5)\n" + fig45),
        "old_twist": _compile(old, _before_look(twist)),
        "old_twist_factor1": _compile(old, "marcher(step_factor: 1)\n" + _before_look(twist)),
        "twist": _compile(new, twist),
        "twist_relax1": _compile(new, "marcher(relax: 1)\n" + twist),
        "twist_relax15": _compile(new, "marcher(relax: 1.5)\n" + twist),
        "twist_bounds_off": _compile(new, "marcher(bounds: off)\n" + twist),
        "twist_factor1": _compile(new, "marcher(step_factor: 1)\n" + twist),
    }
    if main:
        glsl["main_fig45"] = _compile(main, fig45)
        glsl["main_twist"] = _compile(main, twist)
    for name, (old_text, new_text) in PROBES.items():
        glsl[name] = _probe(glsl["twist"], old_text, new_text, name)
    glsl["probe_twist_factor1_flatnormal"] = _probe(glsl["twist_factor1"], *PROBES["probe_twist_flatnormal"],
                                                    "probe_twist_factor1_flatnormal")
    glsl = {name: text for name, text in glsl.items() if text is not None}
    for name, text in glsl.items():
        with open(os.path.join(cases, name + ".glsl"), "w") as f:
            f.write(text)
    shutil.copy(os.path.abspath(__file__), os.path.join(bundle, "gpu_analysis_buys.py"))
    shutil.copy(os.path.join(REPO, "sdflang", "gl.py"), os.path.join(bundle, "sdf_gl.py"))
    print(f"{len(glsl)} cases in {cases}")


def time_cases(bundle: str, seconds: float) -> None:
    import importlib.util

    spec = importlib.util.spec_from_file_location("sdf_gl", os.path.join(bundle, "sdf_gl.py"))
    gl = importlib.util.module_from_spec(spec)
    sys.modules["sdf_gl"] = gl  # its dataclasses look their module up
    spec.loader.exec_module(gl)
    size = tuple(int(v) for v in os.environ.get("SDF_SIZE", "1920x1080").split("x"))
    cases = sorted(f[:-5] for f in os.listdir(os.path.join(bundle, "cases")) if f.endswith(".glsl"))
    renderers = {}
    for name in cases:
        start = time.perf_counter()
        renderer = gl.ShadertoyRenderer(open(os.path.join(bundle, "cases", name + ".glsl")).read(), size)
        renderer.bind_inputs(gl.ShadertoyInputs())
        renderer.draw()
        renderer.ctx.finish()
        renderers[name] = renderer
        print(json.dumps({"case": name, "link_and_first_frame_s": round(time.perf_counter() - start, 3)}), flush=True)
    print(json.dumps({"renderer": gl.renderer_name()}), flush=True)
    times = {name: [] for name in cases}
    deadline = time.perf_counter() + seconds
    rounds = 0
    while time.perf_counter() < deadline and rounds < 60:
        for name, renderer in renderers.items():
            for _ in range(3):
                query = renderer.ctx.query(time=True)
                with query:
                    renderer.draw()
                renderer.ctx.finish()
                times[name].append(query.elapsed / 1e6)
        rounds += 1
    summary = {}
    for name, values in times.items():
        values.sort()
        summary[name] = {"median_ms": values[len(values) // 2], "p25_ms": values[len(values) // 4],
                         "p75_ms": values[3 * len(values) // 4], "frames": len(values)}
    base = summary["thesis_fig45"]["median_ms"]
    for name in summary:
        summary[name]["ratio_to_thesis"] = summary[name]["median_ms"] / base
    document = {"renderer": gl.renderer_name(), "size": list(size), "rounds": rounds, "summary": summary}
    print(json.dumps(document, indent=1), flush=True)
    with open(os.path.join(os.environ.get("OUT", "/tmp"), "gpu_times.json"), "w") as f:
        json.dump(document, f, indent=1)


def record(times_path: str, note: str) -> None:
    target = os.path.join(REPO, "docs", "accuracy", "gpu", "analysis_buys.json")
    with open(target) as f:
        document = json.load(f)
    with open(times_path) as f:
        run = json.load(f)
    summary = {name: {key: round(value, 4) if isinstance(value, float) else value for key, value in row.items()}
               for name, row in run["summary"].items()}
    document["runs"].append({"renderer": run["renderer"], "size": run["size"], "rounds": run["rounds"],
                             "summary": summary, "note": note, "defaults": {"fig45": "fig45", "twist": "twist"}})
    document.pop("untimed_twist", None)
    with open(target, "w") as f:
        f.write(json.dumps(document, indent=1) + "\n")
    print(f"{target}: {len(document['runs'])} runs")


def main(argv) -> int:
    if len(argv) >= 2 and argv[0] == "prepare":
        old = argv[argv.index("--old") + 1] if "--old" in argv else None
        if old is None:
            raise SystemExit("prepare BUNDLE --old OLD")
        main = argv[argv.index("--main") + 1] if "--main" in argv else None
        prepare(argv[1], os.path.abspath(old), main and os.path.abspath(main))
        return 0
    if len(argv) == 3 and argv[0] == "record":
        record(argv[1], argv[2])
        return 0
    if len(argv) >= 2 and argv[0] == "time":
        time_cases(argv[1], float(argv[2]) if len(argv) > 2 else 60.0)
        return 0
    raise SystemExit(__doc__)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
