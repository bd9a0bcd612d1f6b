"""Habits from other tools get a message that says what to write instead, for every entry of the
catalogue and every word of the synonyms table; the suggested text is compiled to show it is right.

The single cases, with their exact messages and carets, are in tests/errors/habit_*.sdf.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import sdflang
from sdflang import catalogue as cat
from sdflang.check import CONSTANTS
from sdflang.expr import FUNCTIONS
from sdflang.hints import BINDING_WORDS, FUNCTION_SYNONYMS, NAME_SYNONYMS, OTHER_DIMENSION, PARAMETER_SYNONYMS
from test_errors import expectations

# Components for the n-th vector argument: positive, distinct points, not collinear in 2D or 3D.
POINTS = [(0.1, 0.25, 0.2), (0.05, 0.3, 0.15), (0.2, 0.1, 0.35)]
VECTOR_DIMS = {cat.VEC2: 2, cat.VEC3: 3, cat.SIZE2: 2, cat.SIZE3: 3}


def _shape(dim: int) -> str:
    return "sphere(0.3)" if dim == 3 else "circle(0.3)"


def _value_text(param: cat.Param, vector_index: int, dim: int) -> str:
    if param.type in cat.SHAPE_TYPES:
        return _shape(cat.SHAPE_TYPES[param.type])
    if param.type in cat.MAP_TYPES:
        return "(x, y, z)" if cat.MAP_TYPES[param.type] == 3 else "(x, y)"
    if param.constraint in cat.WHOLE_CONSTRAINTS:
        least = cat.WHOLE_CONSTRAINTS[param.constraint]
        if param.type in VECTOR_DIMS:
            return "(" + ", ".join(str(least + 1 + k) for k in range(VECTOR_DIMS[param.type])) + ")"
        return str(least + 1)
    if param.type in VECTOR_DIMS:
        components = POINTS[vector_index][:VECTOR_DIMS[param.type]]
        return "(" + ", ".join(f"{c:g}" for c in components) + ")"
    return "0.1"


def _error_messages(text: str) -> list[str]:
    with pytest.raises(sdflang.CompileError) as caught:
        sdflang.compile(text, target="sdf")
    return [d.message for d in caught.value.diagnostics if d.severity == "error"]


def _with_vectors(entry: cat.Entry) -> bool:
    params = [p for p in entry.params if not p.named_only]
    return any(p.type in VECTOR_DIMS for p in params) and not any(p.type in cat.VARIADIC_TYPES for p in params)


SEPARATE_NUMBER_ENTRIES = [e for e in cat.ENTRIES if _with_vectors(e)]


@pytest.mark.parametrize("entry", SEPARATE_NUMBER_ENTRIES, ids=lambda e: f"{e.name}{e.dim}d-{len(e.params)}")
def test_vectors_given_as_separate_numbers(entry):
    """Every vector parameter of the catalogue: its components spelt as separate numbers get a
    message showing the call with them grouped, and that call compiles."""
    separate, grouped = [], []
    vectors = 0
    for param in entry.params:
        if param.named_only or (not param.required and param.type not in VECTOR_DIMS):
            continue
        text = _value_text(param, vectors, entry.dim)
        if param.type in VECTOR_DIMS:
            vectors += 1
            separate.append(text[1:-1])
        else:
            separate.append(text)
        grouped.append(text)
    wrong = f"{entry.name}({', '.join(separate)})"
    right = f"{entry.name}({', '.join(grouped)})"
    messages = _error_messages(wrong)
    assert len(messages) == 1, messages
    assert messages[0].endswith(f"separate numbers: write {right}"), messages
    assert sdflang.compile(right, target="sdf").glsl


NAMED_ENTRIES = [
    entry for entry in cat.ENTRIES if not any(p.type in cat.VARIADIC_TYPES for p in entry.params)
]


@pytest.mark.parametrize("entry", NAMED_ENTRIES, ids=lambda e: f"{e.name}{e.dim}d-{len(e.params)}")
def test_named_arguments_with_equals(entry):
    """``name=value`` for every parameter of every entry: the message's rewrite compiles."""
    vectors = 0
    arguments = []
    for param in entry.params:
        arguments.append(f"{param.name}={_value_text(param, vectors, entry.dim)}")
        vectors += param.type in VECTOR_DIMS
    messages = _error_messages(f"{entry.name}({', '.join(arguments)})")
    assert len(messages) == len(arguments), messages
    for message in messages:
        assert message.startswith("named arguments are written 'name: value', not 'name=value': write "), message
    suggestion = messages[0].split(": write ", 1)[1].split(", or ")[0]
    assert suggestion == f"{entry.name}({', '.join(a.replace('=', ': ', 1) for a in arguments)})"
    assert sdflang.compile(suggestion, target="sdf").glsl


def test_equals_suggests_the_parameter_the_entry_has():
    [message] = _error_messages("box(size=0.2)")
    assert message.endswith("write box(half_size: 0.2), or box(0.2) by position")


