#!/usr/bin/env python3
"""docs/accuracy.md from real `sdflang bench` runs: what accuracy costs in time.

Two steps, so that the GPU runs can happen on another machine:

    python scripts/accuracy_report.py run --out docs/accuracy/cpu            # here: llvmpipe
    python scripts/accuracy_report.py run --out $OUT/gpu --size 1280x720     # on the GPU machine
    python scripts/accuracy_report.py report --cpu docs/accuracy/cpu --gpu docs/accuracy/gpu

`run` calls the `sdflang bench` command line once per case and keeps its JSON; `report`
reads the JSON only (every figure in the report comes from those files), draws the
plots into docs/accuracy/ and writes docs/accuracy.md. A device whose folder is missing
or empty is reported as missing, never estimated.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from sdflang import bench

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "docs" / "accuracy" / "scenes"


@dataclass(frozen=True)
class Case:
    name: str
    title: str
    scene: str  # relative to the repository root
    sweeps: tuple[str, ...]  # --sweep arguments (a grid); empty: bench's default sweep
    why: str
    scene_size: Optional[str] = None
    # The commit since which the scene's shaders are today's (the last change of its GLSL) and what
    # it changed: a device table measured at a commit before it says that its figures are of an
    # earlier shader.
    glsl_since: Optional[tuple[str, str]] = None


# The scenes' shaders are today's since these commits (tests/test_accuracy_report.py checks that each
# scene's compiled Shadertoy shader there is today's and its parent's is not).
TWIST_GLSL_SINCE = ("3fd44b6", "the twist's bound along the ray, `dTwistRay`")
FIG45_GLSL_SINCE = ("ab47247", "the shadows of its two lights marched in one loop")

CASES: tuple[Case, ...] = (
    Case("fig4_5_grid", "Figure 4.5: sphere over a plane, two lights, hard shadows — steps x epsilon",
         "examples/fig4_5_shadows.sdf", ("steps=32,64,128,256", "epsilon=1e-2,1e-3,1e-4"),
         "The thesis's lighting scene: an exact field, so the step limit and the hit threshold are the "
         "only sources of error; the plane makes rays near the horizon long.",
         glsl_since=FIG45_GLSL_SINCE),
    Case("fig4_5_effects", "Figure 4.5: what the shadows cost",
         "examples/fig4_5_shadows.sdf", ("shadows=scene,off,soft",),
         "Shadow marches add work per light; switching them off changes the picture, not the geometry.",
         glsl_since=FIG45_GLSL_SINCE),
    Case("fig4_5_normals", "Figure 4.5: the normal schemes",
         "examples/fig4_5_shadows.sdf", ("normals=tetrahedron,central,forward",),
         "The gradient for the normals: the tetrahedron (4 evaluations, the default), central differences "
         "(6) and the thesis's forward differences (4). The reference uses central differences.",
         glsl_since=FIG45_GLSL_SINCE),
    Case("fig5_27_grid", "Figure 5.27: the twisted cube — steps x epsilon",
         "examples/fig5_27_twisted_cube.sdf", ("steps=64,128,256", "epsilon=1e-2,1e-3,1e-4"),
         "A twist by k = 10 is not a distance bound: the raw field overestimates, rays overshoot. Every row marches "
         "with the default step-factor policy, `auto` (figure 6.3's case below says what it does), which corrects the "
         "field and gives the march ceil(L) = 4 times the stated step limit.",
         glsl_since=TWIST_GLSL_SINCE),
    Case("fig5_27_hit", "Figure 5.27: the hit test (|d| < eps against the thesis's first d < eps)",
         "examples/fig5_27_twisted_cube.sdf", ("hit=absolute,signed", "step_factor=1,0.5"),
         "Where the overestimating field puts a step inside the solid, d < eps stops there (figure 6.2); "
         "|d| < eps walks back out.",
         glsl_since=TWIST_GLSL_SINCE),
    Case("fig6_3_step_factors", "Figure 6.3: step-factor policies on the twisted cube",
         "examples/fig5_27_twisted_cube.sdf", ("step_factor=auto,global,1,0.75,0.5", "steps=64,128,256"),
         "The thesis scales every step by k = 1, 0.75, 0.5 (figure 6.3) on the raw field. The analysis offers `auto`, "
         "the default and what `sdflang compile` writes for this scene: the twist's distance divided by its local bound "
         "along the ray (`dTwistRay`), hits tested at the true field's tolerance (`HIT_SCALE` = 1/L), over-relaxed "
         "steps (`relax: auto`, omega 1.2) and ceil(L) = 4 times the stated step limit; and `global`, every step of "
         "the raw field times 1/L = 0.268 at the stated limit. L is this twist's Lipschitz bound: k = 10 over the "
         "cube's radius in XZ, R = 0.2 * sqrt(3) (the box turned 45 degrees about X reaches 0.2 in x and "
         "0.2 * sqrt(2) in z), k R = 3.46, L = (k R + sqrt(4 + (k R)^2)) / 2 = 2 + sqrt(3) = 3.73. The reference "
         "steps with factor 0.25 and no correction: a quarter step, below 1/L, never overshoots.",
         glsl_since=TWIST_GLSL_SINCE),
    Case("presets", "Quality presets (`sdflang compile --quality`) on figure 4.5",
         "examples/fig4_5_shadows.sdf", ("steps=64,128,512", "epsilon=3e-3,1e-3,1e-4"),
         "The grid holds the three presets of `sdflang/quality.py` (draft, balanced, exact), which were chosen from "
         "this case's GPU run, and the thesis's settings (128 steps, epsilon 0.001: the default row).",
         glsl_since=FIG45_GLSL_SINCE),
    Case("many_primitives", "100 primitives — steps x epsilon, and the cost against scene size",
         "docs/accuracy/scenes/many_100.sdf", ("steps=64,128,256", "epsilon=1e-2,1e-3,1e-4"),
         "Many small objects: each evaluation costs more, and rays pass near many silhouettes.",
         scene_size="1,10,100,1000"),
)

CASES_BY_NAME = {case.name: case for case in CASES}


def _bench(case: Case, out: Path, size: str, frames: int, warmup: int, budget: Optional[str]) -> bool:
    target = out.resolve() / f"{case.name}.json"
    # -P and the scene's path relative to the repository: the installed sdflang, and JSON that
    # names the scene the same way on every machine.
    command = [sys.executable, "-P", "-m", "sdflang", "bench", case.scene, "--size", size,
               "--frames", str(frames), "--warmup", str(warmup), "--json", str(target), "--quiet"]
    for sweep in case.sweeps:
        command += ["--sweep", sweep]
    if case.scene_size:
        command += ["--scene-size", case.scene_size]
    if budget:
        command += ["--budget", budget]
    start = time.perf_counter()
    completed = subprocess.run(command, capture_output=True, text=True, cwd=ROOT)
    took = time.perf_counter() - start
    sys.stderr.write(f"{case.name}: {took:.1f} s, exit {completed.returncode}\n")
    (out / f"{case.name}.txt").write_text(completed.stdout + completed.stderr)
    return completed.returncode == 0


def command_run(args) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    chosen = [case for case in CASES if not args.only or case.name in args.only]
    # Every case runs even if one fails (its output is kept in NAME.txt), so one run brings back all it can.
    failed = [case.name for case in chosen if not _bench(case, out, args.size, args.frames, args.warmup, args.budget)]
    if not args.only or "compiler" in args.only:
        if not _compiler_bench(out):
            failed.append("compiler")
    if failed:
        sys.stderr.write(f"failed: {', '.join(failed)}\n")
    return 1 if failed else 0


def _compiler_bench(out: Path) -> bool:
    """The compiler's own time (no GL): `sdflang bench --compile-time --check-time`, into compiler.json."""
    command = [sys.executable, "-m", "sdflang", "bench", "--compile-time", "--check-time",
               "--json", str(out / "compiler.json")]
    started = time.perf_counter()
    completed = subprocess.run(command, capture_output=True, text=True, cwd=ROOT)
    sys.stderr.write(f"compiler: {time.perf_counter() - started:.1f} s, exit {completed.returncode}\n")
    (out / "compiler.txt").write_text(completed.stdout + completed.stderr)
    return completed.returncode == 0


