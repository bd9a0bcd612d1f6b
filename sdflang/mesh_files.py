"""The file formats of ``sdflang mesh``: binary STL, OBJ and binary PLY for meshes, SVG for 2D
outlines. Each writer returns the file's bytes; :mod:`sdflang.output_files` writes them."""

from __future__ import annotations

import io

import numpy as np

from .mesh import Mesh, Outline
from .version import __version__

MESH_FORMATS = (".stl", ".obj", ".ply")
OUTLINE_FORMATS = (".svg",)


def stl_bytes(mesh: Mesh) -> bytes:
    """Binary STL: an 80-byte header, the triangle count, then per triangle its unit normal,
    three corners (float32) and a zero attribute word."""
    record = np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("attribute", "<u2")])
    triangles = np.zeros(len(mesh.faces), dtype=record)
    corners = mesh.vertices[mesh.faces]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    triangles["normal"] = np.divide(normals, lengths, out=np.zeros_like(normals), where=lengths > 0)
    triangles["corners"] = corners
    header = f"sdflang {__version__} mesh".encode("ascii").ljust(80, b" ")
    return header + np.uint32(len(triangles)).tobytes() + triangles.tobytes()


def obj_bytes(mesh: Mesh) -> bytes:
    """Wavefront OBJ: one ``v`` line per vertex, one ``f`` line per triangle (1-based indices)."""
    out = io.StringIO()
    out.write(f"# sdflang {__version__} mesh: {len(mesh.vertices)} vertices, {len(mesh.faces)} triangles\n")
    np.savetxt(out, mesh.vertices, fmt="v %.7g %.7g %.7g")
    np.savetxt(out, mesh.faces + 1, fmt="f %d %d %d")
    return out.getvalue().encode("ascii")


def ply_bytes(mesh: Mesh) -> bytes:
    """Binary little-endian PLY: float32 vertices, faces as a uchar count and three int32 indices."""
    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"comment sdflang {__version__} mesh\n"
        f"element vertex {len(mesh.vertices)}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {len(mesh.faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    ).encode("ascii")
    face = np.dtype([("count", "u1"), ("indices", "<i4", 3)])
    faces = np.zeros(len(mesh.faces), dtype=face)
    faces["count"] = 3
    faces["indices"] = mesh.faces
    return header + mesh.vertices.astype("<f4").tobytes() + faces.tobytes()


def svg_bytes(outline: Outline) -> bytes:
    """An SVG of the outline: one path of closed loops, filled by the even-odd rule, y up (the
    scene's convention) by flipping the drawing."""
    grid = outline.sampled.grid
    lo = grid.origin
    hi = grid.origin + (np.array(grid.shape) - 1) * grid.voxel
    width, height = hi - lo
    parts = []
    for loop in outline.loops:
        points = " L ".join(f"{x:.6g} {y:.6g}" for x, y in loop)
        parts.append(f"M {points} Z")
    svg = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<!-- sdflang {__version__} outline: {len(outline.loops)} loops -->\n'
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{lo[0]:.6g} {-hi[1]:.6g} {width:.6g} {height:.6g}" '
        f'width="{512 * width / max(width, height):.0f}" height="{512 * height / max(width, height):.0f}">\n'
        f'  <g transform="scale(1,-1)">\n'
        f'    <path fill="black" fill-rule="evenodd" d="{" ".join(parts)}"/>\n'
        "  </g>\n</svg>\n"
    )
    return svg.encode("utf-8")


WRITERS = {".stl": stl_bytes, ".obj": obj_bytes, ".ply": ply_bytes, ".svg": svg_bytes}
