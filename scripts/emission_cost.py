"""What the form of the emitted scene function costs the GL driver, on the machine at hand.

For each code base (a source tree of sdflang: this one, and an older one to compare with), each
``marcher(form: ...)`` and each scene size (``sdflang.bench.generated_scene``: N small primitives
on a grid), one fresh process compiles the scene, links the program with Mesa's shader cache off,
draws the first frame and times frames (wall clock, draw + finish). The cases run interleaved,
each size's cases one after another, so a change of the machine's load hits every case alike.
Writes one JSON row per case (and one per case that ran out of time) to the output file.

    python scripts/emission_cost.py --out docs/accuracy/cpu/emission.jsonl \\
        --code new=. --code before=/tmp/old-sdflang --forms flat,loop --sizes 1,10,100,1000 [--nodes 10000]

The first ``--code`` is measured in every form, the others in the flat form only.
``--shadows`` lights each scene with two lights that cast hard shadows (a copy of the scene in
each shadow march's call site). ``--nodes N`` adds the scene of N nodes (``sdflang.compile_bench.scene_of_nodes``: a plane and
(N - 2) / 2 primitives), which is where the driver's link time grew fastest.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

# Two lights with hard shadows (--shadows): the scene lights its grid so.
SHADOW_LIGHTS = ("light point(position: (2, 3, -2), shadow: hard)\n"
                 "light directional(direction: (-1, 1, -1), shadow: hard)\n")

# Run in each case's process: argv = form, size, nodes (0 or 1), frames, width, height, lights.
_MEASURE = r"""
import json, sys, time
form, count, nodes, frames, width, height = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1", int(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6])
lights = sys.argv[7]
import sdflang
from sdflang import gl
from sdflang.bench import generated_scene, time_frames
from sdflang.compile_bench import scene_of_nodes
source = lights + (scene_of_nodes(count) if nodes else generated_scene(count))
if form != "flat":
    source = f"marcher(form: {form})\n" + source
start = time.perf_counter()
glsl = sdflang.compile(source).glsl
compile_s = time.perf_counter() - start
start = time.perf_counter()
renderer = gl.ShadertoyRenderer(glsl, (width, height))
link_s = time.perf_counter() - start
renderer.bind_inputs(gl.ShadertoyInputs())
start = time.perf_counter()
renderer.draw()
renderer.ctx.finish()
first_frame_s = time.perf_counter() - start
_, wall = time_frames(renderer, frames, 1)
print(json.dumps({"compile_s": round(compile_s, 4), "glsl_bytes": len(glsl.encode()), "glsl_lines": glsl.count(chr(10)) + 1,
                  "scene_sdf_calls": glsl.count("sceneSDF(") - 1, "link_s": round(link_s, 3),
                  "first_frame_s": round(first_frame_s, 3), "ms_median": round(wall.median, 2),
                  "ms_min": round(min(wall.samples), 2), "renderer": gl.renderer_name()}))
"""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--code", action="append", required=True, metavar="NAME=PATH",
                        help="a source tree of sdflang to measure (repeatable)")
    parser.add_argument("--forms", default="flat")
    parser.add_argument("--sizes", default="1,10,100,1000")
    parser.add_argument("--nodes", default="", help="scenes of N nodes (a plane and (N - 2) / 2 primitives)")
    parser.add_argument("--frames", type=int, default=3)
    parser.add_argument("--size", default="320x180")
    parser.add_argument("--shadows", action="store_true", help="two lights with hard shadows over each scene")
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds a case may take")
    args = parser.parse_args(argv)
    codes = [spec.split("=", 1) for spec in args.code]
    width, height = args.size.split("x")
    cases = [(int(n), False) for n in args.sizes.split(",") if n] + [(int(n), True) for n in args.nodes.split(",") if n]
    with open(args.out, "a") as out:
        for count, nodes in cases:
            for form in args.forms.split(","):
                for index, (name, path) in enumerate(codes):
                    if index and form != "flat":
                        continue  # the codes to compare with: their flat form only
                    environment = {**os.environ, "PYTHONPATH": os.path.abspath(path), "MESA_SHADER_CACHE_DISABLE": "true"}
                    load = os.getloadavg()[0]
                    row = {"code": name, "form": form, ("nodes" if nodes else "primitives"): count,
                           "size": [int(width), int(height)], "load": round(load, 2)}
                    if args.shadows:
                        row["lights"] = "2 hard shadows"
                    start = time.perf_counter()
                    try:
                        done = subprocess.run([sys.executable, "-P", "-c", _MEASURE, form, str(count), "1" if nodes else "0",
                                               str(args.frames), width, height, SHADOW_LIGHTS if args.shadows else ""],
                                              env=environment, capture_output=True,
                                              text=True, timeout=args.timeout, check=True)
                        row.update(json.loads(done.stdout.strip().splitlines()[-1]))
                    except subprocess.TimeoutExpired:
                        row["timeout_s"] = args.timeout
                    except subprocess.CalledProcessError as error:
                        row["error"] = error.stderr.strip().splitlines()[-1] if error.stderr.strip() else str(error)
                    row["case_s"] = round(time.perf_counter() - start, 2)
                    print(json.dumps(row), flush=True)
                    out.write(json.dumps(row) + "\n")
                    out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
