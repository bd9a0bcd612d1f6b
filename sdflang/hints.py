"""Suggestions for names that users of other SDF tools type, fed into "did you mean".

People arrive from Inigo Quilez's articles (``sdBox``, ``opSmoothUnion``), hg_sdf
(``fBox``, ``pR``, ``pMod3``), Curv (``cube``, ``difference``, ``shell``), Shader Park
(``rotateY``, ``blend``, ``expand``), OpenSCAD (``cube``, ``linear_extrude``) and plain
GLSL (``vec3(...)``, ``min`` of distances). :data:`FUNCTION_SYNONYMS` maps what they
type to the catalogue's name (with a note where the two differ in more than the
name); a synonym beats edit distance, which would offer ``rotYZ`` for ``rotY`` although
a rotation about y is ``rotXZ``. :data:`PARAMETER_SYNONYMS` does the same for
parameter names and :data:`NAME_SYNONYMS` for constants.

Words are matched ignoring case and underscores; a prefix of Quilez's or hg_sdf's
(``sd``, ``ud``, ``op``, ``f``, ``p`` before a capital letter) is dropped when the
rest is a word of the table or a catalogue name.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterable, Optional

from .diagnostics import closest


@dataclass(frozen=True)
class Synonym:
    """Names used elsewhere for what the language calls ``name``; ``note`` says how to write it."""

    words: tuple[str, ...]
    name: str
    note: str = ""


FUNCTION_SYNONYMS: tuple[Synonym, ...] = (
    Synonym(("cube", "cuboid", "rectangular_box"), "box", "box(half_size) takes half the edge length: box(0.2) is a cube of edge 0.4"),
    Synonym(("square", "rectangle"), "rect", "rect(half_size) takes half the edge lengths"),
    Synonym(("ball",), "sphere"),
    Synonym(("disc", "disk"), "circle"),
    Synonym(("round_box", "round_cube", "rounded_cube", "box_rounded"), "rounded_box",
            "rounded_box(half_size, r): the box of half-size half_size with edges rounded by r"),
    Synonym(("round_rect", "rounded_rectangle", "round_square", "rounded_square", "round_box2"), "rounded_rect",
            "rounded_rect(half_size, r): the rectangle of half-size half_size with corners rounded by r"),
    Synonym(("capped_cylinder", "cylinder_capped", "finite_cylinder"), "cylinder",
            "cylinder(r, half_height) is capped at y = +-half_height; cylinder(r) is infinite along y"),
    Synonym(("infinite_cylinder",), "cylinder", "cylinder(r) is infinite along y"),
    Synonym(("rounded_cylinder", "round_cylinder"), "inflate",
            "a cylinder with rounded rims of radius k is inflate(cylinder(r - k, half_height - k), k)"),
    Synonym(("capsule3", "pill"), "capsule", "capsule(a, b, r) is the segment from a to b inflated by r; vertical_capsule(half_height, r) stands on Y"),
    Synonym(("line_segment", "lineseg"), "segment"),
    Synonym(("donut", "doughnut", "ring"), "torus"),
    Synonym(("half_space", "half_plane", "ground"), "plane"),
    Synonym(("difference", "diff", "subtraction", "minus", "cut"), "subtract", "subtract(a, b, ...) removes b, ... from a"),
    Synonym(("intersection",), "intersect"),
    Synonym(("unite", "merge", "combine", "group", "add"), "union"),
    Synonym(("smooth_min", "smin", "blend", "union_round", "union_soft", "soft_union", "round_union",
             "smooth_add"), "smooth_union", "the blend radius is named: smooth_union(a, b, k: 0.1)"),
    Synonym(("smooth_max", "smax", "intersection_round", "smooth_intersection", "soft_intersection", "round_intersection"),
            "smooth_intersect", "the blend radius is named: smooth_intersect(a, b, k: 0.1)"),
    Synonym(("difference_round", "smooth_difference", "smooth_subtraction", "soft_difference", "round_difference"),
            "smooth_subtract", "the blend radius is named: smooth_subtract(a, b, k: 0.1)"),
    Synonym(("move", "translation", "translated", "displace", "shift", "offset_by"), "translate",
            "translate(s, v) moves the shape by the vector v, e.g. translate(s, (0.1, 0, 0))"),
    Synonym(("rot_x", "rotate_x", "rotation_x", "rotx"), "rotYZ",
            "a rotation about the x axis is in the YZ plane: rotYZ(s, angle) turns +Y towards +Z, "
            "the right-hand rule about +x"),
    Synonym(("rot_y", "rotate_y", "rotation_y", "roty"), "rotXZ",
            "a rotation about the y axis is in the XZ plane: rotXZ(s, angle) turns +X towards +Z, "
            "which is -angle by the right-hand rule about +y"),
    Synonym(("rot_z", "rotate_z", "rotation_z", "rotz"), "rotXY",
            "a rotation about the z axis is in the XY plane: rotXY(s, angle) turns +X towards +Y, "
            "the right-hand rule about +z"),
    Synonym(("rotate3", "rotate3d", "rot", "p_r"), "rotXZ",
            "3D rotations are named by their plane: rotYZ (about x), rotXZ (about y), rotXY (about z); "
            "rotate(s, angle) turns a 2D shape"),
    Synonym(("scaled", "uniform_scale", "resize"), "scale", "scale(s, k) scales uniformly by the number k"),
    Synonym(("rep", "repetition", "tile", "tiled", "mod1", "mod2", "mod3", "p_mod1", "p_mod2", "p_mod3", "repeat_infinite"),
            "repeat", "repeat(s, period) repeats the shape with the given period, e.g. repeat(s, 1) or repeat(s, (1, 2, 1))"),
    Synonym(("reflect", "symmetry", "sym", "sym_x", "mirror_x", "mirror_y", "mirror_z", "mirror_n"), "mirror",
            "mirror(s, normal) mirrors across the plane through the origin with that normal, e.g. mirror(s, (1, 0, 0))"),
    Synonym(("shell", "hollow"), "onion", "onion(s, thickness) keeps a shell of that thickness around the surface"),
    Synonym(("expand", "offset", "dilate", "grow", "round_edges", "rounding", "op_round"), "inflate",
            "inflate(s, r) moves the surface out by r (a negative r moves it in)"),
    Synonym(("complement", "negate", "inverse", "not"), "invert"),
    Synonym(("linear_extrude", "extrusion", "extrude_2d"), "extrude", "extrude(s, half_height) extrudes a 2D shape along z"),
    Synonym(("rotate_extrude", "revolution", "lathe", "spin", "revolve_2d"), "revolve",
            "revolve(s, offset=0) turns a 2D shape about the y axis"),
    Synonym(("warp", "displacement", "domain_warp"), "deform", "deform(s, map) reads the shape at map(x, y, z)"),
    Synonym(("lerp",), "mix"),
    Synonym(("saturate",), "clamp", "saturate(x) is clamp(x, 0, 1)"),
    Synonym(("atan2",), "atan", "atan(y, x) takes two arguments"),
    Synonym(("ln",), "log"),
    Synonym(("power",), "pow"),
    Synonym(("color", "colour", "colored", "coloured", "paint", "tint"), "",
            "a colour is a material's: declare material red = material(color: (1, 0, 0)), then tag the shape, "
            "shape @ red"),
    Synonym(("vec2", "vec3", "float2", "float3", "vector"), "",
            "vectors are written in parentheses: (x, y) or (x, y, z), e.g. (0.2, 0.3, 0.1)"),
)

NAME_SYNONYMS: tuple[Synonym, ...] = (
    Synonym(("PI", "M_PI", "PI_F"), "pi"),
    Synonym(("TAU", "TWO_PI", "M_2PI", "PI2"), "tau"),
    Synonym(("iTime", "u_time", "uTime", "iGlobalTime", "seconds"), "time"),
)

# Parameter names as other tools spell them, for each parameter name of the catalogue.
PARAMETER_SYNONYMS: dict[str, tuple[str, ...]] = {
    "r": ("radius", "rad", "radii"),
    "half_size": ("size", "half_extents", "halfsize", "extents", "extent", "dimensions", "dims", "b", "half"),
    "half_height": ("height", "h", "halfheight", "length"),
    "major": ("major_radius", "big_r", "outer", "ra"),
    "minor": ("minor_radius", "small_r", "inner", "thickness", "rb"),
    "v": ("offset", "position", "pos", "translation", "vector", "by", "t", "delta"),
    "angle": ("a", "theta", "radians", "rotation", "rad", "angle_radians"),
    "k": ("smoothness", "blend", "radius", "r", "factor", "amount", "s", "strength"),
    "thickness": ("width", "t", "shell"),
    "normal": ("n", "axis", "direction", "dir"),
    "period": ("spacing", "cell", "size", "c", "p"),
    "offset": ("distance", "d", "h"),
    "s": ("shape", "sdf", "child", "a"),
    "shapes": ("children", "objects"),
}

# The settings' option names as other tools spell them (camera, lights, materials).
OPTION_SYNONYMS: dict[str, tuple[str, ...]] = {
    "target": ("look_at", "lookat", "center", "centre", "at", "focus"),
    "eye": ("position", "pos", "origin", "from", "location", "camera_position"),
    "fov": ("field_of_view", "fovy", "angle"),
    "color": ("rgb", "albedo", "base_color", "diffuse_color"),
    "direction": ("dir",),
}

# A def parameter's type as other languages name it -> the language's type.
TYPE_SYNONYMS: dict[str, str] = {
    "float": "number", "double": "number", "int": "number", "real": "number", "scalar": "number", "num": "number",
    "float2": "vec2", "float3": "vec3", "vector2": "vec2", "vector3": "vec3", "sdf": "shape", "shape3d": "shape3",
    "shape2d": "shape2",
}

# Operators for one dimension only, and what does the same for shapes of the other:
# (operator, the dimension of the shape given) -> what to write.
OTHER_DIMENSION: dict[tuple[str, int], str] = {
    ("rotate", 3): "a 3D shape turns with rotXY, rotXZ or rotYZ, named by the plane they turn",
    ("rotXY", 2): "a 2D shape turns with rotate(s, angle)",
    ("rotXZ", 2): "a 2D shape turns with rotate(s, angle)",
    ("rotYZ", 2): "a 2D shape turns with rotate(s, angle)",
    ("twist", 2): "twist turns a 3D shape; extrude(s, half_height) makes one of a 2D shape",
    ("revolve", 3): "revolve makes a 3D shape of a 2D one, e.g. revolve(circle(0.1), 0.3)",
    ("extrude", 3): "extrude makes a 3D shape of a 2D one, e.g. extrude(rect(0.2), 0.1)",
}

# Words that other languages put where this one writes ``let`` (GLSL types, JavaScript, Kotlin, Lua).
BINDING_WORDS = ("var", "const", "val", "auto", "local", "float", "int", "double", "vec2", "vec3")

_PREFIX = re.compile(r"^(sd|ud|op|f|p)(?=[A-Z])")


def _key(word: str) -> str:
    return word.lower().replace("_", "")


_BY_FUNCTION_WORD = {_key(w): s for s in FUNCTION_SYNONYMS for w in s.words}
_BY_NAME_WORD = {_key(w): s for s in NAME_SYNONYMS for w in s.words}


def function_synonym(name: str, known: Iterable[str]) -> Optional[Synonym]:
    """The synonym entry for an unknown function ``name``, or None.

    ``known`` are the names that exist (the catalogue and the math functions): a
    tool's prefix dropped from ``name`` may leave one of them (``opTwist`` -> ``twist``).
    """
    known_by_key = {_key(k): k for k in known}
    keys = [_key(name)]
    stripped = _PREFIX.sub("", name)
    if stripped != name:
        keys.append(_key(stripped))
    for key in keys:
        if key in _BY_FUNCTION_WORD:
            return _BY_FUNCTION_WORD[key]
        if key in known_by_key and known_by_key[key] != name:
            return Synonym((name,), known_by_key[key])
    return None


def _with_note(name: str, note: str) -> str:
    if not name:
        return f"; {note}"
    return f"; did you mean '{name}'?" + (f" ({note})" if note else "")


def function_hint(name: str, known: Iterable[str]) -> str:
    """The "; did you mean ..." suffix for an unknown function: a synonym first, then edit distance."""
    known = list(known)
    synonym = function_synonym(name, known)
    if synonym is not None:
        return _with_note(synonym.name, synonym.note)
    close = closest(name, known)
    return f"; did you mean '{close}'?" if close else ""


def name_hint(name: str, candidates: Iterable[str]) -> tuple[Optional[str], str]:
    """(the name meant, the "; did you mean" suffix) for an unknown value name; (None, "") if no guess."""
    candidates = list(candidates)
    synonym = _BY_NAME_WORD.get(_key(name))
    if synonym is not None and synonym.name in candidates:
        return synonym.name, _with_note(synonym.name, synonym.note)
    close = closest(name, candidates)
    return close, (f"; did you mean '{close}'?" if close else "")


def parameter_meant(name: str, parameters: Iterable[str]) -> Optional[str]:
    """The parameter that an unknown argument name ``name`` most likely means, or None."""
    parameters = list(parameters)
    key = _key(name)
    for parameter in parameters:
        if key == _key(parameter):
            return parameter
    for parameter in parameters:
        if key in (_key(w) for w in (*PARAMETER_SYNONYMS.get(parameter, ()), *OPTION_SYNONYMS.get(parameter, ()))):
            return parameter
    return closest(name, parameters)


def documented_synonyms() -> tuple[Synonym, ...]:
    """The synonyms of functions and of constants, in the order the generated docs list them."""
    return (*FUNCTION_SYNONYMS, *NAME_SYNONYMS)


def swapped_arguments(shown: str, signature: str, first: str, second: str, shape_first: bool,
                      texts: list, first_index: int, second_index: int) -> str:
    """The one error for two positional arguments in each other's places: ``shown() takes the
    shape first`` (or ``first before second``) with the signature, and the call to write where
    ``texts`` (every argument's source text, in order) are known and it is short."""
    order = "the shape first" if shape_first else f"{first} before {second}"
    message = f"{shown}() takes {order}: {signature}"
    if None not in texts:
        texts = list(texts)
        texts[first_index], texts[second_index] = texts[second_index], texts[first_index]
        written = f"{shown}({', '.join(texts)})"
        if len(written) <= 80:
            message += f"; write {written}"
    return message