# --- the report ---------------------------------------------------------------------------------


def _load(folder: Optional[str]) -> dict[str, dict]:
    if not folder or not Path(folder).is_dir():
        return {}
    runs = {}
    for case in CASES:
        path = Path(folder) / f"{case.name}.json"
        if path.exists():
            run = json.loads(path.read_text())
            runs[case.name] = {**run, "recommended": bench.recommend(run["rows"], run["budget"])}
    return runs


def _provenance(folder: Optional[str], case: Optional[Case] = None) -> Optional[str]:
    """What a device folder's runs measured and when (one line), if said: a case's own
    NAME.provenance.txt where its run is not the folder's, else the folder's provenance.txt."""
    if not folder:
        return None
    for path in ([Path(folder) / f"{case.name}.provenance.txt"] if case else []) + [Path(folder) / "provenance.txt"]:
        if path.exists():
            return path.read_text(encoding="utf-8").strip()
    return None


def _measured_commit(measured: Optional[str]) -> Optional[str]:
    """The commit a provenance line names (its 'sdflang at COMMIT')."""
    found = re.search(r"sdflang at ([0-9a-f]{7,40})\b", measured or "")
    return found[1] if found else None


def _measured_before_glsl(case: Case, measured: Optional[str]) -> Optional[str]:
    """The commit a provenance line names where that run is older than the case's last GLSL change
    (by the repository's history); None where it is not, or where that cannot be told (no commit
    named, no git history)."""
    commit = _measured_commit(measured)
    if not case.glsl_since or not commit:
        return None
    try:
        answer = subprocess.run(["git", "merge-base", "--is-ancestor", case.glsl_since[0], commit], cwd=ROOT,
                                capture_output=True)
    except OSError:
        return None
    return commit if answer.returncode == 1 else None  # 0: at or after the change; other: git could not tell


def _older_glsl(case: Case, measured: Optional[str]) -> Optional[str]:
    """A sentence for a device table whose run is older than the case's last GLSL change, else None."""
    commit = _measured_before_glsl(case, measured)
    if commit is None:
        return None
    since, what = case.glsl_since
    return (f"This scene's shader changed after this run: it is today's only since {since} ({what}), which "
            f"came after {commit}, so this table's times and counts are an earlier shader's.")


def _clock(run: dict) -> str:
    return "GL timer queries (GPU time)" if run["clock"] == "gl-timer-query" else \
        ("the wall clock around draw + glFinish (bench uses it on CPU renderers, since llvmpipe has been seen to "
         "answer timer queries with figures that leave out the shading)")


def _rows(run: dict) -> list[dict]:
    return [row for row in run["rows"] if not row["is_reference"]]


def _reference(run: dict) -> dict:
    return next(row for row in run["rows"] if row["is_reference"])


def _default(run: dict) -> Optional[dict]:
    return next((row for row in run["rows"] if row["is_default"]), None)


def _pct(value: float) -> str:
    return f"{value * 100:.2f}%"


