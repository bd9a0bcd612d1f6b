"""sdflang mesh: watertight, outward meshes near the surface, empty space skipped soundly.

Independent truths: the mesh's topology is checked edge by edge (every directed edge once,
its reverse once); vertex positions and volumes against the float64 reference field sampled
on its own (sign changes across each vertex, Monte Carlo volume, the analytic sphere); the
files are read back by small readers written from the formats' specifications.
"""

from __future__ import annotations

import glob
import os
import struct
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from sdflang import library, mesh, mesh_files, reference

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BOUNDS_OF_UNBOUNDED = "-1.5,-1.2,-1.5,1.5,1.2,1.5"

DEFORM_3D = "deform(box(0.25), (x + 0.3 * sin(4 * y), y, z * (1 + 0.5 * x)))"
TWIST_3D = "rotYZ(twist(box(0.2), 10), -pi/4)"


def compiled(text: str):
    result = library.compile_text(text, target="sdf")
    assert result.ok, result.formatted()
    return result.compiled


def compiled_file(path: str):
    result = library.compile_file(path, target="sdf")
    assert result.ok, result.formatted()
    return result.compiled


def scene_files_3d():
    paths = sorted(glob.glob(os.path.join(ROOT, "examples", "*.sdf"))
                   + glob.glob(os.path.join(ROOT, "examples", "thesis", "*.sdf")))
    return [p for p in paths if compiled_file(p).scene.dim == 3 and os.path.basename(p) not in UNSIGNED]


# Distances to a curve: never negative, so no inside to mesh (sdflang mesh warns of an empty mesh).
UNSIGNED = {"fig05_18a_line.sdf", "fig05_18b_segment.sdf"}


def make_mesh(c, resolution=48, bounds=None):
    """The scene's mesh: ``resolution`` voxels along the longest side, finer where the shape's
    box is thin (at least four voxels across its thinnest side)."""
    box = None if c.analysis.bbox.is_bounded and bounds is None else mesh.parse_bounds(
        bounds or BOUNDS_OF_UNBOUNDED, 3)
    extent = np.subtract((box or c.analysis.bbox).hi, (box or c.analysis.bbox).lo)
    voxel = min(extent.max() / resolution, extent[extent > 1e-6 * extent.max()].min() / 4)
    return mesh.mesh_scene(c.scene, c.analysis, box, voxel=voxel)


def assert_closed_and_oriented(m: mesh.Mesh) -> None:
    """Every directed edge appears exactly once and its reverse exactly once: no boundary, no
    edge shared by more than two triangles, neighbouring triangles wound alike."""
    assert len(m.faces) > 0
    directed = np.concatenate([m.faces[:, [0, 1]], m.faces[:, [1, 2]], m.faces[:, [2, 0]]])
    n = len(m.vertices)
    keys = directed[:, 0] * n + directed[:, 1]
    unique, counts = np.unique(keys, return_counts=True)
    assert counts.max() == 1, "a directed edge is used twice: inconsistent orientation or non-manifold"
    reverse = directed[:, 1] * n + directed[:, 0]
    assert np.isin(reverse, unique).all(), "an edge has no opposite: the mesh has a boundary"


@pytest.mark.parametrize("path", scene_files_3d(), ids=lambda p: os.path.relpath(p, ROOT))
def test_every_3d_example_meshes_closed_and_outward(path):
    m = make_mesh(compiled_file(path))
    assert_closed_and_oriented(m)
    assert m.volume > 0


@pytest.mark.parametrize("text", [TWIST_3D, DEFORM_3D, "smooth_union(box(0.2), translate(sphere(0.2), (0.25, 0, 0)), k: 0.1)"])
def test_inexact_fields_mesh_closed_and_outward(text):
    m = make_mesh(compiled(text), resolution=64)
    assert_closed_and_oriented(m)
    assert m.volume > 0


@pytest.mark.parametrize("text", [TWIST_3D, DEFORM_3D, "torus(0.3, 0.1)"])
def test_every_vertex_is_within_one_voxel_of_the_surface(text):
    """Along some axis, the reference field changes sign within one voxel either side of the
    vertex (so a surface point lies within a voxel): first tried at -h, 0, h, then, for the
    vertices near thin parts where the sign changes twice, at 65 points over [-h, h]."""
    c = compiled(text)
    m = make_mesh(c, resolution=64)
    h = m.sampled.grid.voxel
    unproved = m.vertices
    for samples in (3, 65):
        t = np.linspace(-h, h, samples)
        points = unproved[:, None, None, :] + t[None, None, :, None] * np.eye(3)[None, :, None, :]
        values = reference.distance(c.scene, points.reshape(-1, 3)).reshape(len(unproved), 3 * samples)
        proved = (values.min(axis=1) <= 0) & (values.max(axis=1) >= 0)
        unproved = unproved[~proved]
    assert len(unproved) == 0, f"{len(unproved)} of {len(m.vertices)} vertices have no surface within a voxel"


