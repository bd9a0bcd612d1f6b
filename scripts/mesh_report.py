"""Measure sdflang mesh on the examples and the thesis gallery, and write docs/mesh.md's tables.

    python scripts/mesh_report.py [--resolution 256] [--out docs/mesh.md]

Counts (cells skipped, evaluations, triangles, closedness) do not depend on the machine; the
times are this machine's wall clock and say so.
"""

from __future__ import annotations

import argparse
import glob
import os
import platform
import sys
import time

import numpy as np

from sdflang import gl, library, mesh
from sdflang.compiler import generate_sdf

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FLOOR_BOUNDS = "-1.5,-0.6,-1.5,1.5,1.2,1.5"  # for scenes on an infinite ground plane
UNSIGNED = {"fig05_18a_line.sdf", "fig05_18b_segment.sdf"}  # distances to curves: nothing inside


def scenes():
    paths = sorted(glob.glob(os.path.join(ROOT, "examples", "*.sdf"))
                   + glob.glob(os.path.join(ROOT, "examples", "thesis", "*.sdf")))
    for path in paths:
        result = library.compile_file(path, target="sdf")
        if result.ok and result.compiled.scene.dim == 3 and os.path.basename(path) not in UNSIGNED:
            yield os.path.relpath(path, ROOT), result.compiled


def closed(m: mesh.Mesh) -> bool:
    directed = np.concatenate([m.faces[:, [0, 1]], m.faces[:, [1, 2]], m.faces[:, [2, 0]]])
    n = len(m.vertices)
    keys = directed[:, 0] * n + directed[:, 1]
    unique, counts = np.unique(keys, return_counts=True)
    return len(m.faces) > 0 and counts.max() == 1 and bool(np.isin(directed[:, 1] * n + directed[:, 0], unique).all())


def run(compiled, resolution):
    bounds = None if compiled.analysis.bbox.is_bounded else mesh.parse_bounds(FLOOR_BOUNDS, 3)
    started = time.perf_counter()
    m = mesh.mesh_scene(compiled.scene, compiled.analysis, bounds, resolution=resolution)
    return m, time.perf_counter() - started, bounds is not None


def gallery_table(resolution: int) -> list[str]:
    lines = [f"| scene | field | cells skipped | evaluations | triangles | closed | sampling s | total s |",
             "|---|---|---:|---:|---:|---|---:|---:|"]
    skipped = []
    for name, compiled in scenes():
        m, total, floor = run(compiled, resolution)
        s = m.sampled
        skipped.append(s.skipped_fraction)
        lines.append(f"| `{name}`{' (bounds ' + FLOOR_BOUNDS + ')' if floor else ''} | {s.field} | "
                     f"{100 * s.skipped_fraction:.1f} % | {s.evaluations:,} | {len(m.faces):,} | "
                     f"{'yes' if closed(m) else 'NO'} | {s.seconds:.2f} | {total:.2f} |")
        print(lines[-1], file=sys.stderr)
    lines.append("")
    lines.append(f"Cells skipped: median {100 * np.median(skipped):.1f} %, lowest {100 * min(skipped):.1f} % "
                 f"over {len(skipped)} scenes.")
    return lines


def resolution_table(names, resolutions) -> list[str]:
    lines = ["| scene | resolution | grid points | cells skipped | evaluations | triangles | total s |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for name in names:
        compiled = library.compile_file(os.path.join(ROOT, name), target="sdf").compiled
        for resolution in resolutions:
            m, total, _ = run(compiled, resolution)
            s = m.sampled
            lines.append(f"| `{name}` | {resolution} | {int(np.prod(s.grid.shape)):,} | "
                         f"{100 * s.skipped_fraction:.1f} % | {s.evaluations:,} | {len(m.faces):,} | {total:.2f} |")
            print(lines[-1], file=sys.stderr)
    return lines


def evaluator_table(names, count=1_000_000) -> list[str]:
    """numpy's float64 reference against the sdf target's GLSL on this machine's GL, per point."""
    lines = ["| scene | numpy float64 (points/s) | GL float32 (points/s) |", "|---|---:|---:|"]
    rng = np.random.default_rng(1)
    for name in names:
        compiled = library.compile_file(os.path.join(ROOT, name), target="sdf").compiled
        field = mesh.sound_field(compiled.scene, compiled.analysis)
        box = compiled.analysis.bbox
        points = rng.uniform(box.lo, box.hi, size=(count, 3))
        started = time.perf_counter()
        for start in range(0, count, mesh.BATCH):
            field.evaluate(points[start:start + mesh.BATCH])
        numpy_rate = count / (time.perf_counter() - started)
        glsl = generate_sdf(compiled.scene, compiled.analysis)
        gl.evaluate_points(glsl, "sceneSDF(q.xyz)", points[:1024])  # compile once before timing
        started = time.perf_counter()
        gl.evaluate_points(glsl, "sceneSDF(q.xyz)", points)
        gl_rate = count / (time.perf_counter() - started)
        lines.append(f"| `{name}` | {numpy_rate:,.0f} | {gl_rate:,.0f} |")
        print(lines[-1], file=sys.stderr)
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--resolution", type=int, default=256)
    parser.add_argument("--resolutions", default="64,128,256,512")
    parser.add_argument("--out", default=os.path.join(ROOT, "docs", "mesh_measurements.md"))
    args = parser.parse_args()
    header = [
        "<!-- generated by scripts/mesh_report.py; rerun it to refresh -->",
        f"Measured on {os.cpu_count()} CPU cores, Python {platform.python_version()}, GL: {gl.renderer_name()}; "
        f"load average {os.getloadavg()[0]:.1f} when started (times are wall clock on a shared machine; "
        "the counts do not depend on it).",
        "",
        f"### Every 3D example and gallery scene at resolution {args.resolution}",
        "",
    ]
    body = gallery_table(args.resolution)
    body += ["", "### Time against resolution", ""]
    body += resolution_table(["examples/fig5_27_twisted_cube.sdf", "examples/design_card.sdf"],
                             [int(r) for r in args.resolutions.split(",")])
    body += ["", "### Evaluating the field: numpy against GL", ""]
    body += evaluator_table(["examples/fig5_27_twisted_cube.sdf", "examples/design_card.sdf",
                             "examples/revolve_extrude.sdf"])
    with open(args.out, "w", encoding="utf-8") as handle:
        handle.write("\n".join(header + body) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