def _table(run: dict) -> list[str]:
    lines = ["| setting | ms (median) | p25–p75 | iter mean | iter max | capped | hit/miss differs | depth err mean | "
             "depth err max | normal err ° | colour RMSE | |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    pareto = set(run["pareto"])
    for row in run["rows"]:
        t, e = row["time_ms"], row["error"]
        marks = " ".join(mark for mark, on in (("reference", row["is_reference"]), ("default", row["is_default"]),
                                               ("Pareto", row["label"] in pareto),
                                               ("**recommended**", row["label"] == run["recommended"])) if on)
        label = "reference: " + ", ".join(f"{k}={v}" for k, v in row["setting"].items()) if row["is_reference"] \
            else row["label"]
        lines.append(f"| {label} | {t['median']:.3f} | {t['p25']:.3f}–{t['p75']:.3f} | "
                     f"{row['iterations']['mean']:.1f} | {row['iterations']['max']:.0f} | {_pct(row['capped_share'])} | "
                     f"{_pct(e['hit_miss_share'])} | {e['depth_mean']:.2e} | {e['depth_max']:.2e} | "
                     f"{e['normal_deg_mean']:.3f} | {e['color_rmse']:.4f} | {marks} |")
    return lines


def _ratios(run: dict) -> list[str]:
    """Sentences: each swept value against the default, as ratios of one run's figures."""
    default = _default(run)
    if default is None:
        return []
    out = []
    base_t = default["time_ms"]["median"]
    base_i = default["iterations"]["mean"]
    for row in _rows(run):
        if row is default:
            continue
        changed = {k: v for k, v in row["setting"].items() if default["setting"][k] != v}
        if len(changed) != 1:
            continue
        (name, value), = changed.items()
        e, d = row["error"], default["error"]
        out.append(
            f"- `{name}={value}` against the default (`{name}={default['setting'][name]}`): "
            f"{row['time_ms']['median'] / base_t:.2f}x the time, {row['iterations']['mean'] / base_i:.2f}x the "
            f"iterations; hit/miss differs on {_pct(e['hit_miss_share'])} of pixels (default {_pct(d['hit_miss_share'])}), "
            f"colour RMSE {e['color_rmse']:.4f} (default {d['color_rmse']:.4f}), "
            f"mean normal error {e['normal_deg_mean']:.3f}° (default {d['normal_deg_mean']:.3f}°).")
    return out


def _policies(run: dict) -> list[str]:
    """Where the step-factor policies differ: each policy against factor 1 at the same step limit."""
    rows = _rows(run)
    out = []
    notes: set[str] = set()
    for steps in sorted({row["setting"]["steps"] for row in rows}):
        same = {str(row["setting"]["step_factor"]): row for row in rows if row["setting"]["steps"] == steps}
        one = same.get("1.0") or same.get("1")
        if one is None:
            continue
        parts = []
        for policy, row in same.items():
            if row is one:
                continue
            parts.append(f"`{policy}` {row['time_ms']['median'] / one['time_ms']['median']:.2f}x time, "
                         f"{row['iterations']['mean'] / one['iterations']['mean']:.2f}x iterations, "
                         f"hit/miss {_pct(row['error']['hit_miss_share'])}, RMSE {row['error']['color_rmse']:.4f}")
        same_as_one = [policy for policy in ("auto", "global") if policy in same
                       and same[policy]["iterations"] == one["iterations"] and same[policy]["error"] == one["error"]]
        if same_as_one:
            notes.add(" and ".join(f"`{p}`" for p in same_as_one))
        out.append(f"- {steps} steps, against factor 1 (hit/miss {_pct(one['error']['hit_miss_share'])}, "
                   f"RMSE {one['error']['color_rmse']:.4f}, capped {_pct(one['capped_share'])}): " + "; ".join(parts) + ".")
    for policy in sorted(notes):
        out.append(f"- In this run {policy} stepped exactly like factor 1 (the same iterations and errors at every step "
                   "limit): the shader's step plan took no factor from the Lipschitz analysis when it was made, so "
                   "the time differences between them are the clock's noise.")
    return out


def _presets(run: dict) -> list[str]:
    """The rows of the presets run that are the presets of sdflang.quality, with ratios to balanced."""
    from sdflang.quality import PRESETS

    found = {}
    for name, preset in PRESETS.items():
        for row in _rows(run):
            if row["setting"]["steps"] == preset.steps and abs(row["setting"]["epsilon"] - preset.epsilon) < 1e-12:
                found[name] = row
    if "balanced" not in found:
        return []
    base = found["balanced"]
    lines = ["| preset | steps | epsilon | ms | time vs balanced | iter mean | capped | hit/miss differs | "
             "normal err ° | colour RMSE |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, row in found.items():
        e = row["error"]
        lines.append(f"| {name} | {row['setting']['steps']} | {row['setting']['epsilon']:g} | "
                     f"{row['time_ms']['median']:.3f} | {row['time_ms']['median'] / base['time_ms']['median']:.2f}x | "
                     f"{row['iterations']['mean']:.1f} | {_pct(row['capped_share'])} | {_pct(e['hit_miss_share'])} | "
                     f"{e['normal_deg_mean']:.3f} | {e['color_rmse']:.4f} |")
    return ["The presets of `sdflang compile --quality` (this run):", ""] + lines


def _plot(runs: dict[str, dict[str, dict]], case: Case, path: Path, error: str, label: str) -> bool:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    present = [(device, device_runs[case.name]) for device, device_runs in runs.items() if case.name in device_runs]
    if not present:
        return False
    figure, axes_list = plt.subplots(1, len(present), figsize=(6.2 * len(present), 4.3), dpi=100, squeeze=False)
    for axes, (device, run) in zip(axes_list[0], present):
        rows = _rows(run)
        values = [row["error"][error] for row in run["rows"]]
        positive = [v for v in values if v > 0]
        floor = min(positive) / 10 if positive else 1e-6
        xs = [row["time_ms"]["median"] for row in rows]
        ys = [max(row["error"][error], floor) for row in rows]
        axes.scatter(xs, ys, s=16, color="0.55", label="settings")
        front = sorted((row for row in rows if row["label"] in set(run["pareto"])), key=lambda r: r["time_ms"]["median"])
        axes.plot([r["time_ms"]["median"] for r in front], [max(r["error"][error], floor) for r in front],
                  color="tab:blue", marker="o", markersize=4, label="Pareto front")
        for row in front:
            axes.annotate(row["label"], (row["time_ms"]["median"], max(row["error"][error], floor)), fontsize=6,
                          xytext=(3, 3), textcoords="offset points")
        default = _default(run)
        if default:
            axes.scatter([default["time_ms"]["median"]], [max(default["error"][error], floor)], marker="*", s=110,
                         color="tab:orange", label="default", zorder=4)
        recommended = next((row for row in rows if row["label"] == run["recommended"]), None)
        if recommended:
            axes.scatter([recommended["time_ms"]["median"]], [max(recommended["error"][error], floor)], s=90,
                         facecolors="none", edgecolors="tab:green", linewidths=2, label="recommended", zorder=5)
        axes.set_yscale("log")
        clock = "GPU timer query" if run["clock"] == "gl-timer-query" else "wall clock"
        axes.set_xlabel(f"ms per frame at {run['size'][0]}x{run['size'][1]} ({clock})")
        axes.set_ylabel(f"{label} (zero drawn at {floor:.0e})")
        axes.set_title(f"{device}: {run['device']}", fontsize=8)
        axes.grid(True, which="both", alpha=0.3)
        axes.legend(fontsize=7)
    figure.suptitle(case.title, fontsize=9)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
    return True


def _size_plot(runs: dict[str, dict[str, dict]], path: Path) -> bool:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    present = [(device, r["many_primitives"]["scene_size"]) for device, r in runs.items()
               if "many_primitives" in r and r["many_primitives"].get("scene_size")]
    if not present:
        return False
    figure, axes = plt.subplots(1, 2, figsize=(11, 4), dpi=100)
    for device, rows in present:
        n = [row["primitives"] for row in rows]
        axes[0].loglog(n, [row["time_ms"]["median"] for row in rows], marker="o", label=f"{device} frame (ms)")
        axes[1].loglog(n, [row["compile_s"] for row in rows], marker="s", label=f"{device} sdflang compile (s)")
        axes[1].loglog(n, [row["link_s"] + row["first_frame_s"] for row in rows], marker="^",
                       label=f"{device} driver link + first frame (s)")
    axes[0].set_xlabel("primitives")
    axes[1].set_xlabel("primitives")
    axes[0].set_title("frame time against scene size", fontsize=9)
    axes[1].set_title("compile times against scene size", fontsize=9)
    for a in axes:
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
    return True


def _size_table(run: dict) -> list[str]:
    lines = ["| primitives | sdflang compile s | GLSL bytes | GLSL lines | driver link s | first frame s | "
             "frame ms (median) |", "|---:|---:|---:|---:|---:|---:|---:|"]
    for row in run["scene_size"]:
        lines.append(f"| {row['primitives']} | {row['compile_s']:.4f} | {row['glsl_bytes']} | {row['glsl_lines']} | "
                     f"{row['link_s']:.4f} | {row['first_frame_s']:.4f} | {row['time_ms']['median']:.3f} |")
    rows = run["scene_size"]
    if len(rows) >= 2:
        first, last = rows[0], rows[-1]
        lines.append("")
        lines.append(f"From {first['primitives']} to {last['primitives']} primitives (one run): frame time "
                     f"{last['time_ms']['median'] / first['time_ms']['median']:.1f}x, GLSL "
                     f"{last['glsl_bytes'] / first['glsl_bytes']:.1f}x, sdflang compile "
                     f"{last['compile_s'] / first['compile_s']:.1f}x, driver link + first frame "
                     f"{(last['link_s'] + last['first_frame_s']) / (first['link_s'] + first['first_frame_s']):.1f}x.")
    return lines


def _older_summary(case: Case, measured: Optional[str]) -> str:
    """A summary line's clause where its run is older than the case's last GLSL change, else ''."""
    commit = _measured_before_glsl(case, measured)
    return f" (Measured at {commit}, before {case.glsl_since[0]}: an earlier shader.)" if commit else ""


def _find(run: dict, **setting) -> Optional[dict]:
    """The row whose setting has these values and the default's everywhere else."""
    default = _default(run)
    if default is None:
        return None
    wanted = {**default["setting"], **setting}
    return next((row for row in _rows(run) if row["setting"] == wanted), None)


def _summary(device: str, runs: dict[str, dict], folder: Optional[str] = None) -> list[str]:
    """A few headline ratios of one device's runs, each from the rows of one run."""
    out = []
    measured = _provenance(folder)

    def line(text: str, case: str) -> None:
        """A line from CASE's run, saying so where that run is older than the scene's shader."""
        out.append(f"- {text}" + _older_summary(CASES_BY_NAME[case], _provenance(folder, CASES_BY_NAME[case])))

    grid = runs.get("fig4_5_grid")
    if grid:
        d, more, fewer = _default(grid), _find(grid, steps=256), _find(grid, steps=64)
        if d and more and fewer:
            line(f"Figure 4.5, step limit: 256 steps instead of 128 cost {more['time_ms']['median'] / d['time_ms']['median']:.2f}x "
                 f"the frame and leave {_pct(more['error']['hit_miss_share'])} of pixels wrong instead of "
                 f"{_pct(d['error']['hit_miss_share'])}; 64 steps save {1 - fewer['time_ms']['median'] / d['time_ms']['median']:.0%} "
                 f"and leave {_pct(fewer['error']['hit_miss_share'])} wrong (rays near the horizon stop at the limit: "
                 f"the capped column).", "fig4_5_grid")
    effects = runs.get("fig4_5_effects")
    if effects:
        d, off, soft = _default(effects), _find(effects, shadows="off"), _find(effects, shadows="soft")
        if d and off and soft:
            line(f"Figure 4.5, shadows: the two lights' hard shadows make the frame {d['time_ms']['median'] / off['time_ms']['median']:.2f}x "
                 f"as long as without shadows (colour RMSE without them {off['error']['color_rmse']:.3f}); soft shadows "
                 f"{soft['time_ms']['median'] / off['time_ms']['median']:.2f}x.", "fig4_5_effects")
    policies = runs.get("fig6_3_step_factors")
    if policies:
        one, auto, glob, half = (_find(policies, step_factor=1.0), _find(policies, step_factor="auto"),
                                 _find(policies, step_factor="global"), _find(policies, step_factor=0.5))
        if one and auto and glob and half:
            line(f"Twisted cube, step factor at 128 steps: `auto` takes {auto['iterations']['mean'] / one['iterations']['mean']:.2f}x "
                 f"and `global` {glob['iterations']['mean'] / one['iterations']['mean']:.2f}x the iterations of factor 1 "
                 f"({auto['time_ms']['median'] / one['time_ms']['median']:.2f}x and {glob['time_ms']['median'] / one['time_ms']['median']:.2f}x the time), "
                 f"factor 0.5 {half['iterations']['mean'] / one['iterations']['mean']:.2f}x; wrong pixels: factor 1 "
                 f"{_pct(one['error']['hit_miss_share'])}, 0.5 {_pct(half['error']['hit_miss_share'])}, `global` "
                 f"{_pct(glob['error']['hit_miss_share'])}, `auto` {_pct(auto['error']['hit_miss_share'])}.",
                 "fig6_3_step_factors")
    many = runs.get("many_primitives")
    if many and many.get("scene_size"):
        rows = {row["primitives"]: row for row in many["scene_size"]}
        if 1 in rows and 1000 in rows:
            line(f"Scene size: 1000 primitives against 1 make the frame {rows[1000]['time_ms']['median'] / rows[1]['time_ms']['median']:.0f}x "
                 f"as long and the driver's compile (link + first frame) {rows[1000]['link_s'] + rows[1000]['first_frame_s']:.1f} s.",
                 "many_primitives")
    if out:
        out.insert(0, f"**{device}** (`{next(iter(runs.values()))['device']}`)"
                      + (f"; measured {measured[0].lower()}{measured[1:]}" if measured else ":"))
        out.insert(1, "")
        out.append("")
    return out


# Issue 10's goals for the compiler's time in-process, read against the measured rows.
COMPILE_GOALS = ((10_000, 0.5), (1_000, 0.05))


def _seconds(timed: dict) -> str:
    return f"{timed['wall_s']:.4f} ({timed['cpu_s']:.4f})"


def _others(row: dict) -> str:
    known = [str(n) for n in row.get("others_running", []) if n is not None]
    return "/".join(known) if known else "?"


def _compile_rows(rows: list[dict]) -> list[str]:
    """The compile-time table: the best run of each stage, the slowest total beside the best
    (the spread the machine's other processes made), and how many of them were running."""
    lines = ["| nodes | total | slowest total | parse | check | analysis | GLSL (+ analysis) | µs per node "
             "| other processes running |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for row in rows:
        slowest = row["total"].get("wall_max_s")
        lines.append(f"| {row['nodes']} | {_seconds(row['total'])} | "
                     f"{'?' if slowest is None else f'{slowest:.4f}'} | {_seconds(row['parse'])} | "
                     f"{_seconds(row['check'])} | {_seconds(row['analysis'])} | {_seconds(row['generate'])} | "
                     f"{row['total']['wall_s'] / row['nodes'] * 1e6:.1f} | {_others(row)} |")
    return lines + [""]


def _compiler_section(folders: dict[str, Optional[str]]) -> list[str]:
    """The section on the compiler's own time, from each device folder's compiler.json."""
    found = {device: json.loads((Path(folder) / "compiler.json").read_text())
             for device, folder in folders.items() if folder and (Path(folder) / "compiler.json").exists()}
    lines = ["## The compiler's own time against scene size", ""]
    if not found:
        return lines + ["**Figures missing**: no `compiler.json` run was available when this report was generated.", ""]
    lines += [
        "From `sdflang bench --compile-time --check-time --json compiler.json` (kept beside the other runs; "
        "`scripts/compile_time_runs.py` runs it count by count, alternating with a baseline source tree). "
        "The scenes are unions of translated primitives over a plane (`sdflang.compile_bench.scene_of_nodes`); "
        "each figure is the best of the runs (`--repeat`), in seconds of the wall clock with the process's CPU time "
        "in brackets (on a shared machine the wall clock also counts other processes' turns); *slowest total* is "
        "the slowest run's, and *other processes running* counts the machine's other running processes "
        "(`/proc/loadavg`) before and after the row. *total* is "
        "`sdflang.compile(text)` to the shadertoy target; the stages are timed on their own: *parse* (text to "
        "syntax tree), *check* (to the scene IR), *analysis* (exactness, Lipschitz bounds, boxes) and *GLSL* (the "
        "target's generator from the checked scene, which runs the analysis itself).",
        "",
    ]
    for device, document in found.items():
        machine = document.get("machine", {})
        lines += [f"**{device} folder** ({machine.get('cpus', '?')} CPUs, Python {machine.get('python', '?')}):", ""]
        rows = document.get("compile_time", [])
        if rows:
            lines += _compile_rows(rows)
            baseline = Path(folders[device]) / "compiler-baseline.json"
            if baseline.exists():
                before = json.loads(baseline.read_text())
                lines += [f"The baseline: the same command with the source tree at commit "
                          f"{before.get('commit', '?')}, its run of each count just before this tree's:", ""]
                lines += _compile_rows(before.get("compile_time", []))
            by_nodes = {row["nodes"]: row for row in rows}
            for nodes, goal in COMPILE_GOALS:
                if nodes in by_nodes:
                    took = by_nodes[nodes]["total"]["wall_s"]
                    verdict = "met" if took < goal else "**not met**"
                    lines.append(f"- Goal {nodes:,} nodes in under {goal} s: {took:.3f} s "
                                 f"(CPU {by_nodes[nodes]['total']['cpu_s']:.3f} s), {verdict}.")
            lines.append("")
        checks = document.get("check_time", [])
        if checks:
            lines += ["What `sdflang check` does (parse, check, analysis) on files of let bindings:", "",
                      "| bytes | lets | seconds | µs per KB |", "|---:|---:|---:|---:|"]
            for row in checks:
                lines.append(f"| {row['text_bytes']:,} | {row['lets']:,} | {_seconds(row['check'])} | "
                             f"{row['check']['wall_s'] / row['text_bytes'] * 1e9:.1f} |")
            lines.append("")
        for name, timed in document.get("limits", {}).items():
            lines.append(f"- {name}: answered in {_seconds(timed)} s.")
        lines.append("")
    return lines


def _share(value: float) -> str:
    return f"{100 * value:.3f} %"


def _analysis_buys(folders: dict[str, Optional[str]], device: str) -> Optional[dict]:
    """The analysis_buys.json of a device's folder, or None where there is none."""
    folder = folders.get(device)
    path = Path(folder) / "analysis_buys.json" if folder else None
    return json.loads(path.read_text()) if path and path.exists() else None


def _analysis_section(folders: dict[str, Optional[str]]) -> list[str]:
    """What the analysis buys the marcher: from analysis_buys.json in the CPU folder (counts, by
    scripts/analysis_buys.py) and the GPU folder (frame times, by scripts/gpu_analysis_buys.py)."""
    cpu, gpu = _analysis_buys(folders, "CPU"), _analysis_buys(folders, "GPU")
    lines = ["## What the analysis buys", ""]
    if not cpu and not gpu:
        return lines + ["**Figures missing**: no `analysis_buys.json` run was available when this report was generated.", ""]
    lines += [
        "What the marcher takes from the analysis (`sdflang/ray_bounds.py`, `sdflang/march_plan.py`): every ray is "
        "clipped to the regions that hold the scene's solid (the analysis's boxes, planes' half-spaces: a ground "
        "plane is an analytic floor, a ray that meets no region takes no step; `marcher(bounds: off)` marches as "
        "before); a corrected part is never below the distance to its box (`dBoxed`); the hit test on a corrected "
        "field is EPSILON / L, the true field's EPSILON (no L-fold fattening of silhouettes), and so is a hard or "
        "soft shadow's (no L-fold fattening of shadows; a soft shadow's penumbra reads the corrected value, a lower "
        "bound of the distance: a penumbra no brighter than the true field's); where the analysis "
        "certifies the marched field as a bound the march may over-relax (`marcher(relax: ...)`, Keinert et al. with "
        "their fallback); `marcher(footprint: k)` makes the hit tolerance k pixels' width at every distance. A march "
        "over corrected parts gets ceil(L) times the step limit (its steps near the surface are L times shorter: with 128 "
        "the twisted cube's rays that graze a face just outside the tolerance stopped at the limit); where every ray is "
        "clipped inside a corrected part's box the box term is dropped (it is negative wherever such a march runs); a "
        "march in one convex region ends where it leaves it. A twist divides by its local Lipschitz bound instead of "
        "the global L (its catalogue entry's local rule, `sdflang.corrections.TwistBound`): the untwisting map's "
        "stretch sigma(k rho) = (k rho + sqrt(4 + (k rho)^2)) / 2 at the largest radius rho on the way from the point to "
        "the surface (rho <= min(|p.xz| + |d|, max(|p.xz|, R))), and while `march()` or a hard shadow's march follows "
        "a ray (`sdfRay`) the largest stretch along it, sqrt(1 + (s c)^2 + 2 s c sqrt(1 - c^2)) with s = k rho and "
        "c = |v_y| (attained where v's horizontal part lies along the shear; never above sigma(s) or 1 + s c): a bound "
        "on the distance along the ray, "
        "which is what a step, its hit test and the over-relaxation's overlap test need (normals, materials and "
        "occlusion read the bound in every direction, and so do soft shadows: their penumbra takes the value for the "
        "distance from the ray to the surfaces around it). tests/test_twist_local.py checks both against the raw "
        "field's zero set, by a point cloud and by brute force along rays, the stretch along the ray against "
        "finite-difference Jacobians of the twist's map (never exceeded, attained at every radius and slope), and what "
        "the shadow marches read.",
        "",
    ]
    if cpu:
        size = cpu["size"]
        lines += [f"Counts (`scripts/analysis_buys.py`, {cpu['device']}; they do not depend on the machine): "
                  "evaluations per pixel of the primary march, rays stopped by the step limit, and errors against "
                  "independent truth. Figure 4.5 is compared with the analytic ray-sphere and ray-plane "
                  "intersections; the twisted cube with a strict render (step factor 0.25 < 1/L, epsilon 1e-5, 4096 "
                  f"steps). {size[0]}x{size[1]}, the thesis's camera.", ""]
        before = cpu.get("before")
        lines += ["| figure 4.5 | evaluations/px | step-limit stops | wrong pixels | holes |", "|---|---:|---:|---:|---:|"]
        rows = ([(f"before ({before['code']})", before["fig45"])] if before else [])
        rows += list(cpu["settings"]["fig45"].items())
        for label, row in rows:
            lines.append(f"| {label} | {row['evaluations_per_pixel']:.2f} | {_share(row['step_limit_share'])} | "
                         f"{_share(row['wrong_share'])} | {_share(row['hole_share'])} |")
        lines += ["", "| twisted cube | evaluations/px | step-limit stops | holes | extra hits | hit/miss differs |",
                  "|---|---:|---:|---:|---:|---:|"]
        rows = ([("before", before["twist"])] if before else []) + list(cpu["settings"]["twist"].items())
        for label, row in rows:
            lines.append(f"| {label} | {row['evaluations_per_pixel']:.2f} | {_share(row['step_limit_share'])} | "
                         f"{_share(row['hole_share'])} | {_share(row['extra_share'])} | {_share(row['differ_share'])} |")
        for key, what in (("twist_shadows", HARD_SHADOWS), ("twist_soft_shadows", SOFT_SHADOWS)):
            if cpu.get(key):
                lines += _shadow_lines(cpu[key], what)
        lines += ["", "The pixel-footprint tolerance against the default (epsilon 0.001 at distance 1, growing with t), "
                  "at two resolutions:", "",
                  "| setting | fig. 4.5 evaluations/px | fig. 4.5 wrong | twist evaluations/px | twist differs | twist holes |",
                  "|---|---:|---:|---:|---:|---:|"]
        for label, row in cpu["footprint"].items():
            a, b = row["fig45"], row["twist"]
            lines.append(f"| {label} | {a['evaluations_per_pixel']:.2f} | {_share(a['wrong_share'])} | "
                         f"{b['evaluations_per_pixel']:.2f} | {_share(b['differ_share'])} | {_share(b['hole_share'])} |")
        lines += ["", "Every 3D example at 320x180 (the gallery's size), default settings:", "",
                  "| | mean evaluations/px | largest step-limit share | scenes above 0.1 % |", "|---|---:|---:|---:|"]
        for label, scenes in ([("before", before["gallery"])] if before else []) + [("now", cpu["gallery"])]:
            worst = max(scenes.items(), key=lambda item: item[1]["step_limit_share"])
            above = sum(1 for row in scenes.values() if row["step_limit_share"] > 0.001)
            mean = sum(row["evaluations_per_pixel"] for row in scenes.values()) / len(scenes)
            lines.append(f"| {label} | {mean:.2f} | {_share(worst[1]['step_limit_share'])} (`{worst[0]}`) | "
                         f"{above} of {len(scenes)} |")
        lines.append("")
    if gpu:
        lines += [f"GPU frame times (`scripts/gpu_analysis_buys.py`): {gpu['baseline']} against the shaders of "
                  f"{gpu['cases']}, 1920x1080, medians (and 25th–75th percentiles) of GL timer queries, interleaved "
                  "in one process; ratios to the thesis's shader of the same run. To time this version on a GPU: "
                  "`bash scripts/gpu_bundle.sh DIR` here, `bash DIR/run.sh OUT` on the GPU machine (moderngl and "
                  "numpy, no sdflang), then the `record` lines of that script's header.", ""]
        for run in gpu["runs"]:
            lines += [f"**{run['renderer']}** ({run['note']}; {run['rounds']} rounds):", "",
                      "| case | ms/frame | p25–p75 | × the thesis's shader |", "|---|---:|---:|---:|"]
            for name, row in run["summary"].items():
                spread = f"{row['p25_ms']:.3f}–{row['p75_ms']:.3f}" if "p25_ms" in row else ""
                lines.append(f"| `{name}` | {row['median_ms']:.3f} | {spread} | {row['ratio_to_thesis']:.3f} |")
            lines.append("")
        if gpu.get("findings"):
            lines += [gpu["findings"], ""]
    return lines


# What the twisted cube's shadow tables of "What the analysis buys" count (analysis_buys.json's
# twist_shadows and twist_soft_shadows).
HARD_SHADOWS = (
    "The twisted cube over a floor (`union(twist(rotYZ(box(0.2), pi/4), 10), plane((0, 1, 0), -0.45))`), "
    "lit by one light that casts hard shadows: the shadow marches' evaluations per pixel (the cost view's "
    "counter across shading; about 55 % of the pixels are hits). A hard shadow's march reads the twist's "
    "bound along its own ray (sqrt(1 + (s c)^2 + 2 s c sqrt(1 - c^2)), s = k rho, c = |v_y|): flat shadow rays "
    "step further, steep ones (|v_y| near 1) gain least (sqrt(1 + s^2) against sigma(s)). Its test is the true "
    "field's tolerance, d < HIT_SCALE * eps on the corrected field as the primary march's (d < eps blocked "
    "within up to L eps of the cube: a fattened shadow), which costs steps near the occluder.")
SOFT_SHADOWS = (
    "The same scene and lights casting soft shadows (`shadow: soft`, softness 8): the soft shadow marches' "
    "evaluations per pixel. A soft shadow's march reads the twist's bound in every direction, not along its ray "
    "(its penumbra takes h for the distance from the ray to the surfaces around it), and marches wherever the ray "
    "meets the scene's bounds grown by maxT / k (beyond them the penumbra darkens nothing), not only the bounds. "
    "Its test is the true field's tolerance too, h < HIT_SCALE * eps on the corrected field (h < eps darkened "
    "fully within up to L eps of the cube), and the penumbra keeps h, a lower bound of the true distance.")


def _shadow_lines(shadows: dict, what: str) -> list[str]:
    """The twisted cube's shadow marches (WHAT they are): evaluations per pixel by light, before/now/step factor 1."""
    before = shadows.get("before")
    columns = ([f"before ({before['code']})"] if before else []) + ["now", "step factor 1 (unsafe)"]
    sources = ([before] if before else []) + [shadows["default"], shadows["step_factor: 1"]]
    lines = ["", what, "", "| light | " + " | ".join(columns) + " |", "|---|" + "---:|" * len(columns)]
    for light in shadows["default"]:
        cells = [f"{source[light]['shadow_evaluations_per_pixel']:.2f}" for source in sources]
        lines.append(f"| {light} | " + " | ".join(cells) + " |")
    return lines


# Shader Park's marcher on figure 4.5's field, with its own settings: issue 12's measurement (not
# rerun here: it is another project's marcher, run once on the same field and camera).
SHADER_PARK_FIG45 = {"evaluations_per_pixel": 58.6, "hole_share": 0.0225}


def _goals_section(folders: dict[str, Optional[str]]) -> list[str]:
    """Issue 12's goals, each met or not, from the analysis_buys.json of the CPU folder (counts) and
    the last run of the GPU folder's (frame times): every figure of one run."""
    cpu, gpu = _analysis_buys(folders, "CPU"), _analysis_buys(folders, "GPU")
    lines = ["## The marcher's goals (issue 12)", ""]
    if not cpu:
        return lines + ["**Figures missing**: no CPU `analysis_buys.json` run was available.", ""]
    fig45, twist = cpu["settings"]["fig45"]["default"], cpu["settings"]["twist"]["default"]
    gallery = cpu["gallery"]
    worst = max(gallery.items(), key=lambda item: item[1]["step_limit_share"])
    rows = [
        ("figure 4.5: ≤ 4 primary evaluations/px", f"{fig45['evaluations_per_pixel']:.2f}", fig45["evaluations_per_pixel"] <= 4),
        ("figure 4.5: ≤ 0.1 % of pixels wrong against the analytic truth", _share(fig45["wrong_share"]),
         fig45["wrong_share"] <= 0.001),
        ("twisted cube: ≤ 9 evaluations/px", f"{twist['evaluations_per_pixel']:.2f}", twist["evaluations_per_pixel"] <= 9),
        ("twisted cube: 0 holes (rays the strict render sees hit that miss, or stop at the step limit)",
         f"{_share(twist['hole_share'])} holes, {_share(twist['step_limit_share'])} at the limit",
         twist["hole_share"] == 0 and twist["step_limit_share"] == 0),
        ("twisted cube: ≤ 0.15 % hit/miss differences against the strict render", _share(twist["differ_share"]),
         twist["differ_share"] <= 0.0015),
        ("every 3D example: ≤ 0.1 % of rays stopped by the step limit",
         f"largest {_share(worst[1]['step_limit_share'])} (`{worst[0]}`, {len(gallery)} scenes)",
         worst[1]["step_limit_share"] <= 0.001),
        (f"figure 4.5: far ahead of Shader Park's marcher ({SHADER_PARK_FIG45['evaluations_per_pixel']} evaluations/px, "
         f"{_share(SHADER_PARK_FIG45['hole_share'])} holes, issue 12's measurement)",
         f"{fig45['evaluations_per_pixel']:.2f} evaluations/px, {_share(fig45['hole_share'])} holes",
         fig45["evaluations_per_pixel"] < SHADER_PARK_FIG45["evaluations_per_pixel"] / 10
         and fig45["hole_share"] < SHADER_PARK_FIG45["hole_share"] / 10),
    ]
    timed = gpu["runs"][-1] if gpu else None
    if timed:
        times = timed["summary"]
        # The cases that are this version's defaults (a run may have timed the default as a probe).
        defaults = {"fig45": "fig45", "twist": "twist", **timed.get("defaults", {})}
        thesis, ours = times["thesis_fig45"]["median_ms"], times[defaults["fig45"]]["median_ms"]
        rows.append(("figure 4.5 on the GPU at 1080p: ≤ 0.25x the thesis's own shader",
                     f"{ours:.3f} ms against {thesis:.3f} ms: {ours / thesis:.3f}x", ours / thesis <= 0.25))
        twist_ms = times[defaults["twist"]]["median_ms"]
        for name, what in (("old_twist_factor1", "the raw field at step factor 1 as the marcher ran it before (issue 12's reference)"),
                           ("twist_factor1", "this marcher at step factor 1 (clipped rays, unsafe steps)")):
            if name in times:
                other = times[name]["median_ms"]
                measured = f"{twist_ms:.3f} ms against {other:.3f} ms: {twist_ms / other:.2f}x"
                untimed = gpu.get("untimed_twist")
                if untimed:
                    # The twisted cube's default changed after this run: its figures are the earlier default's.
                    rows.append((f"twisted cube on the GPU: no slower than {what}",
                                 f"not timed for this version ({untimed}); the last run's earlier default: {measured}",
                                 None))
                else:
                    rows.append((f"twisted cube on the GPU: no slower than {what}", measured, twist_ms <= other))
    else:
        rows.append(("the GPU goals", "no GPU run", False))
    source = f"counts: `scripts/analysis_buys.py` ({cpu['device']}, {cpu['size'][0]}x{cpu['size'][1]}; gallery 320x180)"
    if timed:
        source += f"; GPU: `scripts/gpu_analysis_buys.py` ({timed['renderer']}, 1920x1080, one run, {timed['rounds']} rounds)"
    lines += [f"Each goal of issue 12 against the figures of the sections above ({source}).", "",
              "| goal | measured | met |", "|---|---|---|"]
    verdicts = {True: "yes", False: "**no**", None: "not measured"}
    lines += [f"| {goal} | {measured} | {verdicts[met]} |" for goal, measured, met in rows]
    return lines + [""]


def _scene_forms():
    """scripts/scene_forms.py (the big-scenes section), beside this script."""
    import importlib.util

    if "scene_forms" in sys.modules:
        return sys.modules["scene_forms"]
    spec = importlib.util.spec_from_file_location("scene_forms", Path(__file__).resolve().parent / "scene_forms.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["scene_forms"] = module
    spec.loader.exec_module(module)
    return module


def command_report(args) -> int:
    docs = Path(args.docs)
    figures = docs / "accuracy"
    figures.mkdir(parents=True, exist_ok=True)
    folders = {"CPU": args.cpu, "GPU": args.gpu}
    runs = {"CPU": _load(args.cpu), "GPU": _load(args.gpu)}
    runs = {device: r for device, r in runs.items() if r}
    lines = [
        "# What accuracy costs in time",
        "",
        "Generated by `scripts/accuracy_report.py` from `sdflang bench` runs (the JSON and the printed tables are "
        "kept beside this file in `docs/accuracy/cpu/` and `docs/accuracy/gpu/`). Do not edit by hand: rerun "
        "the script.",
        "",
        "Every figure below is measured. For each setting the bench renders the scene, times N frames after warm-up "
        "frames (median and the 25th–75th percentiles), reads the iterations per pixel from the steps view, and "
        "compares the steps, depth, normal and colour views with a reference render at strict settings (shown as the "
        "first row of each table): the share of pixels whose hit/miss differs (a ray counts as a hit only where it "
        "converged; rays stopped by the step limit count as misses), the mean and largest depth error and the mean "
        "normal angle error over pixels that both hit, and the RMSE of the colour (0..1). Ratios in the text compare "
        "rows of one run on one device. Iterations count the primary march only (shadow marches and normals "
        "come on top: compare `shadows=off`). The settings of a run are timed interleaved, one frame of each in "
        "turn, so that a change of the machine's load falls on all of them alike; on the CPU the machine is shared "
        "(two cores, other processes), so read the p25–p75 columns before trusting a small ratio of times, and "
        "prefer the iteration counts, which do not depend on the machine. The recommended setting is the cheapest "
        "within the error budget, judged by today's `sdflang.bench.recommend`: settings whose p25 is at or below the "
        "cheapest one's p75 count as cheap as it, and of those the default is recommended, else the one of lowest "
        "colour error.",
        "",
        "## Devices",
        "",
    ]
    for device in ("CPU", "GPU"):
        if device in runs:
            run = next(iter(runs[device].values()))
            lines.append(f"- **{device}**: `{run['device']}`; times from {_clock(run)}.")
            measured = _provenance(folders[device])
            if measured:
                lines.append(f"  Measured: {measured}")
            default = _default(run)
            if default:
                lines.append(f"  Both clocks are kept in the JSON: for the default setting of `{run['scene']}` the "
                             f"timer query read {default['gpu_timer_ms']['median']:.3f} ms and the wall clock "
                             f"{default['wall_ms']['median']:.3f} ms per frame (medians).")
        else:
            lines.append(f"- **{device}**: **figures missing** — no {device} run was available when this report "
                         "was generated. Nothing here estimates them.")
    lines.append("")
    summary = [text for device, device_runs in runs.items() for text in _summary(device, device_runs, folders[device])]
    if summary:
        lines += ["## Summary", "", "Headline ratios; every figure is from one run on one device (the sections below "
                  "hold the full tables).", ""] + summary
    for case in CASES:
        present = {device: r[case.name] for device, r in runs.items() if case.name in r}
        missing = [device for device in ("CPU", "GPU") if device not in present]
        if not present:
            continue
        lines += [f"## {case.title}", "", f"Scene: `{case.scene}`. {case.why}", ""]
        if missing:
            lines += [f"{' and '.join(missing)} figures for this case are missing (no run); none are estimated.", ""]
        for error, label in (("color_rmse", "colour RMSE"), ("hit_miss_share", "share of pixels whose hit/miss differs")):
            picture = figures / f"{case.name}_{error}.png"
            if _plot(runs, case, picture, error, label):
                lines += [f"![{case.title}: time against {label}](accuracy/{picture.name})", ""]
        for device, run in present.items():
            lines += [f"### {device}: `{run['device']}`, {run['size'][0]}x{run['size'][1]}, "
                      f"{run['frames']} frames after {run['warmup']} warm-up", ""]
            measured = _provenance(folders[device], case)
            if measured:
                lines += [f"Measured: {measured}", ""]
            older = _older_glsl(case, measured)
            if older:
                lines += [older, ""]
            lines += _table(run)
            lines.append("")
            budget = ", ".join(f"{k} ≤ {v:g}" for k, v in run["budget"].items())
            lines.append(f"Recommended within the budget ({budget}): "
                         + (f"`{run['recommended']}`." if run["recommended"] else "none of these settings."))
            lines.append("")
            ratios = _ratios(run)
            if ratios:
                lines += ["What each change from the default buys and costs (this run):", ""] + ratios + [""]
            if case.name == "presets":
                lines += _presets(run) + [""]
            if case.name == "fig6_3_step_factors":
                policies = _policies(run)
                if policies:
                    lines += ["Where the step-factor policies differ (this run):", ""] + policies + [""]
            if run.get("scene_size"):
                lines += ["Cost against scene size (generated scenes; frame time at the default setting):", ""]
                lines += _size_table(run) + [""]
        if case.name == "many_primitives" and _size_plot(runs, figures / "scene_size.png"):
            lines += ["![cost against scene size](accuracy/scene_size.png)", ""]
    lines += _analysis_section(folders)
    lines += _goals_section(folders)
    lines += _compiler_section({"CPU": args.cpu, "GPU": args.gpu})
    lines += _scene_forms().report_lines({"CPU": args.cpu, "GPU": args.gpu}, figures)
    (docs / "accuracy.md").write_text("\n".join(lines))
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run sdflang bench for every case, keep the JSON")
    run.add_argument("--out", required=True)
    run.add_argument("--size", default="320x180")
    run.add_argument("--frames", type=int, default=5)
    run.add_argument("--warmup", type=int, default=2)
    run.add_argument("--budget")
    run.add_argument("--only", nargs="*", help="case names")
    report = commands.add_parser("report", help="write docs/accuracy.md and its plots from the JSON")
    report.add_argument("--cpu", default=str(ROOT / "docs" / "accuracy" / "cpu"))
    report.add_argument("--gpu", default=str(ROOT / "docs" / "accuracy" / "gpu"))
    report.add_argument("--docs", default=str(ROOT / "docs"), help="where accuracy.md and accuracy/ go")
    args = parser.parse_args(argv)
    return command_run(args) if args.command == "run" else command_report(args)


if __name__ == "__main__":
    sys.exit(main())
