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

from sdflang import library, mesh, mesh_dual, mesh_files, reference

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


def make_mesh(c, resolution=48, bounds=None, method="mc"):
    """The scene's mesh: ``resolution`` voxels along the longest side, finer where the shape's
    box is thin (at least four voxels across its thinnest side)."""
    box = None if c.analysis.bbox.is_bounded and bounds is None else mesh.parse_bounds(
        bounds or BOUNDS_OF_UNBOUNDED, 3)
    extent = np.subtract((box or c.analysis.bbox).hi, (box or c.analysis.bbox).lo)
    voxel = min(extent.max() / resolution, extent[extent > 1e-6 * extent.max()].min() / 4)
    return mesh.mesh_scene(c.scene, c.analysis, box, voxel=voxel, method=method)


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


METHODS = ("mc", "dc")


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("path", scene_files_3d(), ids=lambda p: os.path.relpath(p, ROOT))
def test_every_3d_example_meshes_closed_and_outward(path, method):
    m = make_mesh(compiled_file(path), method=method)
    assert_closed_and_oriented(m)
    assert m.volume > 0


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("text", [TWIST_3D, DEFORM_3D, "smooth_union(box(0.2), translate(sphere(0.2), (0.25, 0, 0)), k: 0.1)"])
def test_inexact_fields_mesh_closed_and_outward(text, method):
    m = make_mesh(compiled(text), resolution=64, method=method)
    assert_closed_and_oriented(m)
    assert m.volume > 0


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("text", [TWIST_3D, DEFORM_3D, "torus(0.3, 0.1)", "rotYZ(rotXY(box((0.3, 0.2, 0.25)), 0.5), 0.3)"])
def test_every_vertex_is_within_one_voxel_of_the_surface(text, method):
    """The reference field changes sign within the ball of one voxel around each vertex (the
    ball is connected, so a surface point lies in it): first tried along the axes at -h, 0, h,
    then at 65 points over [-h, h] (vertices near thin parts, where the sign changes twice),
    then, for dual contouring's vertices on a convex edge or corner (whose inside, a wedge,
    the axis lines from a point just outside may miss), at 512 points on the ball's sphere."""
    c = compiled(text)
    m = make_mesh(c, resolution=64, method=method)
    h = m.sampled.grid.voxel
    unproved = m.vertices
    for samples in (3, 65):
        t = np.linspace(-h, h, samples)
        points = unproved[:, None, None, :] + t[None, None, :, None] * np.eye(3)[None, :, None, :]
        values = reference.distance(c.scene, points.reshape(-1, 3)).reshape(len(unproved), 3 * samples)
        proved = (values.min(axis=1) <= 0) & (values.max(axis=1) >= 0)
        unproved = unproved[~proved]
    directions = np.random.default_rng(3).normal(size=(512, 3))
    directions *= h / np.linalg.norm(directions, axis=1, keepdims=True)
    points = np.concatenate([unproved[:, None, :], unproved[:, None, :] + directions[None]], axis=1)
    values = reference.distance(c.scene, points.reshape(-1, 3)).reshape(len(unproved), 513)
    unproved = unproved[~((values.min(axis=1) <= 0) & (values.max(axis=1) >= 0))]
    assert len(unproved) == 0, f"{len(unproved)} of {len(m.vertices)} vertices have no surface within a voxel"


@pytest.mark.parametrize("method", METHODS)
def test_exact_field_vertices_lie_within_a_voxel_of_a_sphere(method):
    m = make_mesh(compiled("sphere(0.4)"), resolution=64, method=method)
    radii = np.linalg.norm(m.vertices, axis=1)
    assert np.abs(radii - 0.4).max() <= m.sampled.grid.voxel
    assert m.volume == pytest.approx(4 / 3 * np.pi * 0.4 ** 3, rel=0.01)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("text", [TWIST_3D, DEFORM_3D, "union(box(0.3), translate(sphere(0.2), (0.4, 0, 0)))"])
def test_volume_matches_a_monte_carlo_estimate_of_the_field(text, method):
    c = compiled(text)
    m = make_mesh(c, resolution=96, method=method)
    grid = m.sampled.grid
    lo = grid.origin
    hi = grid.origin + (np.array(grid.shape) - 1) * grid.voxel
    rng = np.random.default_rng(7)
    points = rng.uniform(lo, hi, size=(1_000_000, 3))
    inside = np.count_nonzero(reference.distance(c.scene, points) < 0) / len(points)
    estimate = inside * float(np.prod(hi - lo))
    assert m.volume == pytest.approx(estimate, rel=0.01)


PLATES = "union(translate(box((0.415, 0.415, 0.01)), (-0.435, 0, 0.01)), translate(box((0.415, 0.415, 0.01)), (0.435, 0, 0.01)))"