def test_exact_field_vertices_lie_within_a_voxel_of_a_sphere():
    m = make_mesh(compiled("sphere(0.4)"), resolution=64)
    radii = np.linalg.norm(m.vertices, axis=1)
    assert np.abs(radii - 0.4).max() <= m.sampled.grid.voxel
    assert m.volume == pytest.approx(4 / 3 * np.pi * 0.4 ** 3, rel=0.01)


@pytest.mark.parametrize("text", [TWIST_3D, DEFORM_3D, "union(box(0.3), translate(sphere(0.2), (0.4, 0, 0)))"])
def test_volume_matches_a_monte_carlo_estimate_of_the_field(text):
    c = compiled(text)
    m = make_mesh(c, resolution=96)
    grid = m.sampled.grid
    lo = grid.origin
    hi = grid.origin + (np.array(grid.shape) - 1) * grid.voxel
    rng = np.random.default_rng(7)
    points = rng.uniform(lo, hi, size=(1_000_000, 3))
    inside = np.count_nonzero(reference.distance(c.scene, points) < 0) / len(points)
    estimate = inside * float(np.prod(hi - lo))
    assert m.volume == pytest.approx(estimate, rel=0.01)


@pytest.mark.parametrize("text", [TWIST_3D, DEFORM_3D])
def test_skipping_changes_nothing(text):
    """Cells skipped with the analysis's bound held no surface: the grid signs and the mesh are
    those of sampling every point."""
    c = compiled(text)
    grid = mesh.Grid.around(c.analysis.bbox, 64)
    field = mesh.sound_field(c.scene, c.analysis)
    skipped = mesh.sample(field, grid)
    everything = mesh.sample(mesh.SoundField(field.evaluate, field.how, skips=False), grid)
    assert skipped.skipped_fraction > 0.2 and everything.skipped_fraction == 0
    assert np.array_equal(np.sign(skipped.values), np.sign(everything.values))
    a, b = mesh.triangulate(skipped), mesh.triangulate(everything)
    assert np.array_equal(a.faces, b.faces) and np.allclose(a.vertices, b.vertices)


def test_assuming_1_lipschitz_would_skip_surface_of_the_twist():
    """What the analysis is for: treating the twisted field as 1-Lipschitz (as meshers that
    ignore L do) skips cells that hold surface, so the grid's signs go wrong."""
    c = compiled(TWIST_3D)
    grid = mesh.Grid.around(c.analysis.bbox, 64)
    raw = mesh.SoundField(lambda p: reference.distance(c.scene, p), "raw", skips=True)
    naive = mesh.sample(raw, grid)
    truth = mesh.sample(mesh.SoundField(raw.evaluate, "raw", skips=False), grid)
    assert c.analysis.lipschitz > 1
    assert not np.array_equal(np.sign(naive.values), np.sign(truth.values))


def test_outline_of_a_2d_scene_encloses_its_area():
    c = compiled("subtract(circle(0.5), circle(0.25))")
    outline = mesh.mesh_scene(c.scene, c.analysis, resolution=256)
    assert len(outline.loops) == 2
    assert outline.area == pytest.approx(np.pi * (0.5 ** 2 - 0.25 ** 2), rel=0.01)


# --- files --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def torus_mesh():
    return make_mesh(compiled("torus(0.3, 0.1)"), resolution=40)


def test_stl_reads_back(torus_mesh):
    data = mesh_files.stl_bytes(torus_mesh)
    (count,) = struct.unpack_from("<I", data, 80)
    assert count == len(torus_mesh.faces) and len(data) == 84 + 50 * count
    first = struct.unpack_from("<12fH", data, 84)
    corners = np.array(first[3:12]).reshape(3, 3)
    assert np.allclose(corners, torus_mesh.vertices[torus_mesh.faces[0]], atol=1e-6)
    normal = np.array(first[:3])
    assert normal @ np.cross(corners[1] - corners[0], corners[2] - corners[0]) > 0


def test_obj_reads_back(torus_mesh):
    lines = mesh_files.obj_bytes(torus_mesh).decode().splitlines()
    vertices = np.array([[float(x) for x in line.split()[1:]] for line in lines if line.startswith("v ")])
    faces = np.array([[int(i) - 1 for i in line.split()[1:]] for line in lines if line.startswith("f ")])
    assert np.allclose(vertices, torus_mesh.vertices, atol=1e-6)
    assert np.array_equal(faces, torus_mesh.faces)


def test_ply_reads_back(torus_mesh):
    data = mesh_files.ply_bytes(torus_mesh)
    header, body = data.split(b"end_header\n", 1)
    words = header.decode().split()
    vertices = int(words[words.index("vertex") + 1])
    faces = int(words[words.index("face") + 1])
    assert (vertices, faces) == (len(torus_mesh.vertices), len(torus_mesh.faces))
    xyz = np.frombuffer(body[:12 * vertices], dtype="<f4").reshape(-1, 3)
    records = np.frombuffer(body[12 * vertices:], dtype=np.dtype([("n", "u1"), ("i", "<i4", 3)]))
    assert np.allclose(xyz, torus_mesh.vertices, atol=1e-6)
    assert (records["n"] == 3).all() and np.array_equal(records["i"], torus_mesh.faces)


