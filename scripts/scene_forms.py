#!/usr/bin/env python3
"""The forms of the scene function against scene size (issue 13): measure, and report.

    python scripts/scene_forms.py run --out docs/accuracy/cpu                 # here: llvmpipe, 320x180
    python scripts/scene_forms.py prepare BUNDLE                               # here: the GPU's cases
    python BUNDLE/scene_forms.py time BUNDLE --out $OUT --size 1920x1080      # on the GPU machine
    python scripts/scene_forms.py record $OUT/scene_forms.json "NOTE"         # here: keep the GPU run

The scene: a union of N small primitives (spheres, boxes, tori on a grid facing the camera,
``sdflang.compile_bench.grid_primitives``) over a plane, with figure 4.5's material and two lights
with hard shadows, in the thesis's look, compiled as the full Shadertoy shader in each
``marcher(form: ...)``, for N = 1, 10, 100, 1,000 and 10,000.

``prepare`` compiles every case with this copy of sdflang (its time is sdflang's compile time),
writes BUNDLE/cases/FORM_N.glsl and BUNDLE/manifest.json (each case's N, form, compile time and
GLSL size), the thesis's own figure 4.5 shader (docs/accuracy/scenes/thesis_fig4_5.glsl) as the
baseline, and copies this script and sdflang/gl.py (as sdf_gl.py) beside them: ``time`` needs
nothing but moderngl and numpy.

``time`` takes each N in a process of its own, with the drivers' shader caches off (Mesa's and
NVIDIA's: a cached program links in no time): the baseline first, then each form in turn, the
driver's compile and link (creating the program) and the first frame (drivers that compile
lazily do it here); then frames of all of them interleaved, one of each in turn, so that a change
of the machine's load falls on every form alike (GPU: GL timer queries; a CPU rasterizer: the
process's CPU time around draw + finish, as the machine is shared). A step that takes longer
than ``--timeout`` seconds is stopped and its case reported as timed out; the other forms of that
N go on in a new process. It writes OUT/scene_forms.json (the format is :func:`document`'s).
``run`` is ``prepare`` and ``time`` on this machine into OUT/scene_forms.json; ``record`` copies a
GPU run to docs/accuracy/gpu/scene_forms.json with a note. :func:`report_lines` (called by
scripts/accuracy_report.py) writes the big-scenes section of docs/accuracy.md from those files.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import queue
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Optional

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
THESIS_FIG45 = ROOT / "docs" / "accuracy" / "scenes" / "thesis_fig4_5.glsl"
BASELINE = "thesis_fig45"
HEADER = """// {count} primitives over a plane, figure 4.5's material and lights (scripts/scene_forms.py)
material 0 = material(color: (1, 1, 1), ambient: 0.2, diffuse: 1, specular: 1, shininess: 3)
light point(position: (3, 3, 1), shadow: hard)
light directional(direction: (-1, 0, 0), shadow: hard)
look(style: thesis)
marcher(form: {form})
"""
NO_CACHE = {"MESA_SHADER_CACHE_DISABLE": "true", "MESA_GLSL_CACHE_DISABLE": "true", "__GL_SHADER_DISK_CACHE": "0"}
COUNTS = (1, 10, 100, 1000, 10000)
FORMS = ("flat", "tree", "loop", "grid")
CPU_RENDERERS = ("llvmpipe", "softpipe", "swrast", "lavapipe", "swiftshader")
MAX_ROUNDS = 10


def scene_text(count: int, form: str) -> str:
    """The scene of N primitives: their grid (z = 0.5, within 0.4 of the axis) over the ground
    y = -0.5, seen from the default eye (0, 0, -1). (Until this was fixed the plane was
    ``plane((0, 1, 0), 0.5)``, the half-space y < 0.5: the eye was inside it and every march
    started inside the solid.)"""
    from sdflang.compile_bench import grid_primitives

    shapes = ",\n".join(grid_primitives(count))
    return HEADER.format(count=count, form=form) + f"union(\n    plane((0, 1, 0), -0.5),\n{shapes}\n)\n"


def case_name(count: int, form: str) -> str:
    return f"{form}_{count:05d}"


def _commit() -> Optional[str]:
    """The commit of this copy of sdflang, marked where sdflang/ has uncommitted changes."""
    done = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    if done.returncode != 0 or not done.stdout.strip():
        return None
    changed = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "sdflang"], capture_output=True, text=True)
    return done.stdout.strip() + (" with uncommitted changes" if changed.stdout.strip() else "")


def prepare(bundle: Path, counts=COUNTS, forms=FORMS, repeat: int = 3) -> dict:
    """Compile every case into ``bundle`` (see the module's doc; sdflang's compile time is the
    fastest of ``repeat`` compiles); returns the manifest."""
    import sdflang

    cases_dir = bundle / "cases"
    cases_dir.mkdir(parents=True, exist_ok=True)
    cases = []
    sdflang.compile(scene_text(1, "flat"))  # the first compile loads the grammar and the templates
    for count in counts:
        for form in forms:
            text = scene_text(count, form)
            took = float("inf")
            for _ in range(repeat):
                start = time.perf_counter()
                glsl = sdflang.compile(text).glsl
                took = min(took, time.perf_counter() - start)
            name = case_name(count, form)
            (cases_dir / f"{name}.glsl").write_text(glsl)
            cases.append({"name": name, "n": count, "form": form, "compile_s": round(took, 4),
                          "glsl_bytes": len(glsl.encode()), "glsl_lines": glsl.count("\n") + 1})
            print(f"{name}: {len(glsl) / 1000:.1f} KB, sdflang {took:.3f} s", file=sys.stderr, flush=True)
    shutil.copy(THESIS_FIG45, cases_dir / f"{BASELINE}.glsl")
    manifest = {"commit": _commit(), "sdflang": sdflang.__version__, "cases": cases}
    (bundle / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    if Path(__file__).resolve() != (bundle / "scene_forms.py").resolve():
        shutil.copy(Path(__file__).resolve(), bundle / "scene_forms.py")
        shutil.copy(ROOT / "sdflang" / "gl.py", bundle / "sdf_gl.py")
    return manifest


# --- timing (runs where only moderngl, numpy and the bundle are) -------------------------------


def _gl(bundle: Path):
    """The bundle's copy of sdflang/gl.py."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("sdf_gl", bundle / "sdf_gl.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["sdf_gl"] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def _emit(item: dict) -> None:
    print(json.dumps(item), flush=True)


