"""Measure sdflang mesh on the examples and the thesis gallery, and write docs/mesh.md's tables.

    python scripts/mesh_report.py [--resolution 256] [--out docs/mesh_measurements.md]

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

from sdflang import gl, library, mesh, reference
from sdflang.mesh_dual import dual_contour

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FLOOR_BOUNDS = "-1.5,-0.6,-1.5,1.5,1.2,1.5"  # for scenes on an infinite ground plane
UNSIGNED = {"fig05_18a_line.sdf", "fig05_18b_segment.sdf"}  # distances to curves: nothing inside
PLATES = ["examples/thesis/fig01_02_homeomorphism.sdf", "examples/thesis/fig01_04_blend.sdf"]


ONLY = [""]  # --only


def scenes():
    paths = sorted(glob.glob(os.path.join(ROOT, "examples", "*.sdf"))
                   + glob.glob(os.path.join(ROOT, "examples", "thesis", "*.sdf")))
    for path in paths:
        result = library.compile_file(path, target="sdf")
        if (result.ok and result.compiled.scene.dim == 3 and os.path.basename(path) not in UNSIGNED
                and ONLY[0] in path):
            yield os.path.relpath(path, ROOT), result.compiled


def closed(m: mesh.Mesh) -> bool:
    directed = np.concatenate([m.faces[:, [0, 1]], m.faces[:, [1, 2]], m.faces[:, [2, 0]]])
    n = len(m.vertices)
    keys = directed[:, 0] * n + directed[:, 1]
    unique, counts = np.unique(keys, return_counts=True)
    return len(m.faces) > 0 and counts.max() == 1 and bool(np.isin(directed[:, 1] * n + directed[:, 0], unique).all())


def run(compiled, resolution, evaluator="numpy", method=mesh.DEFAULT_METHOD):
    bounds = None if compiled.analysis.bbox.is_bounded else mesh.parse_bounds(FLOOR_BOUNDS, 3)
    started = time.perf_counter()
    m = mesh.mesh_scene(compiled.scene, compiled.analysis, bounds, resolution=resolution, evaluator=evaluator,
                        method=method)
    return m, time.perf_counter() - started, bounds is not None


def gallery_tables(resolution: int, low: int) -> tuple[list[str], list[str]]:
    """Per scene: skipping at ``resolution`` (numpy), and numpy against GL: the rate of each on
    10^6 points of the scene's box, and the whole mesh's time at ``low`` and ``resolution``."""
    skip_lines = ["| scene | field | cells skipped | evaluations | triangles | closed | sampling s | total s |",
                  "|---|---|---:|---:|---:|---|---:|---:|"]
    gl_lines = [f"| scene | numpy points/s | GL points/s | numpy {low} s | GL {low} s | numpy {resolution} s | "
                f"GL {resolution} s | GL margin / voxel at {resolution} | cells skipped, GL |",
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    skipped = []
    totals = {key: 0.0 for key in ("numpy low", "gl low", "numpy high", "gl high")}
    faster = {"low": 0, "high": 0}
    for name, compiled in scenes():
        numpy_rate, gl_rate = evaluation_rates(compiled)
        times = {}
        for evaluator in ("numpy", "gl"):
            for key, res in (("low", low), ("high", resolution)):
                m, total, floor = run(compiled, res, evaluator)
                times[evaluator, key] = total
                totals[f"{evaluator} {key}"] += total
                if evaluator == "numpy" and key == "high":
                    s = m.sampled
                    skipped.append(s.skipped_fraction)
                    skip_lines.append(
                        f"| `{name}`{' (bounds ' + FLOOR_BOUNDS + ')' if floor else ''} | {s.field} | "
                        f"{100 * s.skipped_fraction:.1f} % | {s.evaluations:,} | {len(m.faces):,} | "
                        f"{'yes' if closed(m) else 'NO'} | {s.seconds:.2f} | {total:.2f} |")
                    print(skip_lines[-1], file=sys.stderr)
                if evaluator == "gl" and key == "high":
                    gl_sampled = m.sampled
        for key in ("low", "high"):
            faster[key] += times["gl", key] < times["numpy", key]
        margin = gl_margin(compiled, gl_sampled.grid)
        gl_lines.append(f"| `{name}` | {numpy_rate:,.0f} | {gl_rate:,.0f} | {times['numpy', 'low']:.2f} | "
                        f"{times['gl', 'low']:.2f} | {times['numpy', 'high']:.2f} | {times['gl', 'high']:.2f} | "
                        f"{margin / gl_sampled.grid.voxel:.4f} | {100 * gl_sampled.skipped_fraction:.1f} % |")
        print(gl_lines[-1], file=sys.stderr)
    count = len(skipped)
    skip_lines += ["", f"Cells skipped: median {100 * np.median(skipped):.1f} %, lowest {100 * min(skipped):.1f} % "
                       f"over {count} scenes; {sum(f >= 0.85 for f in skipped)} of {count} at 85 % or more."]
    gl_lines += ["", f"Summed over the {count} scenes: at {low}, numpy {totals['numpy low']:.1f} s, GL "
                     f"{totals['gl low']:.1f} s (GL faster on {faster['low']}); at {resolution}, numpy "
                     f"{totals['numpy high']:.1f} s, GL {totals['gl high']:.1f} s (GL faster on {faster['high']})."]
    return skip_lines, gl_lines


def evaluation_rates(compiled, count=1_000_000) -> tuple[float, float]:
    """Points a second: numpy's float64 sound field, and the same field on GL (one program,
    batches of mesh.BATCH points, as the mesher runs it), on ``count`` points of the box."""
    from sdflang.mesh_gl import GLField

    box = compiled.analysis.bbox if compiled.analysis.bbox.is_bounded else mesh.parse_bounds(FLOOR_BOUNDS, 3)
    points = np.random.default_rng(1).uniform(box.lo, box.hi, size=(count, 3))
    field = mesh.sound_field(compiled.scene, compiled.analysis)
    started = time.perf_counter()
    for start in range(0, count, mesh.BATCH):
        field.evaluate(points[start:start + mesh.BATCH])
    numpy_rate = count / (time.perf_counter() - started)
    on_gl = GLField(compiled.scene, compiled.analysis, field, mesh.Grid.around(box, 64))
    try:
        started = time.perf_counter()
        for start in range(0, count, mesh.BATCH):
            on_gl.field.evaluate(points[start:start + mesh.BATCH])
        gl_rate = count / (time.perf_counter() - started)
    finally:
        on_gl.release()
    return numpy_rate, gl_rate


def gl_margin(compiled, grid) -> float:
    from sdflang.mesh_gl import GLField

    on_gl = GLField(compiled.scene, compiled.analysis, mesh.sound_field(compiled.scene, compiled.analysis), grid)
    on_gl.release()
    return on_gl.field.margin


def surface_errors(compiled, m: mesh.Mesh):
    """Mean and max |f| at the vertices (in voxels, the float64 reference field), and mean and
    max angle (degrees) between each face's normal and the reference's central-difference
    gradient at its centroid (faces of zero area left out). Vertices and faces within 1.5
    voxels of the grid's outer layer are left out: there the mesh is the cap where the bounds
    cut the shape (a floor), not the scene's surface (the grid has 2 voxels of padding, so
    this leaves out nothing of a shape inside its bounds)."""
    grid = m.sampled.grid
    h = grid.voxel
    lo, hi = grid.origin + 1.5 * h, grid.origin + (np.array(grid.shape) - 2.5) * h

    def inner(points):
        return np.all((points > lo) & (points < hi), axis=1)

    vertices = m.vertices[inner(m.vertices)]
    at_vertices = np.abs(reference.distance(compiled.scene, vertices)) / h
    corners = m.vertices[m.faces]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    area = np.linalg.norm(normals, axis=1)
    keep = (area > 1e-12 * h * h) & inner(corners.mean(axis=1))
    centroids = corners[keep].mean(axis=1)
    step = 1e-4 * h
    gradient = np.stack([reference.distance(compiled.scene, centroids + step * e)
                         - reference.distance(compiled.scene, centroids - step * e) for e in np.eye(3)], axis=1)
    length = np.linalg.norm(gradient, axis=1)
    good = length > 0
    cosine = np.einsum("ij,ij->i", normals[keep][good], gradient[good]) / (area[keep][good] * length[good])
    angles = np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))
    return at_vertices.mean(), at_vertices.max(), angles.mean(), angles.max()


def method_table(resolution: int) -> list[str]:
    """Marching cubes against dual contouring on the same sampled grid of each scene."""
    lines = ["| scene | method | triangles | closed | total s | mean \\|f(v)\\| | max \\|f(v)\\| | "
             "mean normal error | max normal error |",
             "|---|---|---:|---|---:|---:|---:|---:|---:|"]
    totals = {"mc": [], "dc": []}
    means = {"mc": [], "dc": []}
    for name, compiled in scenes():
        bounds = None if compiled.analysis.bbox.is_bounded else mesh.parse_bounds(FLOOR_BOUNDS, 3)
        field = mesh.sound_field(compiled.scene, compiled.analysis)
        grid = mesh.Grid.around(bounds or compiled.analysis.bbox, resolution)
        sampled = mesh.sample(field, grid)
        for method in ("mc", "dc"):
            started = time.perf_counter()
            m = mesh.triangulate(sampled) if method == "mc" else dual_contour(sampled, field.evaluate)
            total = sampled.seconds + time.perf_counter() - started
            if not len(m.faces):
                continue
            mean_f, max_f, mean_angle, max_angle = surface_errors(compiled, m)
            totals[method].append(total)
            means[method].append(mean_f)
            lines.append(f"| `{name}` | {method} | {len(m.faces):,} | {'yes' if closed(m) else 'NO'} | {total:.2f} | "
                         f"{mean_f:.4f} | {max_f:.3f} | {mean_angle:.2f}° | {max_angle:.1f}° |")
            print(lines[-1], file=sys.stderr)
    lines.append("")
    lines.append(f"|f(v)| in voxels (the float64 reference field, as written: for a scene that is not a bound "
                 f"it may exceed the distance). Over {len(totals['mc'])} scenes: total time, summed, "
                 f"marching cubes {sum(totals['mc']):.1f} s, dual contouring {sum(totals['dc']):.1f} s; "
                 f"median mean |f(v)| {np.median(means['mc']):.4f} against {np.median(means['dc']):.4f} voxels.")
    return lines


def resolution_table(names, resolutions) -> list[str]:
    lines = ["| scene | resolution | grid points | cells skipped | evaluations | triangles | total s |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for name in names:
        compiled = library.compile_file(os.path.join(ROOT, name), target="sdf").compiled
        for resolution in resolutions:
            m, total, _ = run(compiled, resolution, "numpy")
            s = m.sampled
            lines.append(f"| `{name}` | {resolution} | {int(np.prod(s.grid.shape)):,} | "
                         f"{100 * s.skipped_fraction:.1f} % | {s.evaluations:,} | {len(m.faces):,} | {total:.2f} |")
            print(lines[-1], file=sys.stderr)
    return lines


def plate_bounds(resolution: int) -> list[str]:
    """Why the thin plates cannot reach 85 %: the voxels whose corners have both signs hold
    surface, and no sound test can skip them (sampled on every grid point)."""
    lines = ["| scene | grid | voxels | voxels with corners of both signs | at most skippable | skipped |",
             "|---|---|---:|---:|---:|---:|"]
    for name in PLATES:
        compiled = library.compile_file(os.path.join(ROOT, name), target="sdf").compiled
        field = mesh.sound_field(compiled.scene, compiled.analysis)
        grid = mesh.Grid.around(compiled.analysis.bbox, resolution)
        everything = mesh.sample(mesh.SoundField(field.evaluate, field.how, False), grid).values < 0
        mixed = np.zeros(tuple(n - 1 for n in grid.shape), dtype=bool)
        first = everything[:-1, :-1, :-1]
        for dx in (0, 1):
            for dy in (0, 1):
                for dz in (0, 1):
                    corner = everything[dx:dx + mixed.shape[0], dy:dy + mixed.shape[1], dz:dz + mixed.shape[2]]
                    mixed |= corner != first
        voxels = mixed.size
        sampled = mesh.sample(field, grid)
        lines.append(f"| `{name}` | {' x '.join(str(n - 1) for n in grid.shape)} | {voxels:,} | "
                     f"{int(mixed.sum()):,} | {100 * (1 - mixed.sum() / voxels):.1f} % | "
                     f"{100 * sampled.skipped_fraction:.1f} % |")
        print(lines[-1], file=sys.stderr)
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--resolution", type=int, default=256)
    parser.add_argument("--low", type=int, default=128, help="the lower resolution of the numpy/GL comparison")
    parser.add_argument("--resolutions", default="64,128,256,512")
    parser.add_argument("--only", default="", help="measure only the scenes whose path contains this")
    parser.add_argument("--out", default=os.path.join(ROOT, "docs", "mesh_measurements.md"))
    args = parser.parse_args()
    ONLY[0] = args.only
    header = [
        "<!-- generated by scripts/mesh_report.py; rerun it to refresh -->",
        f"Measured on {os.cpu_count()} CPU cores, Python {platform.python_version()}, GL: {gl.renderer_name()}; "
        f"load average {os.getloadavg()[0]:.1f} when started (times are wall clock on a shared machine; "
        "the counts do not depend on it).",
        "",
        f"### Every 3D example and gallery scene at resolution {args.resolution}",
        "",
    ]
    skip_lines, gl_lines = gallery_tables(args.resolution, args.low)
    body = skip_lines
    body += ["", f"### The thin plates at resolution {args.resolution}: what any sound skipping could reach", ""]
    body += plate_bounds(args.resolution)
    body += ["", f"### Marching cubes against dual contouring at resolution {args.resolution}", ""]
    body += method_table(args.resolution)
    body += ["", "### Time against resolution", ""]
    body += resolution_table(["examples/fig5_27_twisted_cube.sdf", "examples/design_card.sdf"],
                             [int(r) for r in args.resolutions.split(",")])
    body += ["", "### Evaluating the field: numpy against GL", ""]
    body += gl_lines
    with open(args.out, "w", encoding="utf-8") as handle:
        handle.write("\n".join(header + body) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
