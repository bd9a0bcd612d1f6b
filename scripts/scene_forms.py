#!/usr/bin/env python3
"""The forms of the scene function against scene size (issue 13): measure, and report.

    python scripts/scene_forms.py run --out docs/accuracy/cpu --size 320x180     # here: llvmpipe
    python scripts/scene_forms.py run --out $OUT --size 1920x1080 --plan gpu     # on the GPU machine

The scene: a union of N small primitives (spheres, boxes, tori on a grid facing the camera,
``sdflang.compile_bench.grid_primitives``) over a plane, with figure 4.5's material and two lights
with hard shadows, in the thesis's look, compiled as the full Shadertoy shader in each
``marcher(form: ...)``. Each case runs in a process of its own, with the drivers' shader caches
off (Mesa's and NVIDIA's: a cached program links in no time), and prints one JSON line: sdflang's
compile time, the GLSL's size, the driver's compile and link (creating the program), the first
frame (drivers that compile lazily do it here) and the frame time (GPU: GL timer queries;
llvmpipe: the process's CPU time around draw + finish, as the machine is shared), the fastest
and the median of the frames. Figure 4.5's own shader is timed between the cases as the
baseline. ``run`` appends to OUT/scene_forms.jsonl; :func:`report_lines` (called by
scripts/accuracy_report.py) writes the big-scenes section of docs/accuracy.md from those files.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Optional

ROOT = Path(__file__).resolve().parent.parent
FIG45 = ROOT / "examples" / "thesis" / "fig04_05_shadows.sdf"
HEADER = """// {count} primitives over a plane, figure 4.5's material and lights (scripts/scene_forms.py)
material 0 = material(color: (1, 1, 1), ambient: 0.2, diffuse: 1, specular: 1, shininess: 3)
light point(position: (3, 3, 1), shadow: hard)
light directional(direction: (-1, 0, 0), shadow: hard)
look(style: thesis)
marcher(form: {form})
"""
NO_CACHE = {"MESA_SHADER_CACHE_DISABLE": "true", "MESA_GLSL_CACHE_DISABLE": "true", "__GL_SHADER_DISK_CACHE": "0"}

# (primitives, form, grid parameters): the cases of each plan, in the order run (figure 4.5
# between them). A grid parameter left out is the default.
PLANS = {
    "gpu": [(1, "flat", {}), (10, "flat", {}), (100, "flat", {}), (100, "grid", {}), (1000, "grid", {}),
            (1000, "grid", {"per_cell": 1.0}), (1000, "grid", {"per_cell": 4.0}),
            (1000, "grid", {"reach": 0.1}), (1000, "grid", {"reach": 0.5}), (100, "tree", {}), (1000, "tree", {}),
            (1000, "flat", {}), (10000, "grid", {}), (10000, "grid", {"per_cell": 4.0})],
    "cpu": [(1, "flat", {}), (10, "flat", {}), (100, "flat", {}), (1000, "flat", {}),
            (100, "grid", {}), (1000, "grid", {}), (10000, "grid", {}),
            (1000, "grid", {"per_cell": 1.0}), (1000, "grid", {"per_cell": 4.0}),
            (1000, "grid", {"reach": 0.1}), (1000, "grid", {"reach": 0.5}), (100, "tree", {})],
}


def scene_text(count: int, form: str) -> str:
    from sdflang.compile_bench import grid_primitives

    shapes = ",\n".join(grid_primitives(count))
    return HEADER.format(count=count, form=form) + f"union(\n    plane((0, 1, 0), 0.5),\n{shapes}\n)\n"


def measure(text: str, size: tuple[int, int], seconds: float) -> dict:
    """Compile ``text`` and time it on this process's GL device."""
    import sdflang
    from sdflang import gl
    from sdflang.bench import choose_clock

    start = time.perf_counter()
    glsl = sdflang.compile(text).glsl
    compile_s = time.perf_counter() - start
    start = time.perf_counter()
    renderer = gl.ShadertoyRenderer(glsl, size)
    link_s = time.perf_counter() - start
    renderer.bind_inputs(gl.ShadertoyInputs())
    start = time.perf_counter()
    renderer.draw()
    renderer.ctx.finish()
    first_s = time.perf_counter() - start
    clock = choose_clock("auto")
    frames = max(2, min(10, int(seconds / max(first_s, 1e-3))))
    times = []
    for _ in range(frames):
        if clock == "gl-timer-query":
            query = renderer.ctx.query(time=True)
            with query:
                renderer.draw()
            renderer.ctx.finish()
            times.append(query.elapsed / 1e6)
        else:
            cpu = time.process_time()
            renderer.draw()
            renderer.ctx.finish()
            times.append((time.process_time() - cpu) * 1e3)
    renderer.release()
    times.sort()
    return {"renderer": gl.renderer_name(), "clock": clock, "compile_s": compile_s, "glsl_bytes": len(glsl.encode()),
            "glsl_lines": glsl.count("\n") + 1, "link_s": link_s, "first_frame_s": first_s, "frames": frames,
            "ms_min": times[0], "ms_median": times[len(times) // 2]}


def command_case(args) -> int:
    from sdflang import cull_grid

    case = json.loads(args.case)
    if "per_cell" in case:
        cull_grid.OPERANDS_PER_CELL = case["per_cell"]
    if "reach" in case:
        cull_grid.REACH = case["reach"]
    size = tuple(int(v) for v in args.size.split("x"))
    text = FIG45.read_text() if case["scene"] == "fig45" else scene_text(case["n"], case["form"])
    print(json.dumps({**case, "size": size, **measure(text, size, args.seconds)}), flush=True)
    return 0


def _run_case(case: dict, args) -> dict:
    command = [sys.executable, __file__, "case", json.dumps(case), "--size", args.size, "--seconds", str(args.seconds)]
    environment = {**os.environ, **NO_CACHE, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=args.timeout, env=environment)
    except subprocess.TimeoutExpired:
        return {**case, "error": f"timed out after {args.timeout:g} s"}
    if done.returncode != 0:
        lines = [line for line in done.stderr.splitlines() if line.strip()]
        return {**case, "error": (lines[-1] if lines else f"exit status {done.returncode}")[:300]}
    return json.loads(done.stdout.strip().splitlines()[-1])


def command_run(args) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "scene_forms.jsonl"
    cases = [{"scene": "grid", "n": n, "form": form, **params} for n, form, params in PLANS[args.plan]]
    baseline = {"scene": "fig45"}
    with path.open("a") as stream:
        for number, case in enumerate([baseline] + cases + [baseline]):
            if number and number % 5 == 0 and case is not baseline:
                row = _run_case(baseline, args)
                stream.write(json.dumps(row) + "\n")
                print(_line(row), flush=True)
            row = _run_case(case, args)
            stream.write(json.dumps(row) + "\n")
            stream.flush()
            print(_line(row), flush=True)
    return 0


def _label(row: dict) -> str:
    if row.get("scene") == "fig45":
        return "figure 4.5"
    params = ", ".join(f"{k} {row[k]:g}" for k in ("per_cell", "reach") if k in row)
    return f"{row['n']} {row['form']}" + (f" ({params})" if params else "")


def _line(row: dict) -> str:
    if "error" in row:
        return f"{_label(row)}: {row['error']}"
    return (f"{_label(row)}: GLSL {row['glsl_bytes'] / 1000:.1f} KB, sdflang {row['compile_s']:.3f} s, link "
            f"{row['link_s']:.2f} s, first frame {row['first_frame_s']:.2f} s, {row['ms_min']:.2f} ms/frame "
            f"(median {row['ms_median']:.2f}, {row['frames']} frames)")


# --- report -----------------------------------------------------------------------------------


def _load(folder: Optional[str]) -> list[dict]:
    if not folder:
        return []
    path = Path(folder) / "scene_forms.jsonl"
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def _params(row: dict) -> str:
    parts = [f"{'operands a cell' if k == 'per_cell' else 'reach'} {row[k]:g}" for k in ("per_cell", "reach") if k in row]
    return f" ({', '.join(parts)})" if parts else ""


def _table(rows: list[dict]) -> list[str]:
    out = ["| primitives | form | GLSL KB | sdflang s | driver link s | first frame s | ms per frame |",
           "|---:|---|---:|---:|---:|---:|---:|"]
    for row in rows:
        if row.get("scene") == "fig45":
            continue
        head = f"| {row['n']:,} | {row['form']}{_params(row)} |"
        if "error" in row:
            out.append(f"{head} | | {row['error']} | | |")
            continue
        out.append(f"{head} {row['glsl_bytes'] / 1000:.1f} | {row['compile_s']:.3f} | {row['link_s']:.2f} | "
                   f"{row['first_frame_s']:.2f} | {row['ms_min']:.2f} |")
    return out


def _find(rows: list[dict], n: int, form: str) -> Optional[dict]:
    for row in rows:
        if row.get("n") == n and row.get("form") == form and "per_cell" not in row and "reach" not in row \
                and "error" not in row:
            return row
    return None


def _goals(rows: list[dict], gpu: bool) -> list[str]:
    one = _find(rows, 1, "flat")
    out = []
    for form in ("grid", "tree"):
        row, flat = _find(rows, 1000, form), _find(rows, 1000, "flat")
        if row is None:
            continue
        startup = row["link_s"] + row["first_frame_s"]
        limit = 2.0 if gpu else 4.0
        parts = [f"GLSL {row['glsl_bytes'] / 1000:.0f} KB ({'met' if row['glsl_bytes'] <= 80_000 else 'not met'}: ≤ 80 KB)",
                 f"driver compile + link + first frame {startup:.2f} s ({'met' if startup < limit else 'not met'}: "
                 f"< {limit:g} s)"]
        if one:
            ratio = row["ms_min"] / one["ms_min"]
            parts.append(f"frame {ratio:.1f}x the 1-primitive frame ({'met' if ratio <= 10 else 'not met'}: ≤ 10x)")
        if flat:
            speedup = flat["ms_min"] / row["ms_min"]
            parts.append(f"{speedup:.0f}x faster than flat ({'met' if speedup >= 20 else 'not met'}: ≥ 20x)"
                         if gpu else f"{speedup:.1f}x faster than flat (goal: not slower)")
        out.append(f"- 1,000 primitives, {form}: " + "; ".join(parts) + ".")
    small, large = _find(rows, 100, "grid"), _find(rows, 10000, "grid")
    if small and large:
        out.append(f"- Growth from 100 to 10,000 primitives, grid: {large['ms_min'] / small['ms_min']:.2f}x the frame "
                   f"for 100x the primitives (log10 of the count grows 2x).")
    return out


def report_lines(folders: dict[str, Optional[str]]) -> list[str]:
    """The big-scenes section of docs/accuracy.md from each device folder's scene_forms.jsonl."""
    runs = {device: _load(folder) for device, folder in folders.items()}
    if not any(runs.values()):
        return []
    lines = ["## Big scenes: the forms of the scene function against scene size", "",
             "A union of N small primitives (spheres, boxes, tori on a grid facing the camera, "
             "`sdflang.compile_bench.grid_primitives`) over a plane, with figure 4.5's material and two lights with "
             "hard shadows, compiled as the full Shadertoy shader in each `marcher(form: ...)`: `flat` (one "
             "accumulating line per operand), `grid` (a grid of cells over the operands' boxes as constant data "
             "and short loops, `sdflang/cull_grid.py`) and `tree` (a bounding volume hierarchy as nested box tests, "
             "`sdflang/bvh.py`); a union of fewer than 16 operands is flat in every form. Each case ran in its own "
             "process with the drivers' shader caches off (`scripts/scene_forms.py`): sdflang's compile, the "
             "driver's compile and link (creating the program), the first frame (drivers that compile lazily do it "
             "here) and the frame time, the fastest of the frames (GPU: GL timer queries; llvmpipe: the process's "
             "CPU time around draw + finish, as the machine is shared). Figure 4.5's own shader is timed between "
             "the cases as the baseline. Rows with an error or a timeout say so; variants of the grid's two "
             "parameters (operands a cell, reach as a share of a cell) are marked.", ""]
    for device, rows in runs.items():
        if not rows:
            lines += [f"### {device}: figures missing (no run); none are estimated.", ""]
            continue
        measured = [row for row in rows if "error" not in row]
        renderer = measured[0]["renderer"] if measured else "?"
        size = rows[0]["size"]
        lines += [f"### {device}: `{renderer}`, {size[0]}x{size[1]}", ""]
        baseline = [row["ms_min"] for row in rows if row.get("scene") == "fig45" and "error" not in row]
        if baseline:
            lines += ["Figure 4.5's shader, timed between the cases: " + ", ".join(f"{v:.3f}" for v in baseline)
                      + " ms per frame.", ""]
        lines += _table(rows) + [""]
        goals = _goals(rows, gpu=device == "GPU")
        if goals:
            lines += ["Goals (issue 13; reported, not tested):", ""] + goals + [""]
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="measure the plan's cases, appending to OUT/scene_forms.jsonl")
    run.add_argument("--out", required=True)
    run.add_argument("--size", default="320x180")
    run.add_argument("--plan", choices=sorted(PLANS), default="cpu")
    run.add_argument("--seconds", type=float, default=3.0, help="time to spend on a case's frames (2 to 10 frames)")
    run.add_argument("--timeout", type=float, default=120.0, help="seconds a case may take")
    case = commands.add_parser("case", help="measure one case (JSON), print one JSON line")
    case.add_argument("case")
    case.add_argument("--size", default="320x180")
    case.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args(argv)
    return command_run(args) if args.command == "run" else command_case(args)


if __name__ == "__main__":
    sys.exit(main())
