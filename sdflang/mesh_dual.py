"""Dual contouring of a sampled grid (``sdflang mesh --method dc``).

Marching cubes puts its vertices on the grid's edges, so a sharp edge or corner of the shape
is cut off by up to a voxel. Dual contouring puts its vertices inside the cells instead, each
where the tangent planes of the surface in that cell meet, and so reproduces edges and
corners. On the same kept cells as marching cubes (:func:`sdflang.mesh_sampling.sample`):

1. **Hermite data.** Every grid edge whose ends have opposite signs is crossed by the surface.
   The crossing is found by a few steps of the Illinois variant of regula falsi on the
   float64 field (started from the grid's own values), and the surface normal there is the
   field's central-difference gradient.
2. **Patches.** A cell gets one vertex per piece of surface inside it. The pieces are read off
   the cell's faces: on each face, the crossed edges are paired by the segments joining them
   (a face with four crossed edges, a saddle, is decided by the asymptotic decider on the
   face's four values, which both cells sharing the face compute alike); a piece is a cycle
   of crossed edges linked by these pairs. One vertex per cell, as in the original method,
   would join separate pieces (two sheets meeting at a cell corner) into a non-manifold
   vertex and, at a saddle face, give an edge four triangles. One vertex per piece (as in
   Nielson's dual marching cubes) still gives an edge four triangles where a saddle face's
   two segments belong to one piece in both cells beside it (a thin neck crossing the face);
   there the face's decision is flipped, which splits the pieces (up to
   :data:`MAX_FLIP_ROUNDS` rounds; test_mesh.py::test_a_saddle_shared_by_one_piece_each_side
   has such a face, met on examples/hero.sdf).
3. **Vertices.** Each piece's vertex minimises the quadric error sum (n_i . (x - p_i))^2
   over its crossings p_i with normals n_i, relative to the crossings' mean (the mass point):
   directions along which the normals do not constrain x (eigenvalues of the normal matrix
   below :data:`TRUNCATION` times the largest) keep the mass point's coordinate. The vertex is
   then kept in its cell (:func:`_minimise_in_cells`).
4. **Faces.** Each crossed edge gives one quad through the vertices of the pieces it belongs
   to in its four cells, wound so that its normal points from the inside end of the edge to
   the outside end, and split into two triangles along the diagonal whose triangles face
   most nearly along the crossing's normal.

The grid's outer layer counts as outside (a cap where the bounds cut the shape): the field
used for the Hermite data is max(f, box), box the signed distance to the box halfway between
the outer layer and the next, whose signs at the grid points are the grid's.
"""

from __future__ import annotations

import numpy as np

from .mesh_sampling import BATCH, Grid, Mesh, Sampled

# Eigenvalues of a piece's normal matrix below this fraction of the largest are dropped: its
# normals do not pin the vertex down along that direction (a flat or a cylindrical piece).
TRUNCATION = 0.02
# Regula-falsi steps per crossing (each one field evaluation per crossed edge).
CROSSING_STEPS = 6
# Rounds of the active set that keeps a vertex in its cell.
CLAMP_ROUNDS = 3
# Rounds of flipping the saddle decision of faces where the mesh is not a manifold.
MAX_FLIP_ROUNDS = 4
# The central-difference step, in voxels.
GRADIENT_STEP = 1e-3


def _cube_edges():
    """The 12 edges of a cell, numbered 4 a + 2 u + v: along axis a, at offset u along axis
    (a + 1) % 3 and v along (a + 2) % 3. Each edge: its two corners (bit x + 2 y + 4 z)."""
    edges = []
    for a in range(3):
        b, c = (a + 1) % 3, (a + 2) % 3
        for u in (0, 1):
            for v in (0, 1):
                ends = []
                for t in (0, 1):
                    corner = [0, 0, 0]
                    corner[a], corner[b], corner[c] = t, u, v
                    ends.append(corner[0] + 2 * corner[1] + 4 * corner[2])
                edges.append(tuple(ends))
    return edges


CUBE_EDGES = _cube_edges()


def _edge_number(axis: int, offsets: dict) -> int:
    """The cube edge along ``axis`` at the given offsets (axis -> 0|1) along the other two."""
    return 4 * axis + 2 * offsets[(axis + 1) % 3] + offsets[(axis + 2) % 3]