# What each kind of parameter takes, by the kind of value _value_text writes for it.
TAKES = {cat.SHAPE2: {"shape2"}, cat.SHAPE3: {"shape3"}, cat.NUMBER: {"number"}, cat.VEC2: {"vec2"},
         cat.VEC3: {"vec3"}, cat.SIZE2: {"number", "vec2"}, cat.SIZE3: {"number", "vec3"}}


def _kind_written(param: cat.Param) -> str:
    """The kind of value _value_text writes for a parameter of this kind."""
    if param.type in cat.SHAPE_TYPES:
        return f"shape{cat.SHAPE_TYPES[param.type]}"
    return f"vec{VECTOR_DIMS[param.type]}" if param.type in VECTOR_DIMS else "number"


def _swappable_pairs():
    """(entry, i, j) for every two positional parameters of an entry where neither
    parameter takes the value written for the other (a shape and a number, a vec3 and a number)."""
    pairs = []
    for entry in cat.ENTRIES:
        params = [p for p in entry.params if not p.named_only]
        if any(p.type not in TAKES for p in params):
            continue  # shape lists, point lists and maps: no value of one is written for another
        for i in range(len(params)):
            for j in range(i + 1, len(params)):
                if _kind_written(params[i]) not in TAKES[params[j].type] \
                        and _kind_written(params[j]) not in TAKES[params[i].type]:
                    pairs.append((entry, i, j))
    return pairs


SWAPPABLE = _swappable_pairs()


def test_arguments_of_each_other_s_types_are_found_for_many_entries():
    assert len({entry.name for entry, _, _ in SWAPPABLE}) >= 15


@pytest.mark.parametrize("entry, i, j", SWAPPABLE,
                         ids=[f"{e.name}{e.dim}d-{len(e.params)}-{i}{j}" for e, i, j in SWAPPABLE])
def test_two_arguments_in_each_other_s_places(entry, i, j):
    """Every two parameters of an entry of types that cannot stand for each other, given in each
    other's places: one error, at the first of the two, naming the order and the call to write
    (which compiles)."""
    params = [p for p in entry.params if not p.named_only]
    right, vectors = [], 0
    for param in params:
        right.append(_value_text(param, vectors, entry.dim))
        vectors += param.type in VECTOR_DIMS
    wrong = list(right)
    wrong[i], wrong[j] = right[j], right[i]
    call, meant = f"{entry.name}({', '.join(wrong)})", f"{entry.name}({', '.join(right)})"
    with pytest.raises(sdflang.CompileError) as caught:
        sdflang.compile(call, target="sdf")
    [error] = [d for d in caught.value.diagnostics if d.severity == "error"]
    order = "the shape first" if params[i].type in cat.SHAPE_TYPES else f"{params[i].name} before {params[j].name}"
    assert error.message == f"{entry.name}() takes {order}: {entry.signature}; write {meant}", error.message
    assert error.span.column == 1 + len(f"{entry.name}(") + sum(len(w) + 2 for w in wrong[:i])
    assert sdflang.compile(meant, target="sdf").glsl


KNOWN_FUNCTIONS = {*cat.CATALOGUE, *FUNCTIONS}
SYNONYM_WORDS = [(word, synonym) for synonym in FUNCTION_SYNONYMS for word in synonym.words]


def test_synonyms_name_what_exists():
    for synonym in FUNCTION_SYNONYMS:
        assert synonym.name == "" or synonym.name in KNOWN_FUNCTIONS, synonym
        assert synonym.name or synonym.note, synonym
        for word in synonym.words:
            assert word not in KNOWN_FUNCTIONS, f"{word} is a real name"
    for synonym in NAME_SYNONYMS:
        assert synonym.name in CONSTANTS, synonym
    parameters = {p.name for entry in cat.ENTRIES for p in entry.params}
    assert set(PARAMETER_SYNONYMS) <= parameters


@pytest.mark.parametrize("word, synonym", SYNONYM_WORDS, ids=[w for w, _ in SYNONYM_WORDS])
def test_a_synonym_beats_edit_distance(word, synonym):
    """Each word of the table, typed as a call, is answered with the catalogue's name for it."""
    [message] = _error_messages(f"{word}(0.1)")
    if synonym.name:
        expected = f"unknown function '{word}'; did you mean '{synonym.name}'?"
        assert message.startswith(expected), message
    else:
        assert message == f"unknown function '{word}'; {synonym.note}"


@pytest.mark.parametrize("typed, meant", [
    ("sdBox", "box"), ("fBox", "box"), ("opUnion", "union"), ("opSmoothUnion", "smooth_union"),
    ("sdRoundBox", "rounded_box"), ("opSubtraction", "subtract"), ("pMod3", "repeat"), ("pR", "rotXZ"),
    ("rotateY", "rotXZ"), ("rotateX", "rotYZ"), ("rotateZ", "rotXY"), ("Sphere", "sphere"),
])
def test_prefixes_and_spellings_of_other_tools(typed, meant):
    [message] = _error_messages(f"{typed}(0.1)")
    assert message.startswith(f"unknown function '{typed}'; did you mean '{meant}'?"), message