def command_frames(bundle: Path, names: list[str], size: tuple[int, int], seconds: float) -> int:
    """One process: link the baseline and ``names`` in turn (a line each), then frames of all of
    them interleaved (a line a round)."""
    gl = _gl(bundle)
    renderer_name = gl.renderer_name()
    cpu = any(word in renderer_name.lower() for word in CPU_RENDERERS)
    _emit({"renderer": renderer_name, "clock": "cpu-time" if cpu else "gl-timer-query"})
    renderers = {}
    for name in [BASELINE] + names:
        _emit({"start": name, "load": round(os.getloadavg()[0], 2)})
        source = (bundle / "cases" / f"{name}.glsl").read_text()
        start = time.perf_counter()
        renderer = gl.ShadertoyRenderer(source, size)
        _emit({"linked": name, "link_s": round(time.perf_counter() - start, 4)})
        renderer.bind_inputs(gl.ShadertoyInputs())
        start = time.perf_counter()
        renderer.draw()
        renderer.ctx.finish()
        renderers[name] = renderer
        _emit({"drawn": name, "first_frame_s": round(time.perf_counter() - start, 4)})
    deadline = time.perf_counter() + seconds
    for round_number in range(MAX_ROUNDS):
        if round_number >= 2 and time.perf_counter() > deadline:
            break
        frame = {}
        for name, renderer in renderers.items():
            if cpu:
                used = time.process_time()
                renderer.draw()
                renderer.ctx.finish()
                frame[name] = (time.process_time() - used) * 1e3
            else:
                query = renderer.ctx.query(time=True)
                with query:
                    renderer.draw()
                renderer.ctx.finish()
                frame[name] = query.elapsed / 1e6
        _emit({"round": frame, "load": round(os.getloadavg()[0], 2)})
    for renderer in renderers.values():
        renderer.release()
    _emit({"done": True})
    return 0