@pytest.mark.parametrize("text", [TWIST_3D, DEFORM_3D, PLATES])
def test_skipping_changes_nothing(text):
    """Cells skipped with the analysis's bound held no surface: the grid signs and the meshes
    (both methods) are those of sampling every point. The plates of figure 1.2, 0.02 thick,
    are skipped mostly at the last level, single voxels tested at a corner."""
    c = compiled(text)
    grid = mesh.Grid.around(c.analysis.bbox, 64 if text != PLATES else 200)
    field = mesh.sound_field(c.scene, c.analysis)
    skipped = mesh.sample(field, grid)
    everything = mesh.sample(mesh.SoundField(field.evaluate, field.how, skips=False), grid)
    assert skipped.skipped_fraction > 0.2 and everything.skipped_fraction == 0
    # Every grid point is evaluated at most once, the cells' centres and corners included.
    assert skipped.evaluations < everything.evaluations == np.prod(grid.shape)
    assert np.array_equal(np.sign(skipped.values), np.sign(everything.values))
    a, b = mesh.triangulate(skipped), mesh.triangulate(everything)
    assert np.array_equal(a.faces, b.faces) and np.allclose(a.vertices, b.vertices)
    a, b = mesh_dual.dual_contour(skipped, field.evaluate), mesh_dual.dual_contour(everything, field.evaluate)
    assert np.array_equal(a.faces, b.faces) and np.allclose(a.vertices, b.vertices)


GL_SCENES = [TWIST_3D, DEFORM_3D, PLATES, "smooth_union(box(0.2), translate(sphere(0.2), (0.25, 0, 0)), k: 0.1)"]


def _gl_field(c, grid, field=None):
    from sdflang.mesh_gl import GLField

    return GLField(c.scene, c.analysis, field or mesh.sound_field(c.scene, c.analysis), grid)


@pytest.mark.parametrize("text", GL_SCENES)
def test_gl_field_is_the_sound_field_within_its_margin(text):
    """The GLSL the GL evaluator runs is the field the reference samples (corrected where it
    is corrected), within the float32 margin the skip test allows for, and the margin is a
    small part of a voxel (so that it costs little skipping)."""
    c = compiled(text)
    grid = mesh.Grid.around(c.analysis.bbox, 64)
    field = mesh.sound_field(c.scene, c.analysis)
    on_gl = _gl_field(c, grid, field)
    try:
        points = np.random.default_rng(11).uniform(grid.origin, grid.origin + (np.array(grid.shape) - 1) * grid.voxel,
                                                   size=(50_000, 3))
        difference = np.abs(on_gl.field.evaluate(points) - field.evaluate(points))
    finally:
        on_gl.release()
    assert difference.max() <= on_gl.field.margin
    assert on_gl.field.margin < 0.01 * grid.voxel


def test_gl_field_divides_as_the_sound_field_does():
    """A field divided by the scene's L (what sound_field makes where no correction applies)
    is divided on GL too."""
    c = compiled("sphere(0.3)")
    grid = mesh.Grid.around(c.analysis.bbox, 32)
    halved = mesh.SoundField(lambda p: reference.distance(c.scene, p) / 2.0, "divided by L = 2", True, divisor=2.0)
    on_gl = _gl_field(c, grid, halved)
    try:
        points = np.array([[0.5, 0.0, 0.0], [0.0, 0.1, 0.0]])
        assert np.allclose(on_gl.field.evaluate(points), [0.1, -0.1], atol=1e-6)
    finally:
        on_gl.release()


@pytest.mark.parametrize("text", GL_SCENES[:3])
def test_skipping_on_gl_changes_nothing(text):
    """With float32 values from GL, skipping (its test widened by the margin) leaves the grid's
    signs those of sampling every point on GL; and those agree with the float64 reference's
    wherever the reference is farther than the margin from 0."""
    c = compiled(text)
    grid = mesh.Grid.around(c.analysis.bbox, 64 if text != PLATES else 200)
    field = mesh.sound_field(c.scene, c.analysis)
    on_gl = _gl_field(c, grid, field)
    try:
        skipped = mesh.sample(on_gl.field, grid)
        everything = mesh.sample(mesh.SoundField(on_gl.field.evaluate, "gl", False), grid)
    finally:
        on_gl.release()
    assert skipped.skipped_fraction > 0.2 and everything.skipped_fraction == 0
    assert np.array_equal(np.sign(skipped.values), np.sign(everything.values))
    truth = mesh.sample(mesh.SoundField(field.evaluate, field.how, False), grid)
    clear = np.abs(truth.values) > on_gl.field.margin
    assert np.array_equal(np.sign(everything.values)[clear], np.sign(truth.values)[clear])


def test_command_meshes_on_gl(tmp_path):
    out = tmp_path / "ring.stl"
    done = run_mesh("-", "-o", str(out), "--resolution", "32", "--evaluator", "gl", stdin="torus(0.3, 0.1)\n")
    assert done.returncode == 0, done.stderr
    assert "on GL (float32)" in done.stderr and out.stat().st_size > 1000