def _face_layout():
    """Per face (normal axis n, side s), numbered 2 n + s: its corners (i, j) along the axes
    p = (n + 1) % 3 and q = (n + 2) % 3 as cube corner bits, and the edges around each corner
    (the p-edge of row j, the q-edge of column i)."""
    faces = []
    for n in range(3):
        p, q = (n + 1) % 3, (n + 2) % 3
        for s in (0, 1):
            corners, around = {}, {}
            for i in (0, 1):
                for j in (0, 1):
                    corner = [0, 0, 0]
                    corner[n], corner[p], corner[q] = s, i, j
                    corners[i, j] = corner[0] + 2 * corner[1] + 4 * corner[2]
                    around[i, j] = (_edge_number(p, {n: s, q: j}), _edge_number(q, {n: s, p: i}))
            faces.append((corners, around))
    return faces


FACES = _face_layout()


def _pieces(key: int) -> np.ndarray:
    """Which piece of surface (0..3) each of the 12 cube edges belongs to (-1: not crossed), for
    the corner signs in key's low 8 bits (1: inside) and the saddle decisions in bits 8-13
    (1: the face's corners (0, 0) and (1, 1) are joined through the face)."""
    inside = [(key >> bit) & 1 for bit in range(8)]
    crossed = [inside[a] != inside[b] for a, b in CUBE_EDGES]
    parent = list(range(12))

    def find(e):
        while parent[e] != e:
            parent[e] = parent[parent[e]]
            e = parent[e]
        return e

    def join(e, f):
        parent[find(e)] = find(f)

    for number, (corners, around) in enumerate(FACES):
        on_face = sorted({e for pair in around.values() for e in pair if crossed[e]})
        if len(on_face) == 2:
            join(*on_face)
        elif len(on_face) == 4:
            diagonal_joined = (key >> (8 + number)) & 1
            cut_off = [(1, 0), (0, 1)] if diagonal_joined else [(0, 0), (1, 1)]
            for corner in cut_off:
                join(*around[corner])
    roots = {}
    pieces = np.full(12, -1, dtype=np.int64)
    for e in range(12):
        if crossed[e]:
            pieces[e] = roots.setdefault(find(e), len(roots))
    return pieces


def _saddle_decisions(corner_values: np.ndarray) -> np.ndarray:
    """Bits 8-13 of each cell's key: for each face whose four corners alternate in sign, whether
    its bilinear interpolant joins corners (0, 0) and (1, 1) (the asymptotic decider: the value
    at the saddle point has their sign). Zero elsewhere, so that keys repeat."""
    inside = corner_values < 0
    bits = np.zeros(len(corner_values), dtype=np.int64)
    for number, (corners, _) in enumerate(FACES):
        a00, a10, a01, a11 = (corner_values[:, corners[c]] for c in ((0, 0), (1, 0), (0, 1), (1, 1)))
        i00, i10, i01, i11 = (inside[:, corners[c]] for c in ((0, 0), (1, 0), (0, 1), (1, 1)))
        saddle = (i00 == i11) & (i10 == i01) & (i00 != i10)
        with np.errstate(divide="ignore", invalid="ignore"):
            centre = (a00 * a11 - a10 * a01) / (a00 + a11 - a10 - a01)
        joined = saddle & ((centre < 0) == i00)
        bits |= joined.astype(np.int64) << (8 + number)
    return bits


def _bounded(evaluate, grid: Grid):
    """The field for Hermite data: max(f, box), box the signed distance to the box halfway
    between the grid's outer layer (outside) and the next layer."""
    lo = grid.origin + 0.5 * grid.voxel
    hi = grid.origin + (np.array(grid.shape) - 1.5) * grid.voxel
    centre, half = (lo + hi) / 2, (hi - lo) / 2

    def field(points: np.ndarray) -> np.ndarray:
        out = np.empty(len(points))
        for start in range(0, len(points), BATCH):
            chunk = points[start:start + BATCH]
            q = np.abs(chunk - centre) - half
            box = np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)
            out[start:start + len(chunk)] = np.maximum(evaluate(chunk), box)
        return out

    return field