def _lines(process: subprocess.Popen) -> queue.Queue:
    lines: queue.Queue = queue.Queue()

    def read() -> None:
        for line in process.stdout:
            lines.put(line)
        lines.put(None)

    threading.Thread(target=read, daemon=True).start()
    return lines


def _frames_of(bundle: Path, names: list[str], size: tuple[int, int], seconds: float, timeout: float) -> dict:
    """Run :func:`command_frames` for ``names``, restarting it without a case whose link or first
    frame fails or takes longer than ``timeout``; returns name -> its figures (and ``error`` where
    a step failed), and the renderer and clock under ``None``."""
    results: dict = {}
    pending = list(names)
    environment = {**os.environ, **NO_CACHE}
    while True:
        command = [sys.executable, str(bundle / "scene_forms.py"), "frames", str(bundle), *pending,
                   "--size", f"{size[0]}x{size[1]}", "--seconds", str(seconds)]
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=environment)
        lines = _lines(process)
        current, rounds, stopped = None, [], None
        while True:
            try:
                line = lines.get(timeout=timeout)
            except queue.Empty:
                stopped = f"timed out after {timeout:g} s"
                process.kill()
                break
            if line is None:
                break
            item = json.loads(line)
            if "renderer" in item:
                results[None] = item
            elif "start" in item:
                current = item["start"]
                results.setdefault(current, {})["load"] = item["load"]
            elif "linked" in item:
                results[item["linked"]]["link_s"] = item["link_s"]
            elif "drawn" in item:
                results[item["drawn"]]["first_frame_s"] = item["first_frame_s"]
                current = None
            elif "round" in item:
                rounds.append(item)
        process.wait()
        error = process.stderr.read().strip().splitlines()
        reason = stopped or (error[-1][:300] if error else f"exit status {process.returncode}")
        if rounds:
            for name in rounds[0]["round"]:
                values = sorted(item["round"][name] for item in rounds)
                results[name].update(ms_min=round(values[0], 4), ms_median=round(values[len(values) // 2], 4),
                                     frames=len(values), frame_load=[item["load"] for item in rounds])
            return results
        if current is None:  # every case linked and drew its first frame: the frames failed
            for name in [BASELINE] + pending:
                results.setdefault(name, {})["error"] = f"frames: {reason}"
            return results
        step = "first frame" if "link_s" in results[current] else "driver compile + link"
        results[current]["error"] = f"{step}: {reason}"
        if current == BASELINE:
            return results
        pending = [name for name in pending if name != current]
        if not pending:
            return results


def document(bundle: Path, size: tuple[int, int], seconds: float, timeout: float, note: str = "",
             counts: Optional[tuple[int, ...]] = None, progress=None) -> dict:
    """Time every case of ``bundle``. The JSON of a device's run (docs/accuracy/DEVICE/scene_forms.json)::

        {"renderer": "...", "clock": "gl-timer-query" | "cpu-time", "size": [w, h],
         "measured": "YYYY-MM-DD HH:MM UTC", "commit": "...", "note": "...",
         "load": {"start": [1, 5, 15 min], "end": [...]},    # os.getloadavg()
         "baseline": [{"n": N, "ms_min": ..., "ms_median": ..., "frames": ...}, ...],  # per N's process
         "cases": [{"n": N, "form": "flat", "compile_s": ..., "glsl_bytes": ..., "glsl_lines": ...,
                    "link_s": ..., "first_frame_s": ..., "ms_min": ..., "ms_median": ..., "frames": ...,
                    "load": ...} | {..., "error": "link: timed out after 300 s"}, ...]}

    ``compile_s`` is sdflang's compile time (where ``prepare`` ran), ``link_s`` the driver's
    compile and link, ``first_frame_s`` the first frame, ``ms_min`` and ``ms_median`` the fastest
    and the median frame in milliseconds. ``counts``: the bundle's Ns to time (all where None);
    ``progress(document)`` is called after each N with the figures so far."""
    manifest = json.loads((bundle / "manifest.json").read_text())
    started = datetime.datetime.now(datetime.timezone.utc)
    load = [round(v, 2) for v in os.getloadavg()]
    chosen_counts = sorted({case["n"] for case in manifest["cases"] if counts is None or case["n"] in counts})
    cases, baseline, device = [], [], {}

    def result() -> dict:
        return {"renderer": device.get("renderer", "?"), "clock": device.get("clock", "?"), "size": list(size),
                "measured": started.strftime("%Y-%m-%d %H:%M UTC"), "commit": manifest.get("commit"), "note": note,
                "load": {"start": load, "end": [round(v, 2) for v in os.getloadavg()]},
                "baseline": baseline, "cases": cases}

    for count in chosen_counts:
        chosen = [case for case in manifest["cases"] if case["n"] == count]
        results = _frames_of(bundle, [case["name"] for case in chosen], size, seconds, timeout)
        device = results.get(None) or device
        base = results.get(BASELINE, {})
        baseline.append({"n": count, **{k: base[k] for k in ("ms_min", "ms_median", "frames", "error") if k in base}})
        for case in chosen:
            figures = results.get(case["name"], {"error": "not run"})
            row = {key: case[key] for key in ("n", "form", "compile_s", "glsl_bytes", "glsl_lines")}
            row.update({key: figures[key] for key in ("link_s", "first_frame_s", "ms_min", "ms_median", "frames",
                                                       "load", "error") if key in figures})
            cases.append(row)
            print(_line(row), file=sys.stderr, flush=True)
        if progress is not None:
            progress(result())
    return result()


def _line(row: dict) -> str:
    head = f"{row['n']} {row['form']}: GLSL {row['glsl_bytes'] / 1000:.1f} KB, sdflang {row['compile_s']:.3f} s"
    if "ms_min" not in row:
        return f"{head}, {row.get('error', 'no frames')}"
    return (f"{head}, link {row['link_s']:.2f} s, first frame {row['first_frame_s']:.2f} s, "
            f"{row['ms_min']:.2f} ms/frame (median {row['ms_median']:.2f}, {row['frames']} frames)")


def _size(text: str) -> tuple[int, int]:
    width, height = (int(v) for v in text.split("x"))
    return width, height


def _writer(out: Path):
    """A ``progress`` callback that (re)writes OUT/scene_forms.json: a run stopped midway keeps
    the Ns it finished."""
    out.mkdir(parents=True, exist_ok=True)

    def write(result: dict) -> None:
        (out / "scene_forms.json").write_text(json.dumps(result, indent=1) + "\n")

    return write


def command_time(args) -> int:
    bundle = Path(args.bundle).resolve()
    out = Path(args.out or os.environ.get("OUT", "."))
    write = _writer(out)
    result = document(bundle, _size(args.size), args.seconds, args.timeout, args.note,
                      _counts(args.counts) if args.counts else None, write)
    write(result)
    print(f"{out / 'scene_forms.json'}: {len(result['cases'])} cases on {result['renderer']}", file=sys.stderr)
    return 0


def command_run(args) -> int:
    write = _writer(Path(args.out))
    with tempfile.TemporaryDirectory() as folder:
        bundle = Path(folder)
        prepare(bundle, _counts(args.counts), _forms(args.forms))
        write(document(bundle, _size(args.size), args.seconds, args.timeout, args.note, progress=write))
    return 0


def command_record(args) -> int:
    """Keep ``times`` (a ``time`` run) as the device's scene_forms.json; where that file holds a run
    on the same renderer at the same size, the new cases replace its cases of the same N and
    form and the rest are kept (a run split over several calls)."""
    run = json.loads(Path(args.times).read_text())
    if not run.get("cases"):
        raise SystemExit(f"{args.times}: no cases")
    target = Path(args.target)
    target.parent.mkdir(parents=True, exist_ok=True)
    old = json.loads(target.read_text()) if target.exists() else None
    run["note"] = args.note
    if old and old["renderer"] == run["renderer"] and old["size"] == run["size"]:
        new = {(row["n"], row["form"]) for row in run["cases"]}
        timed = {row["n"] for row in run["baseline"]}
        run["cases"] = sorted([row for row in old["cases"] if (row["n"], row["form"]) not in new] + run["cases"],
                              key=lambda row: (row["n"], FORMS.index(row["form"]) if row["form"] in FORMS else 99))
        run["baseline"] = sorted([row for row in old["baseline"] if row["n"] not in timed] + run["baseline"],
                                 key=lambda row: row["n"])
        if old.get("measured") != run.get("measured"):
            run["measured"] = f"{old['measured']} and {run['measured']}"
        if old.get("note") and old["note"] != args.note:
            run["note"] = f"{old['note']}; {args.note}"
    target.write_text(json.dumps(run, indent=1) + "\n")
    print(f"{target}: {len(run['cases'])} cases on {run['renderer']}")
    return 0


def _counts(text: str) -> tuple[int, ...]:
    return tuple(int(v) for v in text.split(","))


def _forms(text: str) -> tuple[str, ...]:
    return tuple(v.strip() for v in text.split(","))


# --- report -----------------------------------------------------------------------------------


def _load(folder: Optional[str]) -> Optional[dict]:
    path = Path(folder) / "scene_forms.json" if folder else None
    return json.loads(path.read_text()) if path and path.exists() else None


def _find(run: dict, count: int, form: str) -> Optional[dict]:
    for row in run["cases"]:
        if row["n"] == count and row["form"] == form and "ms_min" in row:
            return row
    return None


def _table(run: dict) -> list[str]:
    out = ["| primitives | form | GLSL KB | sdflang s | driver compile + link s | first frame s | ms per frame "
           "(fastest) | median | × flat |",
           "|---:|---|---:|---:|---:|---:|---:|---:|---:|"]
    for row in run["cases"]:
        head = f"| {row['n']:,} | {row['form']} | {row['glsl_bytes'] / 1000:.1f} | {row['compile_s']:.3f} |"
        if "ms_min" not in row:
            done = [f"{row[key]:.2f}" for key in ("link_s", "first_frame_s") if key in row]
            cells = done + [row.get("error", "no frames")] + [""] * (4 - len(done))
            out.append(f"{head} {' | '.join(cells)} |")
            continue
        flat = _find(run, row["n"], "flat")
        ratio = f"{row['ms_min'] / flat['ms_min']:.2f}" if flat else ""
        out.append(f"{head} {row['link_s']:.2f} | {row['first_frame_s']:.2f} | {row['ms_min']:.2f} | "
                   f"{row['ms_median']:.2f} | {ratio} |")
    return out


def _goals(run: dict, gpu: bool) -> list[str]:
    one = _find(run, 1, "flat")
    out = []
    for form in ("grid", "loop", "tree"):
        row, flat = _find(run, 1000, form), _find(run, 1000, "flat")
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
            parts.append(f"{speedup:.1f}x faster than flat ({'met' if speedup >= 20 else 'not met'}: ≥ 20x)"
                         if gpu else f"frame {1 / speedup:.2f}x flat's")
        out.append(f"- 1,000 primitives, {form}: " + "; ".join(parts) + ".")
    for form in FORMS:
        row = _find(run, 10000, form)
        if row and not gpu:
            startup = row["link_s"] + row["first_frame_s"]
            out.append(f"- 10,000 primitives (20,002 nodes), {form}: driver compile + link {row['link_s']:.1f} s "
                       f"({'met' if row['link_s'] < 30 else 'not met'}: the goal is < 30 s for a 10,000-node scene), "
                       f"{startup:.1f} s with the first frame.")
        small, large = _find(run, 100, form), _find(run, 10000, form)
        if small and large and gpu:
            out.append(f"- Growth from 100 to 10,000 primitives, {form}: {large['ms_min'] / small['ms_min']:.1f}x the "
                       f"frame for 100x the primitives.")
    return out


def _plot(runs: dict[str, dict], path: Path) -> bool:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    measured = {device: run for device, run in runs.items() if run}
    if not measured:
        return False
    figure, axes = plt.subplots(1, 2, figsize=(10, 4))
    styles = {"CPU": "-", "GPU": "--"}
    for device, run in measured.items():
        for form in FORMS:
            rows = [row for row in run["cases"] if row["form"] == form and "ms_min" in row]
            if not rows:
                continue
            counts = [row["n"] for row in rows]
            colour = f"C{FORMS.index(form)}"
            axes[0].plot(counts, [row["ms_min"] for row in rows], styles[device], color=colour, marker="o",
                         label=f"{form} ({device})")
            axes[1].plot(counts, [row["link_s"] + row["first_frame_s"] for row in rows], styles[device], color=colour,
                         marker="o", label=f"{form} ({device})")
    for axis, label in zip(axes, ("ms per frame (fastest)", "driver compile + link + first frame, s")):
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel("primitives")
        axis.set_ylabel(label)
        axis.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(figure)
    return True


def report_lines(folders: dict[str, Optional[str]], figures: Optional[Path] = None) -> list[str]:
    """The big-scenes section of docs/accuracy.md from each device folder's scene_forms.json (and
    its plot, docs/accuracy/scene_forms.png, where ``figures`` is given)."""
    runs = {device: _load(folder) for device, folder in folders.items()}
    lines = ["## Big scenes: the forms of the scene function against scene size", "",
             "A union of N small primitives (spheres, boxes, tori on a grid facing the camera, "
             "`sdflang.compile_bench.grid_primitives`) over the ground y = -0.5, with figure 4.5's material and two "
             "lights with "
             "hard shadows, in the thesis's look, compiled as the full Shadertoy shader in each `marcher(form: ...)`: "
             "`flat` (one accumulating line per operand), `tree` (a bounding volume hierarchy as nested "
             "box tests, `sdflang/bvh.py`), `loop` (operands of one kind as constant arrays and a loop, "
             "`sdflang/instances.py`) and `grid` (a grid of cells over the operands' boxes as constant data and short "
             "loops, `sdflang/cull_grid.py`); a union of fewer than 8 operands (tree), 8 of a kind (loop) or 16 "
             "(grid) is flat. The default, `marcher(form: auto)`, is the grid in the Shadertoy shader for unions of "
             "200 operands or more, from these measurements and those between 100 and 500 primitives quoted at "
             "`AUTO_GRID_OPERANDS` in sdflang/march_plan.py (and flat for smaller unions, `--target sdf` and 2D "
             "scenes). Until 66a144d the ground was `plane((0, 1, 0), 0.5)`, the half-space y < 0.5: the eye was "
             "inside the solid, every march started inside it and the culled forms skipped every group, so the "
             "tables measured before then do not measure culling. "
             "Measured by `scripts/scene_forms.py`: sdflang's compile time, the GLSL's size, and, "
             "in a process of its own for "
             "each N with the drivers' shader caches off, the driver's compile and link (creating the program), the "
             "first frame (drivers that compile lazily do it here), and the frame time, the fastest and the median of "
             "frames of all the forms of that N interleaved (GPU: GL timer queries; llvmpipe: the process's CPU "
             "time around draw + finish, over both cores, as the machine is shared). The thesis's own figure 4.5 "
             "shader is timed in each process as the baseline. A step that ran past the time limit is reported as "
             "such; no figure is estimated.", "",
             "The grid form keeps its constant arrays within the space drivers keep constant data in "
             "(`sdflang.cull_grid.MAX_DATA`: 4,000 vec4, 16,000 numbers; llvmpipe's fragment uniform space is "
             "16,384 numbers, Direct3D 11's immediate constant buffer 4,096 vec4): past it Mesa keeps the arrays "
             "as temporaries that every invocation fills, and its link of the grid at 4,999 primitives (7,069 vec4) "
             "ran past 120 s where 3,000 primitives (3,992 vec4) linked in 3.7 s. The operands past the budget "
             "(7,500 of 10,000 primitives) are lines of code after the grids, through a bounding volume hierarchy "
             "(`sdflang.cull_grid.OVERFLOW_LEAF`: leaves of 16, up to eight parts a group); `grid before 66a144d` "
             "is the grid with them as flat lines, evaluated at every point. Primitive evaluations per scene "
             "evaluation (`render --view cost`, the primary march and the normal, 320x180 on llvmpipe, measured "
             "with the CPU table below): 1,000 primitives flat 1,001, tree 33.6, grid 2.3; 10,000 primitives flat "
             "10,001, grid 107, grid before 66a144d 7,502. The loop form's arrays share the same budget (`sdflang.cull_grid.scene_loops`), as vec4 "
             "rows: Mesa builds a constant array of structs, the loop form's rows until this run, element by element "
             "in every invocation (1,000 primitives: 127 s to the first frame). On llvmpipe the loop's frame stays "
             "slower than flat's at 1,000 primitives and more: llvmpipe reads an element indexed by the loop's "
             "counter lane by lane.", ""]
    if figures is not None and _plot(runs, figures / "scene_forms.png"):
        lines += ["![frame time and start-up time against scene size, per form](accuracy/scene_forms.png)", ""]
    for device in ("CPU", "GPU"):
        run = runs.get(device)
        if not run:
            lines += [f"### {device}: not measured on a {'GPU' if device == 'GPU' else 'CPU'}", "",
                      f"No `scene_forms.json` in docs/accuracy/{device.lower()}/ when this report was generated "
                      f"(`scripts/scene_forms.py`'s module doc says how to make one); none of its figures are "
                      "estimated.", ""]
            continue
        start, end = run["load"]["start"], run["load"]["end"]
        lines += [f"### {device}: `{run['renderer']}`, {run['size'][0]}x{run['size'][1]}", "",
                  f"Measured {run['measured']} (sdflang at {run.get('commit') or 'an unrecorded commit'}), "
                  f"times by {'GL timer queries' if run['clock'] == 'gl-timer-query' else 'the process CPU time'}; "
                  f"load average (1 min) {start[0]:.2f} at the start, {end[0]:.2f} at the end"
                  + (f". {run['note']}" if run.get("note") else "") + "."
                  + (" sdflang's compile times are those of `prepare`, on the machine that compiled the shaders."
                     if device == "GPU" else ""), ""]
        base = [row for row in run["baseline"] if "ms_min" in row]
        if base:
            lines += ["The thesis's figure 4.5 shader in the same processes: "
                      + ", ".join(f"{row['ms_min']:.2f}" for row in base) + " ms per frame (fastest, one per N).", ""]
        lines += _table(run) + [""]
        goals = _goals(run, gpu=device == "GPU")
        if goals:
            lines += ["Issue 13's goals (reported, not tested):", ""] + goals + [""]
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)

    def timing(command, size: str) -> None:
        command.add_argument("--size", default=size)
        command.add_argument("--seconds", type=float, default=20.0,
                             help="time to spend on each N's frames (2 to 10 rounds)")
        command.add_argument("--timeout", type=float, default=300.0, help="seconds a step (a link, a frame) may take")
        command.add_argument("--note", default="")

    run = commands.add_parser("run", help="prepare and time every case here, into OUT/scene_forms.json")
    run.add_argument("--out", required=True)
    run.add_argument("--counts", default=",".join(map(str, COUNTS)))
    run.add_argument("--forms", default=",".join(FORMS))
    timing(run, "320x180")
    prepare_command = commands.add_parser("prepare", help="compile every case into BUNDLE")
    prepare_command.add_argument("bundle")
    prepare_command.add_argument("--counts", default=",".join(map(str, COUNTS)))
    prepare_command.add_argument("--forms", default=",".join(FORMS))
    time_command = commands.add_parser("time", help="time BUNDLE's cases, into OUT/scene_forms.json (default $OUT)")
    time_command.add_argument("bundle")
    time_command.add_argument("--out")
    time_command.add_argument("--counts", help="the Ns to time (default: all the bundle's)")
    timing(time_command, "1920x1080")
    record = commands.add_parser("record", help="keep a GPU run as docs/accuracy/gpu/scene_forms.json")
    record.add_argument("times")
    record.add_argument("note")
    record.add_argument("--target", default=str(ROOT / "docs" / "accuracy" / "gpu" / "scene_forms.json"))
    frames = commands.add_parser("frames", help="(internal) link and time some cases in one process")
    frames.add_argument("bundle")
    frames.add_argument("names", nargs="*")
    frames.add_argument("--size", default="320x180")
    frames.add_argument("--seconds", type=float, default=20.0)
    args = parser.parse_args(argv)
    if args.command == "prepare":
        prepare(Path(args.bundle), _counts(args.counts), _forms(args.forms))
        return 0
    if args.command == "frames":
        return command_frames(Path(args.bundle), args.names, _size(args.size), args.seconds)
    return {"run": command_run, "time": command_time, "record": command_record}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