def test_plates_are_skipped_at_the_last_level():
    """Without the last level (single voxels tested at the corner they share with their
    2-voxel parent), the 3-voxel-thick plates leave almost every 2-voxel cell holding surface."""
    c = compiled(PLATES)
    grid = mesh.Grid.around(c.analysis.bbox, 256)
    sampled = mesh.sample(mesh.sound_field(c.scene, c.analysis), grid)
    assert sampled.skipped_fraction > 0.25


# Values at the corners of two cells of examples/hero.sdf at resolution 48 (indexed [x][y][z]),
# stacked along z: the face between them is a saddle (corners (0, 1) and (1, 0) inside) whose
# two segments belong to one piece of surface in each cell.
SADDLE_SHARED = np.array([[[0.0509, 0.0015, 0.0093], [0.0430, -0.0181, -0.0062]],
                          [[0.0426, -0.0195, -0.0072], [0.0546, 0.0088, 0.0156]]])


def test_a_saddle_shared_by_one_piece_each_side(monkeypatch):
    """Dual contouring with one vertex per piece gives the edge between the two cells' vertices
    four triangles; flipping the saddle's decision makes the mesh closed and manifold. The
    field is the grid's own trilinear interpolant (padded with an outside layer)."""
    from scipy.interpolate import RegularGridInterpolator

    from sdflang import mesh_dual

    values = np.full((6, 6, 7), 0.05)
    values[2:4, 2:4, 2:5] = SADDLE_SHARED
    grid = mesh.Grid(np.zeros(3), 0.01, values.shape)
    axes = [np.arange(n) * grid.voxel for n in values.shape]
    interpolant = RegularGridInterpolator(axes, values)

    def field(points):
        return interpolant(np.clip(points, 0.0, [a[-1] for a in axes]))

    sampled = mesh.Sampled(grid, values.astype(np.float32), "trilinear", 0, 0, 0, 0.0)
    assert_closed_and_oriented(mesh_dual.dual_contour(sampled, field))
    monkeypatch.setattr(mesh_dual, "MAX_FLIP_ROUNDS", 0)
    with pytest.raises(AssertionError, match="used twice"):
        assert_closed_and_oriented(mesh_dual.dual_contour(sampled, field))


def _rotation_yz(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rotation_xy(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


BOX_HALF = np.array([0.3, 0.2, 0.25])
BOX_CORNERS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * BOX_HALF
SHARP_BOXES = [
    # Off the grid's planes, so that no face or corner falls on a grid point.
    ("translate(box((0.3, 0.2, 0.25)), (0.013, 0.007, 0.003))", BOX_CORNERS + [0.013, 0.007, 0.003]),
    # rotXY turns +X towards +Y (about +z), rotYZ +Y towards +Z (about +x): docs/catalogue.md.
    ("rotYZ(rotXY(box((0.3, 0.2, 0.25)), 0.5), 0.3)", BOX_CORNERS @ (_rotation_yz(0.3) @ _rotation_xy(0.5)).T),
]


@pytest.mark.parametrize("text, corners", SHARP_BOXES, ids=["box", "rotated box"])
def test_dual_contouring_keeps_the_edges_and_corners_of_a_box(text, corners):
    """Marching cubes cuts a box's edges and corners off (its vertices lie on grid edges, its
    triangles across the corner); dual contouring's vertices lie on the faces, edges and
    corners (up to where a corner's cell lacks crossings of one of its faces). Measured with
    the reference field at the vertices and at the face centroids, and by the distance from
    each true corner to the nearest vertex, in voxels."""
    c = compiled(text)
    assert np.abs(reference.distance(c.scene, corners)).max() < 1e-12  # the corners are the box's
    error = {}
    for method in METHODS:
        m = make_mesh(c, resolution=40, method=method)
        h = m.sampled.grid.voxel
        at_vertices = np.abs(reference.distance(c.scene, m.vertices)) / h
        at_centroids = np.abs(reference.distance(c.scene, m.vertices[m.faces].mean(axis=1))) / h
        nearest = np.linalg.norm(corners[:, None, :] - m.vertices[None, :, :], axis=2).min(axis=1) / h
        error[method] = (at_vertices.mean(), at_vertices.max(), at_centroids.mean(), at_centroids.max(), nearest)
    (mc_mean, mc_max, mc_centroid_mean, mc_centroid_max, mc_corner) = error["mc"]
    (dc_mean, dc_max, dc_centroid_mean, dc_centroid_max, dc_corner) = error["dc"]
    assert dc_mean < mc_mean / 4 and dc_max < 0.6 * mc_max
    assert dc_centroid_mean < mc_centroid_mean / 10 and dc_centroid_max < mc_centroid_max / 3
    assert mc_corner.min() > 0.5 and dc_corner.max() < 0.3 and dc_corner.mean() < mc_corner.mean() / 4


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
