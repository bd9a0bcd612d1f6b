"""GPU timings for docs/accuracy.md ("What the analysis buys"): the thesis's own figure 4.5 shader
(docs/accuracy/scenes/thesis_fig4_5.glsl) and the shaders two copies of sdflang compile for
figure 4.5 and the twisted cube, in one process, interleaved (3 frames of each per round), at
1920x1080 (SDF_SIZE=WxH to change), GL timer queries. Prints JSON lines; writes $OUT/gpu_times.json.

    python scripts/gpu_analysis_buys.py OLD NEW [SECONDS]

OLD and NEW are folders holding sdflang/, templates/ and grammar/ (``git archive COMMIT sdflang
templates grammar``); the run of docs/accuracy/gpu/analysis_buys.json carried them, with the
scenes, the thesis's shader and the wheels, in one folder to the device.
"""
import json, os, subprocess, sys, time
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
root = os.environ.get("SDF_BUNDLE", "")  # a carried folder holding the scenes and the thesis's shader
out = os.environ.get("OUT", "/tmp")
codes = {"old": os.path.abspath(sys.argv[1]), "new": os.path.abspath(sys.argv[2])}
sys.argv = [sys.argv[0]] + sys.argv[3:]

def _file(name, *inside):
    bundled = os.path.join(root, name) if root else ""
    return bundled if bundled and os.path.exists(bundled) else os.path.join(repo, *inside, name)
SIZE = tuple(int(v) for v in os.environ.get("SDF_SIZE", "1920x1080").split("x"))

def glsl_of(code, text):
    r = subprocess.run([sys.executable, "-c", "import sys; sys.path.insert(0, sys.argv[1]); import sdflang; "
                        "print(sdflang.compile(sys.stdin.read()).glsl)", codes[code]],
                       input=text, capture_output=True, text=True, check=True)
    return r.stdout

fig45 = open(_file("fig4_5_shadows.sdf", "examples")).read()
twist = open(_file("fig5_27_twisted_cube.sdf", "examples")).read()
cases = {
    "thesis_fig45": open(_file("thesis_fig4_5.glsl", "docs", "accuracy", "scenes")).read(),
    "old_fig45": glsl_of("old", fig45),
    "new_fig45": glsl_of("new", fig45),
    "new_fig45_relax1": glsl_of("new", "marcher(relax: 1)\n" + fig45),
    "new_fig45_relax15": glsl_of("new", "marcher(relax: 1.5)\n" + fig45),
    "new_fig45_footprint05": glsl_of("new", "marcher(footprint: 0.5)\n" + fig45),
    "old_twist": glsl_of("old", twist),
    "old_twist_factor1": glsl_of("old", "marcher(step_factor: 1)\n" + twist),
    "new_twist": glsl_of("new", twist),
    "new_twist_relax1": glsl_of("new", "marcher(relax: 1)\n" + twist),
    "new_twist_relax15": glsl_of("new", "marcher(relax: 1.5)\n" + twist),
    "new_twist_factor1": glsl_of("new", "marcher(step_factor: 1)\n" + twist),
}
sys.path.insert(0, codes["new"])
from sdflang import gl
renderers = {}
for name, code in cases.items():
    t0 = time.perf_counter()
    r = gl.ShadertoyRenderer(code, SIZE)
    r.bind_inputs(gl.ShadertoyInputs())
    r.draw(); r.ctx.finish()
    renderers[name] = r
    print(json.dumps({"case": name, "link_and_first_frame_s": time.perf_counter() - t0}), flush=True)
print(json.dumps({"renderer": gl.renderer_name()}), flush=True)
times = {name: [] for name in cases}
deadline = time.perf_counter() + float(sys.argv[1] if len(sys.argv) > 1 else 60)
rounds = 0
while time.perf_counter() < deadline and rounds < 40:
    for name, r in renderers.items():
        for _ in range(3):
            q = r.ctx.query(time=True)
            with q:
                r.draw()
            r.ctx.finish()
            times[name].append(q.elapsed / 1e6)
    rounds += 1
summary = {}
for name, values in times.items():
    values.sort()
    summary[name] = {"median_ms": values[len(values) // 2], "min_ms": values[0], "frames": len(values)}
base = summary["thesis_fig45"]["median_ms"]
for name in summary:
    summary[name]["ratio_to_thesis"] = summary[name]["median_ms"] / base
print(json.dumps({"rounds": rounds, "summary": summary}, indent=1), flush=True)
with open(os.path.join(out, "gpu_times.json"), "w") as f:
    json.dump({"renderer": gl.renderer_name(), "size": SIZE, "rounds": rounds, "summary": summary}, f, indent=1)