def test_svg_paths_are_the_loops():
    c = compiled("circle(0.5)")
    outline = mesh.mesh_scene(c.scene, c.analysis, resolution=64)
    root = ElementTree.fromstring(mesh_files.svg_bytes(outline))
    path = root.find(".//{http://www.w3.org/2000/svg}path")
    assert path.get("d").count("M ") == len(outline.loops) == 1
    numbers = [float(t) for t in path.get("d").replace("M", " ").replace("L", " ").replace("Z", " ").split()]
    points = np.array(numbers).reshape(-1, 2)
    assert np.abs(np.linalg.norm(points, axis=1) - 0.5).max() < outline.sampled.grid.voxel


# --- the command ----------------------------------------------------------------------------


def run_mesh(*args, stdin=None, cwd=None):
    return subprocess.run([sys.executable, "-P", "-m", "sdflang", "mesh", *args], input=stdin,
                          capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("name", sorted(UNSIGNED))
def test_unsigned_fields_mesh_to_nothing(name):
    c = compiled_file(os.path.join(ROOT, "examples", "thesis", name))
    m = make_mesh(c, resolution=32)
    assert len(m.faces) == 0 and np.all(m.sampled.values > 0)


def test_a_shape_thinner_than_a_voxel_gives_a_warning(tmp_path):
    out = tmp_path / "sheet.stl"
    done = run_mesh("-", "-o", str(out), "--resolution", "8", stdin="box((0.5, 0.5, 0.004))\n")
    assert done.returncode == 0
    assert "warning: the mesh is empty" in done.stderr and "--voxel" in done.stderr


def test_command_writes_each_format(tmp_path):
    scene = tmp_path / "ring.sdf"
    scene.write_text("torus(0.3, 0.1)\n")
    for extension in (".stl", ".obj", ".ply"):
        out = tmp_path / f"ring{extension}"
        done = run_mesh(str(scene), "-o", str(out), "--resolution", "32")
        assert done.returncode == 0, done.stderr
        assert out.stat().st_size > 1000
        assert "% of cells skipped" in done.stderr and "Traceback" not in done.stderr


def test_unbounded_scene_is_a_located_error_and_writes_nothing(tmp_path):
    scene = tmp_path / "floor.sdf"
    scene.write_text("// a floor\nunion(sphere(0.3),\n      plane((0, 1, 0), 0))\n")
    out = tmp_path / "floor.stl"
    out.write_bytes(b"keep me")
    done = run_mesh(str(scene), "-o", str(out))
    assert done.returncode == 1
    assert f"{scene}:3:7: error: the scene is unbounded (plane extends to infinity)" in done.stderr
    assert "--bounds=x0,y0,z0,x1,y1,z1" in done.stderr and "^" in done.stderr
    assert out.read_bytes() == b"keep me"
    done = run_mesh(str(scene), "-o", str(out), "--bounds=-1,-0.5,-1,1,0.5,1", "--resolution", "24")
    assert done.returncode == 0, done.stderr
    assert out.read_bytes() != b"keep me"


@pytest.mark.parametrize("args, message", [
    (["-o", "out.step"], "mesh writes .stl, .obj, .ply"),
    (["-o", "out.svg"], "a 3D scene meshes to an STL, OBJ or PLY file"),
    (["-o", "out.stl", "--bounds", "1,2,3"], "--bounds takes auto or 6 numbers"),
    (["-o", "out.stl", "--bounds=1,1,1,0,2,2"], "each low corner coordinate must be below the high one"),
    (["-o", "out.stl", "--voxel", "0"], "--voxel must be a positive size"),
    (["-o", "out.stl", "--resolution", "5000"], "too large to sample"),
])
def test_bad_requests_are_usage_errors(tmp_path, args, message):
    scene = tmp_path / "ball.sdf"
    scene.write_text("sphere(0.3)\n")
    done = run_mesh(str(scene), *args, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert message in done.stderr and "Traceback" not in done.stderr
    assert not any(p.name.startswith("out") for p in tmp_path.iterdir())


def test_2d_scene_to_a_mesh_format_says_what_it_needs(tmp_path):
    done = run_mesh("-", "-o", str(tmp_path / "c.stl"), stdin="circle(0.3)\n")
    assert done.returncode == 2
    assert "a 2D scene meshes to an SVG outline (extrude or revolve it for a 3D mesh)" in done.stderr
    done = run_mesh("-", "-o", str(tmp_path / "c.svg"), stdin="circle(0.3)\n")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "c.svg").read_text().startswith("<?xml")


def test_scene_errors_are_reported_at_their_line(tmp_path):
    scene = tmp_path / "bad.sdf"
    scene.write_text("sphere(0.3\n")
    done = run_mesh(str(scene), "-o", str(tmp_path / "bad.stl"))
    assert done.returncode == 1 and f"{scene}:" in done.stderr and "error:" in done.stderr
    assert not (tmp_path / "bad.stl").exists()