def _crossings(field, start: np.ndarray, step: np.ndarray, v0: np.ndarray, v1: np.ndarray, progress=None):
    """Where the field is zero on the segments start + t step, t in [0, 1], with values v0 < 0 <=
    v1 or v0 >= 0 > v1 at the ends: Illinois regula falsi, :data:`CROSSING_STEPS` steps."""
    t0, t1 = np.zeros(len(start)), np.ones(len(start))
    f0, f1 = v0.astype(np.float64), v1.astype(np.float64)
    side = np.zeros(len(start), dtype=np.int8)  # which end was kept last time (Illinois halving)
    for _ in range(CROSSING_STEPS):
        t = t0 - f0 * (t1 - t0) / (f1 - f0)
        t = np.clip(t, t0, t1)
        ft = field(start + t[:, None] * step)
        if progress is not None:
            progress.update(len(start))
        same_as_0 = (ft < 0) == (f0 < 0)
        exact = ft == 0
        # Replace the end whose sign ft has; halve the other end's value when it is kept twice.
        t0 = np.where(same_as_0, t, t0)
        f0 = np.where(same_as_0, ft, np.where(side == 1, f0 / 2, f0))
        t1 = np.where(same_as_0, t1, t)
        f1 = np.where(same_as_0, np.where(side == -1, f1 / 2, f1), ft)
        side = np.where(same_as_0, -1, 1).astype(np.int8)
        t0 = np.where(exact, t, t0)
        t1 = np.where(exact, t, t1)
    t = np.where(t0 == t1, t0, t0 - f0 * (t1 - t0) / (f1 - f0))
    return start + np.clip(t, 0.0, 1.0)[:, None] * step


def _normals(field, points: np.ndarray, h: float, fallback: np.ndarray, progress=None) -> np.ndarray:
    """Unit central-difference gradients; ``fallback`` where the gradient vanishes."""
    offsets = np.eye(3) * h
    stacked = np.concatenate([points + o for o in offsets] + [points - o for o in offsets])
    values = field(stacked).reshape(6, len(points))
    if progress is not None:
        progress.update(len(stacked))
    gradient = (values[:3] - values[3:]).T
    length = np.linalg.norm(gradient, axis=1, keepdims=True)
    return np.where(length > 0, gradient / np.where(length > 0, length, 1.0), fallback)


