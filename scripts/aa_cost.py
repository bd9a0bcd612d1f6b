"""What anti-aliasing costs a frame (docs/showcase.md): look(aa: 1), adaptive 2 x 2 and uniform 2 x 2
of showcase scenes, timed interleaved in one process (GL timer queries and wall time), at the
sizes asked, with the share of pixels the adaptive mode supersamples.

    python scripts/aa_cost.py bundle DIR [--old CODE] [--what-if]   # compile the shaders into DIR
    python scripts/aa_cost.py time DIR [--sizes 1920x1080,1280x720] [--seconds 60] [--json FILE]
    python scripts/aa_cost.py count [--sizes 1920x1080,1280x720] [--json FILE]   # scene evaluations
    python scripts/aa_cost.py record FILE "NOTE"   # keep a GPU run as docs/showcase/aa_cost_gpu.json

``count`` counts the scene evaluations per pixel of aa 1, adaptive and uniform 2 x 2 on this
machine's GL (tests/look_counts.py's instrument): a cost that does not depend on the machine,
but that leaves out what a GPU pays for the edge pixels' rays in the lanes beside them.

``bundle`` needs sdflang; it writes DIR/shaders/*.glsl, DIR/cases.json, a copy of sdflang/gl.py and of itself,
so that ``time`` needs only moderngl and numpy (a GPU machine without sdflang). ``--old CODE``
(a folder holding sdflang/, templates/, grammar/ of another version, e.g. ``git archive``) adds
that version's adaptive shader as the case ``adaptive_old``; ``--what-if`` adds variants of this
version's adaptive shader that split its cost (each edge pixel alone; no extra rays; no corner
ray), timed, never shipped.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = ("gems", "chess_pawn", "twisted_tower")
VARIANTS = {"aa1": "look(aa: 1", "adaptive": "look(aa: 2, aa_mode: adaptive", "uniform": "look(aa: 2"}


def _scene_text(name: str) -> str:
    with open(os.path.join(REPO, "examples", "showcase", name + ".sdf")) as f:
        text = f.read()
    assert text.count("look(aa: 2") == 1, name
    return text


def _compile(text: str, code: str | None = None) -> str:
    if code is None:
        import sdflang
        return sdflang.compile(text).glsl
    run = subprocess.run([sys.executable, "-c", "import sys; sys.path.insert(0, sys.argv[1]); import sdflang; "
                          "sys.stdout.write(sdflang.compile(sys.stdin.read()).glsl)", code],
                         input=text, capture_output=True, text=True, check=True)
    return run.stdout


def bundle(folder: str, old: str | None, what_if: bool = False) -> None:
    os.makedirs(os.path.join(folder, "shaders"), exist_ok=True)
    cases = []
    for scene in SCENES:
        text = _scene_text(scene)
        variants = {name: text.replace("look(aa: 2", head) for name, head in VARIANTS.items()}
        shaders = {name: _compile(variant) for name, variant in variants.items()}
        if old:
            shaders["adaptive_old"] = _compile(variants["adaptive"], old)
        if what_if:
            shaders.update(_what_ifs(shaders["adaptive"]))
        for name, glsl in shaders.items():
            path = os.path.join("shaders", f"{scene}.{name}.glsl")
            with open(os.path.join(folder, path), "w") as f:
                f.write(glsl)
            cases.append({"scene": scene, "variant": name, "shader": path})
    with open(os.path.join(folder, "cases.json"), "w") as f:
        json.dump(cases, f, indent=1)
    shutil.copy(os.path.join(REPO, "sdflang", "gl.py"), os.path.join(folder, "sdfgl.py"))
    shutil.copy(os.path.abspath(__file__), os.path.join(folder, "aa_cost.py"))
    print(f"{len(cases)} shaders in {folder}")


def record(times_path: str, note: str) -> None:
    """Keep a GPU run of ``time --json`` as docs/showcase/aa_cost_gpu.json, with its note (the
    card and the commit), for ``scripts/render_showcase.py --page``."""
    with open(times_path) as f:
        run = json.load(f)
    run["note"] = note
    target = os.path.join(REPO, "docs", "showcase", "aa_cost_gpu.json")
    with open(target, "w") as f:
        f.write(json.dumps(run, indent=1) + "\n")
    print(f"{target}: {len(run['summary'])} cases")


def _edge_flag_shader(glsl: str) -> str:
    """The adaptive shader writing 1 where it supersampled, 0 elsewhere (for the edge share)."""
    if "int edges = " in glsl:  # the block traces its edge pixels' rays together: a bit per pixel
        glsl, count = re.subn(r"fragColor = vec4\(([^;]*), 1\.0\);\n}\s*$", "fragColor = vec4(float((edges >> own) & 1));\n}\n", glsl)
        assert count == 1
        return glsl
    assert glsl.count("color /= 4.0;\n    }") == 1
    glsl = glsl.replace("color /= 4.0;\n    }", "color /= 4.0;\n        sdfEdge = 1.0;\n    }")
    glsl = re.sub(r"fragColor = vec4\(([^;]*), 1\.0\);\n}\s*$", "fragColor = vec4(sdfEdge);\n}\n", glsl)
    return glsl.replace("void mainImage(", "float sdfEdge = 0.0;\nvoid mainImage(", 1)


def _what_ifs(glsl: str) -> dict:
    """Variants of this version's adaptive shader that split its cost (timed, never shipped):
    ``unshared`` takes the path of coarse derivatives everywhere (each edge pixel traces its own
    rays, as before the block shared them: the same picture); ``no_rounds`` takes no extra rays
    (what the centre ray, the corner ray and the edge tests cost); ``no_corner`` traces no corner
    ray (the corner reads as the centre: only the derivatives find edges)."""
    rounds = "for (int rest = edges + min(iFrame, 0); rest != 0;"
    corner = "vec4 corner = rayKey(fragCoord + outward);"
    assert glsl.count(rounds) == 1 and glsl.count(corner) == 1
    unshared, count = re.subn(r"bool fine = [^;]*;", "bool fine = false;", glsl)
    assert count == 1
    return {"adaptive_unshared": unshared,
            "adaptive_no_rounds": glsl.replace(rounds, "for (int rest = fragCoord.x < -1.0 ? edges : 0; rest != 0;"),
            "adaptive_no_corner": glsl.replace(corner, "vec4 corner = vec4(point, key.w);")}


def time_cases(folder: str, sizes, seconds: float, frames: int, out_json: str | None) -> dict:
    sys.path.insert(0, folder)
    import sdfgl as gl  # sdflang/gl.py, copied by bundle
    import numpy as np

    with open(os.path.join(folder, "cases.json")) as f:
        cases = json.load(f)
    print(json.dumps({"renderer": gl.renderer_name()}), flush=True)
    renderers, edge_share = {}, {}
    for size in sizes:
        for case in cases:
            with open(os.path.join(folder, case["shader"])) as f:
                glsl = f.read()
            key = f"{case['scene']}.{case['variant']}@{size[0]}x{size[1]}"
            start = time.perf_counter()
            renderer = gl.ShadertoyRenderer(glsl, size)
            renderer.bind_inputs(gl.ShadertoyInputs())
            renderer.draw()
            renderer.ctx.finish()
            renderers[key] = renderer
            if case["variant"].startswith("adaptive"):
                flags = gl.render_shadertoy(_edge_flag_shader(glsl), size, gl.ShadertoyInputs(), float_output=True)
                edge_share[key] = float((flags[..., 0] > 0.5).mean())
            print(json.dumps({"case": key, "link_and_first_frame_s": round(time.perf_counter() - start, 3),
                              "edge_share": edge_share.get(key)}), flush=True)
    gpu = {key: [] for key in renderers}
    wall = {key: [] for key in renderers}
    deadline = time.perf_counter() + seconds
    rounds = 0
    while rounds < 2 or (time.perf_counter() < deadline and rounds < 200):
        for key, renderer in renderers.items():
            for _ in range(frames):
                query = renderer.ctx.query(time=True)
                start = time.perf_counter()
                with query:
                    renderer.draw()
                renderer.ctx.finish()
                wall[key].append((time.perf_counter() - start) * 1e3)
                gpu[key].append(query.elapsed / 1e6)
        rounds += 1
    summary = {}
    for key in renderers:
        summary[key] = {"gpu_ms": float(np.median(gpu[key])), "wall_ms": float(np.median(wall[key])),
                        "frames": len(gpu[key]), "edge_share": edge_share.get(key)}
    for key, row in summary.items():
        base = summary[re.sub(r"\.[a-z_0-9]+@", ".aa1@", key)]
        row["gpu_ratio"] = row["gpu_ms"] / base["gpu_ms"] if base["gpu_ms"] > 0 else None
        row["wall_ratio"] = row["wall_ms"] / base["wall_ms"]
    result = {"renderer": gl.renderer_name(), "rounds": rounds, "frames_per_round": frames, "summary": summary}
    print(json.dumps(result, indent=1), flush=True)
    if out_json:
        with open(out_json, "w") as f:
            json.dump(result, f, indent=1)
    return result


def count_cases(sizes, out_json: str | None) -> dict:
    sys.path.insert(0, os.path.join(REPO, "tests"))
    from look_counts import evaluations

    rows = {}
    for scene in SCENES:
        text = _scene_text(scene)
        for size in sizes:
            for name, head in VARIANTS.items():
                glsl = _compile(text.replace("look(aa: 2", head))
                rows[f"{scene}.{name}@{size[0]}x{size[1]}"] = float(evaluations(glsl, size=size).mean())
                print(json.dumps({"case": f"{scene}.{name}@{size[0]}x{size[1]}", "evaluations_per_pixel":
                                  round(rows[f"{scene}.{name}@{size[0]}x{size[1]}"], 3)}), flush=True)
    if out_json:
        with open(out_json, "w") as f:
            json.dump({"evaluations_per_pixel": rows}, f, indent=1)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("bundle")
    b.add_argument("folder")
    b.add_argument("--old")
    b.add_argument("--what-if", action="store_true", help="add the cost-splitting variants of the adaptive shader")
    t = sub.add_parser("time")
    t.add_argument("folder")
    t.add_argument("--sizes", default="1920x1080,1280x720")
    t.add_argument("--seconds", type=float, default=60.0)
    t.add_argument("--frames", type=int, default=3, help="frames of each case per round")
    t.add_argument("--json")
    r = sub.add_parser("record")
    r.add_argument("times")
    r.add_argument("note")
    c = sub.add_parser("count")
    c.add_argument("--sizes", default="1920x1080,1280x720")
    c.add_argument("--json")
    args = parser.parse_args()
    if args.command == "bundle":
        bundle(args.folder, args.old, args.what_if)
        return
    if args.command == "record":
        record(args.times, args.note)
        return
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")]
    if args.command == "count":
        count_cases(sizes, args.json)
    else:
        time_cases(args.folder, sizes, args.seconds, args.frames, args.json)


if __name__ == "__main__":
    main()