def test_rotation_about_y_is_rotxz_not_rotyz():
    """Edit distance alone says rotYZ; a rotation about y turns the XZ plane."""
    [message] = _error_messages("rotY(box(0.2), 1)")
    assert "did you mean 'rotXZ'?" in message and "rotYZ" not in message


@pytest.mark.parametrize("typed, meant", [("PI", "pi"), ("TAU", "tau"), ("iTime", "time"), ("u_time", "time")])
def test_constants_from_other_tools(typed, meant):
    [message] = _error_messages(f"sphere({typed})")
    assert message == f"unknown name '{typed}'; did you mean '{meant}'?"


@pytest.mark.parametrize("call, meant", [
    ("sphere(radius: 0.2)", "r"), ("box(size: 0.2)", "half_size"), ("rotXZ(box(0.2), theta: 1)", "angle"),
    ("translate(box(0.2), offset: (1, 0, 0))", "v"), ("smooth_union(box(0.2), sphere(0.2), radius: 0.1)", "k"),
])
def test_parameter_names_from_other_tools(call, meant):
    [message] = _error_messages(call)
    assert f"; did you mean '{meant}'?" in message, message


@pytest.mark.parametrize("function, combinator", [("min", "union"), ("max", "intersect")])
def test_min_and_max_of_shapes(function, combinator):
    [message] = _error_messages(f"{function}(sphere(0.1), box(0.1))")
    assert message.endswith(f"combine shapes with {combinator}(a, b)")


@pytest.mark.parametrize("word", BINDING_WORDS)
def test_bindings_written_as_elsewhere(word):
    """``var a = ...`` and the like: one error at the word, and the binding still counts (no
    "unknown name" where it is used)."""
    with pytest.raises(sdflang.CompileError) as caught:
        sdflang.compile(f"{word} a = 0.2\nsphere(a)", target="sdf")
    [error] = caught.value.diagnostics
    assert (error.span.line, error.span.column) == (1, 1)
    assert error.message == f"bindings are written 'let a = ...', not '{word} a = ...'; write let instead of '{word}'"


@pytest.mark.parametrize("name, dim", sorted(OTHER_DIMENSION))
def test_operators_given_a_shape_of_the_other_dimension(name, dim):
    entry = cat.variants(name)[0]
    arguments = ["circle(0.2)" if dim == 2 else "box(0.2)"]
    arguments += [_value_text(p, 0, entry.dim) for p in entry.params[1:] if p.required]
    [message] = _error_messages(f"{name}({', '.join(arguments)})")
    assert message.endswith(f"is {dim}D; {OTHER_DIMENSION[(name, dim)]}"), message


# --- recovery after an unclosed parenthesis ------------------------------------------------------

ERRORS = Path(__file__).parent / "errors"
UNCLOSED = "let unclosed_ = union(sphere(0.1), box(0.2)\n"


def _checker_error_files() -> list[Path]:
    """The error files that parse (their errors are all the checker's), but for those whose
    errors are placed by the statements above them ("no scene": after the last statement)
    or that must start with a byte order mark."""
    found = []
    for path in sorted(ERRORS.glob("*.sdf")):
        data = path.read_bytes()
        try:
            sdflang.parse(data.decode("utf-8"))
        except (UnicodeDecodeError, sdflang.CompileError):
            continue
        if data.startswith(b"\xef\xbb\xbf") or any("has no scene" in e.message for e in expectations(data)):
            continue
        found.append(path)
    return found


def _one_line_lower(message: str) -> str:
    """A message's references to places of the file ("at 2:16", "at line 1"), one line lower."""
    message = re.sub(r"\b(\d+):(\d+)\b", lambda m: f"{int(m[1]) + 1}:{m[2]}", message)
    return re.sub(r"\bline (\d+)\b", lambda m: f"line {int(m[1]) + 1}", message)


@pytest.mark.parametrize("path", _checker_error_files(), ids=lambda p: p.stem)
def test_an_unclosed_parenthesis_hides_no_later_error(path):
    """Each error file that parses, below a statement with an unclosed '(': the file's own errors
    are all still reported, one line lower, besides the unclosed '(' and nothing else."""
    text = path.read_bytes().decode("utf-8")
    expected = sorted(
        (e.line + 1, e.column, _one_line_lower(e.message)) for e in expectations(text.encode()) if e.severity == "error"
    )
    with pytest.raises(sdflang.CompileError) as caught:
        sdflang.compile(UNCLOSED + text, target="sdf", filename=str(path))  # imports beside the file
    reported = [(d.span.line, d.span.column, d.message) for d in caught.value.diagnostics if d.severity == "error"]
    unclosed = [r for r in reported if "the '(' at 1:22 is not closed" in r[2]]
    assert len(unclosed) == 1, reported
    assert sorted(r for r in reported if r not in unclosed) == expected