def _minimise_in_cells(ata: np.ndarray, atb: np.ndarray, mass: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Per vertex, x = mass + d minimising d^T ata d - 2 atb^T d within the box [lo, hi]: the
    truncated pseudo-inverse's solution clamped to the box, then, where it left the box, the
    coordinates it left fixed on the box and the rest solved again (an active set,
    :data:`CLAMP_ROUNDS` rounds), so that a vertex whose edge or corner lies just outside its
    cell can slide along the cell's face instead of being pushed off the surface; of these
    points, the one of least quadric error."""
    offset = _truncated_solve(ata, atb)
    clamped = np.clip(mass + offset, lo, hi)
    left = np.flatnonzero((clamped != mass + offset).any(axis=1))
    offset = clamped - mass
    if len(left):
        offset[left] = _active_set(ata[left], atb[left], mass[left], lo[left], hi[left], offset[left])
    return mass + offset


def _truncated_solve(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    eigenvalues, eigenvectors = np.linalg.eigh(matrix)
    keep = eigenvalues > TRUNCATION * eigenvalues[:, -1:]
    inverse = np.where(keep, 1.0 / np.where(keep, eigenvalues, 1.0), 0.0)
    return np.einsum("kij,kj->ki", eigenvectors, np.einsum("kji,kj->ki", eigenvectors, rhs) * inverse)


def _active_set(ata, atb, mass, lo, hi, clamped_offset):
    """For vertices whose solution left their cell: the coordinates it left fixed on the cell's
    boundary and the others solved again, repeatedly; the candidate of least quadric error."""
    scale = np.linalg.eigvalsh(ata)[:, -1]
    fixed = (mass + clamped_offset == lo) | (mass + clamped_offset == hi)
    offset = clamped_offset
    candidates = [clamped_offset]
    for _ in range(CLAMP_ROUNDS):
        held = np.where(fixed, offset, 0.0)
        rhs = np.where(fixed, 0.0, atb - np.einsum("kij,kj->ki", ata, held))
        free = ~fixed
        matrix = ata * (free[:, :, None] & free[:, None, :])
        matrix = matrix + np.einsum("ki,ij->kij", np.where(fixed, scale[:, None], 0.0), np.eye(3))
        offset = np.where(fixed, offset, _truncated_solve(matrix, rhs))
        clamped = np.clip(mass + offset, lo, hi)
        left = (clamped != mass + offset) & ~fixed
        offset = clamped - mass
        candidates.append(offset)
        if not left.any():
            break
        fixed |= left
    offsets = np.stack(candidates)
    error = np.einsum("cki,kij,ckj->ck", offsets, ata, offsets) - 2 * np.einsum("cki,ki->ck", offsets, atb)
    return offsets[np.argmin(error, axis=0), np.arange(len(mass))]


def _facing(q: np.ndarray, one, two, normals: np.ndarray) -> np.ndarray:
    """The smaller cosine between the normal and the two triangles one, two of each quad."""
    cosines = []
    for a, b, c in (one, two):
        n = np.cross(q[:, b] - q[:, a], q[:, c] - q[:, a])
        length = np.linalg.norm(n, axis=1)
        cosines.append(np.einsum("ij,ij->i", n, normals) / np.where(length > 0, length, 1.0))
    return np.minimum(*cosines)


def _vertices(keys: np.ndarray, cell_of: np.ndarray, cube_edge: np.ndarray):
    """Per crossed edge, the vertex (a cell's piece) of each of its four cells, and per vertex
    4 x its cell + its piece."""
    unique_keys, key_of = np.unique(keys, return_inverse=True)
    table = np.array([_pieces(int(k)) for k in unique_keys])
    piece = table[key_of[cell_of], cube_edge]
    if (piece < 0).any():
        raise AssertionError("a crossed edge has no piece in a cell around it")
    vertex_of_key, vertex_of = np.unique(cell_of * 4 + piece, return_inverse=True)
    return vertex_of.reshape(-1, 4), vertex_of_key


def _non_manifold_faces(vertex_of: np.ndarray, vertex_cell: np.ndarray, cell_index: np.ndarray, shape) -> np.ndarray:
    """The grid faces (numbered as in :func:`dual_contour`) across which two vertices are joined
    by an edge of more than two quads: a saddle face whose two segments belong to one piece in
    both cells beside it."""
    a = vertex_of.reshape(-1)
    b = np.roll(vertex_of, -1, axis=1).reshape(-1)
    count = int(vertex_of.max()) + 1
    unique, counts = np.unique(np.minimum(a, b) * count + np.maximum(a, b), return_counts=True)
    bad = unique[counts > 2]
    if len(bad) == 0:
        return np.zeros(0, dtype=np.int64)
    bad = np.stack([bad // count, bad % count], axis=1)
    first, second = cell_index[vertex_cell[bad[:, 0]]], cell_index[vertex_cell[bad[:, 1]]]
    normal = np.argmax(np.abs(second - first), axis=1)
    return normal * int(np.prod(shape)) + np.ravel_multi_index(tuple(np.maximum(first, second).T), tuple(shape))


def dual_contour(sampled: Sampled, evaluate, progress=None):
    """The dual-contoured :class:`sdflang.mesh_sampling.Mesh` of a sampled 3D grid; ``evaluate`` is the
    field the grid was sampled from (float64, points (N, 3) -> values (N,))."""
    grid = sampled.grid
    values = sampled.values
    inside = values < 0
    empty = Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), sampled)
    if not (inside.any() and (~inside).any()):
        return empty
    shape = np.array(grid.shape)
    field = _bounded(evaluate, grid)

    # Crossed grid edges, per axis: their lower ends.
    edges = []
    for axis in range(3):
        lower = [slice(None)] * 3
        upper = [slice(None)] * 3
        lower[axis], upper[axis] = slice(0, -1), slice(1, None)
        edges.append(np.argwhere(inside[tuple(lower)] != inside[tuple(upper)]))
    counts = [len(e) for e in edges]
    ends = np.concatenate(edges)
    axes = np.repeat(np.arange(3), counts)
    if progress is not None:
        progress.reset(total=len(ends) * (CROSSING_STEPS + 6))
    step = np.eye(3)[axes] * grid.voxel
    start = grid.points(ends.astype(np.float64))
    v0 = values[tuple(ends.T)]
    v1 = values[tuple((ends + np.eye(3, dtype=np.int64)[axes]).T)]
    points = _crossings(field, start, step, v0, v1, progress)
    # Without a gradient, the normal points from the inside end to the outside end.
    fallback = np.eye(3)[axes] * np.where(v0 < 0, 1.0, -1.0)[:, None]
    normals = _normals(field, points, GRADIENT_STEP * grid.voxel, fallback, progress)

    # The four cells around each crossed edge, counter-clockwise seen from the edge's +axis end.
    around = np.zeros((len(ends), 4, 3), dtype=np.int64)
    cube_edge = np.zeros((len(ends), 4), dtype=np.int64)
    for k, (u, v) in enumerate(((0, 0), (1, 0), (1, 1), (0, 1))):
        b, c = (axes + 1) % 3, (axes + 2) % 3
        offset = np.zeros((len(ends), 3), dtype=np.int64)
        offset[np.arange(len(ends)), b] = u
        offset[np.arange(len(ends)), c] = v
        around[:, k] = ends - offset
        cube_edge[:, k] = 4 * axes + 2 * u + v
    cells_shape = tuple(shape - 1)
    linear = np.ravel_multi_index(tuple(around.reshape(-1, 3).T), cells_shape).reshape(-1, 4)
    cells, cell_of = np.unique(linear, return_inverse=True)
    cell_of = cell_of.reshape(-1, 4)
    cell_index = np.array(np.unravel_index(cells, cells_shape)).T
    corner_offsets = np.array([[(bit >> 0) & 1, (bit >> 1) & 1, (bit >> 2) & 1] for bit in range(8)])
    corners = cell_index[:, None, :] + corner_offsets[None, :, :]
    corner_values = values[tuple(corners.reshape(-1, 3).T)].reshape(-1, 8).astype(np.float64)
    signs = (corner_values < 0).astype(np.int64) @ (1 << np.arange(8))
    decisions = _saddle_decisions(corner_values)
    # Each cell face's number in the grid: its normal axis and the index of its lowest corner.
    face_ids = np.stack([n * int(np.prod(shape)) + np.ravel_multi_index(
        tuple((cell_index + s * np.eye(3, dtype=np.int64)[n]).T), tuple(shape))
        for n in range(3) for s in (0, 1)], axis=1)
    flipped = np.zeros(0, dtype=np.int64)
    for round_ in range(MAX_FLIP_ROUNDS + 1):
        flips = np.isin(face_ids, flipped).astype(np.int64) @ (1 << (8 + np.arange(6)))
        vertex_of, vertex_of_key = _vertices(signs | (decisions ^ flips), cell_of, cube_edge)
        if round_ == MAX_FLIP_ROUNDS:
            break
        bad_faces = _non_manifold_faces(vertex_of, vertex_of_key // 4, cell_index, shape)
        if len(bad_faces) == 0:
            break
        flipped = np.union1d(flipped, bad_faces)
    count = len(vertex_of_key)

    # The quadric of each vertex, from the crossings of its piece.
    flat = vertex_of.reshape(-1)
    repeated = np.repeat(np.arange(len(ends)), 4)
    n = normals[repeated]
    p = points[repeated]
    weights = np.bincount(flat, minlength=count).astype(np.float64)
    mass = np.stack([np.bincount(flat, p[:, i], minlength=count) for i in range(3)], axis=1) / weights[:, None]
    offset_p = p - mass[flat]
    ata = np.zeros((count, 3, 3))
    atb = np.zeros((count, 3))
    d = np.einsum("ij,ij->i", n, offset_p)
    for i in range(3):
        atb[:, i] = np.bincount(flat, n[:, i] * d, minlength=count)
        for j in range(i, 3):
            ata[:, i, j] = ata[:, j, i] = np.bincount(flat, n[:, i] * n[:, j], minlength=count)
    cell_lo = grid.points(cell_index[vertex_of_key // 4].astype(np.float64))
    vertices = _minimise_in_cells(ata, atb, mass, cell_lo, cell_lo + grid.voxel)

    # One quad per crossed edge, wound outwards, split along the diagonal whose two triangles
    # face most nearly along the surface normal at the crossing (the other may fold).
    quads = np.where((v0 < 0)[:, None], vertex_of, vertex_of[:, ::-1])
    q = vertices[quads]
    first = _facing(q, [0, 1, 2], [0, 2, 3], normals) >= _facing(q, [1, 2, 3], [1, 3, 0], normals)
    faces = np.concatenate([
        np.where(first[:, None], quads[:, [0, 1, 2]], quads[:, [1, 2, 3]]),
        np.where(first[:, None], quads[:, [0, 2, 3]], quads[:, [1, 3, 0]]),
    ])
    mesh = Mesh(vertices, faces, sampled)
    if mesh.volume < 0:
        mesh = Mesh(vertices, faces[:, ::-1].copy(), sampled)
    return mesh
