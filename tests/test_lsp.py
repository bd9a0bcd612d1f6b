"""``sdflang lsp`` as an editor runs it: a real process, JSON-RPC over its standard input and
output (tests/lsp_client.py), compared with what ``sdflang check --json`` says of the same text."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from lsp_client import LspClient

ROOT = Path(__file__).resolve().parent.parent

TWO_ERRORS = "let r = 0.2\nunion(sphre(r), box(raduis))\n"
TWISTED = "let r = 0.2\ntwist(box(r), 10)\n"


def check_json(text: str, tmp_path: Path) -> dict:
    path = tmp_path / "scene.sdf"
    path.write_text(text)
    result = subprocess.run([sys.executable, "-P", "-m", "sdflang", "check", "--json", str(path)],
                            capture_output=True, text=True, timeout=120)
    return json.loads(result.stdout)


def as_check_json(diagnostic: dict) -> dict:
    """An LSP diagnostic in check --json's terms (ASCII text: UTF-16 units are characters)."""
    start, end = diagnostic["range"]["start"], diagnostic["range"]["end"]
    severity = {1: "error", 2: "warning", 3: "note"}[diagnostic["severity"]]
    return {"severity": severity, "line": start["line"] + 1, "column": start["character"] + 1,
            "end_line": end["line"] + 1, "end_column": end["character"] + 1, "message": diagnostic["message"]}


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    """One server for the module's tests (each opens files of its own)."""
    lsp = LspClient()
    capabilities = lsp.initialize(tmp_path_factory.mktemp("workspace"))["capabilities"]
    for provider in ("hoverProvider", "completionProvider", "signatureHelpProvider", "definitionProvider",
                     "referencesProvider", "documentSymbolProvider", "documentFormattingProvider"):
        assert capabilities.get(provider), provider
    yield lsp
    assert lsp.close() == 0


def at(uri: str, line: int, character: int) -> dict:
    return {"textDocument": {"uri": uri}, "position": {"line": line, "character": character}}


def test_diagnostics_on_open_and_change_are_check_json_s(client, tmp_path):
    uri = client.open(tmp_path / "scene.sdf", TWO_ERRORS)
    published = client.diagnostics_for(uri, 1)
    expected = check_json(TWO_ERRORS, tmp_path)["diagnostics"]
    assert len(expected) == 2
    assert [as_check_json(d) for d in published] == expected
    client.change(uri, TWISTED, 2)
    published = client.diagnostics_for(uri, 2)
    expected = check_json(TWISTED, tmp_path)["diagnostics"]
    assert [d["severity"] for d in expected] == ["warning"]
    assert [as_check_json(d) for d in published] == expected
    client.change(uri, "sphere(0.2)\n", 3)
    assert client.diagnostics_for(uri, 3) == []


def test_hover_on_twist_shows_check_json_s_lipschitz_bound(client, tmp_path):
    uri = client.open(tmp_path / "scene.sdf", TWISTED)
    client.diagnostics_for(uri, 1)
    report = check_json(TWISTED, tmp_path)
    twist = next(n for n in report["nodes"] if n["op"] == "twist")
    hover = client.request("textDocument/hover", at(uri, 1, 2))
    text = hover["contents"]["value"]
    assert "twist(s, k)" in text
    assert "The shape twisted about Y" in text
    assert f"L = {twist['lipschitz']}" in text
    assert f"inside {twist['exactness']['inside']}, outside {twist['exactness']['outside']}" in text
    low, high = twist["bbox"]
    assert f"box: ({', '.join(f'{v:g}' for v in low)}) to ({', '.join(f'{v:g}' for v in high)})" in text
    assert hover["range"] == {"start": {"line": 1, "character": 0}, "end": {"line": 1, "character": 5}}
    box = client.request("textDocument/hover", at(uri, 1, 7))["contents"]["value"]
    assert "box(half_size)" in box and "L = 1\n" in box and "inside exact, outside exact" in box


def test_hover_on_names_arguments_and_settings(client, tmp_path):
    text = "let r = 0.2\nmarcher(steps: 64)\nsmooth_union(sphere(r), box(0.1), k: pi / 20)\n"
    uri = client.open(tmp_path / "scene.sdf", text)
    client.diagnostics_for(uri)
    assert "let r = 0.2" in client.request("textDocument/hover", at(uri, 2, 20))["contents"]["value"]
    assert "π" in client.request("textDocument/hover", at(uri, 2, 38))["contents"]["value"]
    assert "fillet" in client.request("textDocument/hover", at(uri, 2, 3))["contents"]["value"]
    assert "blend radius" in client.request("textDocument/hover", at(uri, 2, 34))["contents"]["value"]
    assert "step limit" in client.request("textDocument/hover", at(uri, 1, 9))["contents"]["value"]
    assert client.request("textDocument/hover", at(uri, 1, 16)) is None  # on a number


def test_completion_after_sph_offers_sphere_with_its_parameters(client, tmp_path):
    text = "let r = 0.2\nunion(sph"
    uri = client.open(tmp_path / "scene.sdf", text)
    client.diagnostics_for(uri)
    items = client.request("textDocument/completion", at(uri, 1, 9))["items"]
    sphere = next(i for i in items if i["label"] == "sphere")
    assert sphere["insertText"] == "sphere(${1:r})" and sphere["insertTextFormat"] == 2
    assert "sphere(r)" in sphere["detail"]
    assert all(i["label"].startswith("sph") for i in items)


def test_completion_of_names_in_scope_options_and_statements(client, tmp_path):
    text = "let radius = 0.2\nparam k = 4 in [0, 8]\nlight point(position: (1, 2, 3), shadow: \ntwist(sphere(ra), \n"
    uri = client.open(tmp_path / "scene.sdf", text)
    client.diagnostics_for(uri)
    labels = lambda line, character: {i["label"] for i in  # noqa: E731
                                      client.request("textDocument/completion", at(uri, line, character))["items"]}
    assert labels(3, 15) == {"radius"}
    after_comma = labels(3, 18)
    assert {"k", "radius", "sphere", "sin", "pi"} <= after_comma and "let" not in after_comma
    assert labels(2, 41) == {"none", "hard", "soft"}
    options = labels(2, 33)
    assert {"intensity", "shadow", "color"} <= options and "position" not in options
    statements = client.open(tmp_path / "other.sdf", "let a = 1\n\n")
    client.diagnostics_for(statements)
    items = client.request("textDocument/completion", at(statements, 1, 0))["items"]
    assert {"let", "param", "def", "import", "material", "light point", "camera", "marcher", "look", "a",
            "sphere"} <= {i["label"] for i in items}
    snippets = {i["label"]: i["insertText"] for i in items}
    assert snippets["look"] == "look($0)" and snippets["def"] == "def ${1:name}(${2:r}) = $0"
    assert snippets["import"] == 'import "${1:shapes.sdf}" as ${2:s}'
    light = next(i for i in items if i["label"] == "light point")
    assert light["insertText"] == "light point(position: (${1:0}, ${2:1}, ${3:0}))"


def test_signature_help_inside_calls(client, tmp_path):
    text = "twist(box(0.1), 3)\n"
    uri = client.open(tmp_path / "scene.sdf", text)
    client.diagnostics_for(uri)
    help_ = client.request("textDocument/signatureHelp", at(uri, 0, 16))
    assert help_["signatures"][help_["activeSignature"]]["label"] == "twist(s, k)"
    assert help_["activeParameter"] == 1
    inner = client.request("textDocument/signatureHelp", at(uri, 0, 10))
    assert inner["signatures"][0]["label"] == "box(half_size)"


def test_definition_references_and_symbols(client, tmp_path):
    text = ("// two spheres\nlet r = 0.2\nmaterial gold = material(color: (1, 0.8, 0.2))\n\n"
            "union(sphere(r) @ gold, translate(sphere(r), (r, 0, 0)))\n")
    uri = client.open(tmp_path / "scene.sdf", text)
    client.diagnostics_for(uri)
    definition = client.request("textDocument/definition", at(uri, 4, 13))
    assert definition == {"uri": uri, "range": {"start": {"line": 1, "character": 4}, "end": {"line": 1, "character": 5}}}
    gold = client.request("textDocument/definition", at(uri, 4, 19))
    assert gold["range"]["start"] == {"line": 2, "character": 9}
    found = client.request("textDocument/references", {**at(uri, 1, 4), "context": {"includeDeclaration": True}})
    assert sorted((r["range"]["start"]["line"], r["range"]["start"]["character"]) for r in found) == \
        [(1, 4), (4, 13), (4, 41), (4, 46)]
    symbols = client.request("textDocument/documentSymbol", {"textDocument": {"uri": uri}})
    assert [(s["name"], s["kind"]) for s in symbols] == [("r", 13), ("gold", 19), ("union", 2)]
    with_defs = client.open(tmp_path / "defs.sdf", 'import "parts.sdf" as s\ndef ring(r, t = 0.02) = torus(r, t)\nring(0.3)\n')
    client.diagnostics_for(with_defs)
    symbols = client.request("textDocument/documentSymbol", {"textDocument": {"uri": with_defs}})
    assert [(s["name"], s["kind"], s["detail"]) for s in symbols] == [
        ("s", 3, 'import "parts.sdf"'), ("ring", 12, "def ring(r, t = 0.02)"), ("ring", 2, "the scene")]


def test_formatting_is_fmt_s(client, tmp_path):
    text = "let r=0.2 // radius\nunion( sphere(r),box(r) )\n"
    uri = client.open(tmp_path / "scene.sdf", text)
    client.diagnostics_for(uri)
    edits = client.request("textDocument/formatting", {"textDocument": {"uri": uri},
                                                       "options": {"tabSize": 4, "insertSpaces": True}})
    fmt = subprocess.run([sys.executable, "-P", "-m", "sdflang", "fmt", "-"], input=text, capture_output=True,
                         text=True, timeout=120)
    assert [e["newText"] for e in edits] == [fmt.stdout] == ["let r = 0.2 // radius\nunion(sphere(r), box(r))\n"]
    client.change(uri, "union(", 2)
    client.diagnostics_for(uri, 2)
    assert client.request("textDocument/formatting", {"textDocument": {"uri": uri},
                                                      "options": {"tabSize": 4, "insertSpaces": True}}) is None


def test_positions_count_utf16_units(client, tmp_path):
    text = "/* é, 😀 */ sphere(raduis)\n"
    uri = client.open(tmp_path / "scene.sdf", text)
    (diagnostic,) = client.diagnostics_for(uri)
    # 'raduis' starts at character 18 (code points); the emoji is two UTF-16 units.
    assert diagnostic["range"]["start"] == {"line": 0, "character": 19}
    hover = client.request("textDocument/hover", at(uri, 0, 14))
    assert "sphere(r)" in hover["contents"]["value"]


def test_without_pygls_lsp_says_what_to_install(tmp_path):
    """A Python whose pygls cannot be imported: exit 2 and the package to install, no traceback."""
    blocker = tmp_path / "pygls"
    blocker.mkdir()
    (blocker / "__init__.py").write_text("raise ModuleNotFoundError('No module named pygls', name='pygls')\n")
    env = {"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"}
    result = subprocess.run([sys.executable, "-m", "sdflang", "lsp"], capture_output=True, text=True, timeout=120,
                            env=env, cwd=tmp_path, stdin=subprocess.DEVNULL)
    assert result.returncode == 2
    assert "pip install pygls" in result.stderr and "Traceback" not in result.stderr


PARTS = """// parts for the scenes below
let radius = 0.2
def ball(r = radius) = sphere(r)
def pair(d) = union(ball(), translate(ball(), (d, 0, 0)))
"""
USES_PARTS = "import \"parts.sdf\" as s\nunion(s.ball(0.1), s.pair(0.5), translate(sphere(s.radius), (0, 1, 0)))\n"


def _position(text: str, needle: str, occurrence: int = 0, offset: int = 1) -> tuple[int, int]:
    """(line, character) from 0 of ``offset`` characters into the ``occurrence``-th ``needle``."""
    index = -1
    for _ in range(occurrence + 1):
        index = text.index(needle, index + 1)
    line = text.count("\n", 0, index)
    return line, index - (text.rfind("\n", 0, index) + 1) + offset


def _starts(locations: list[dict]) -> list[tuple[str, int, int]]:
    return sorted((Path(l["uri"]).name, l["range"]["start"]["line"], l["range"]["start"]["character"])
                  for l in locations)


def test_definition_references_hover_and_completion_across_an_import_as(client, tmp_path):
    parts = tmp_path / "parts.sdf"
    parts.write_text(PARTS)
    uri = client.open(tmp_path / "scene.sdf", USES_PARTS)
    assert client.diagnostics_for(uri) == []
    parts_uri = parts.resolve().as_uri()

    definition = client.request("textDocument/definition", at(uri, *_position(USES_PARTS, "s.ball", offset=3)))
    assert definition == {"uri": parts_uri, "range": {"start": {"line": 2, "character": 4},
                                                      "end": {"line": 2, "character": 8}}}
    radius = client.request("textDocument/definition", at(uri, *_position(USES_PARTS, "s.radius", offset=4)))
    assert radius["uri"] == parts_uri and radius["range"]["start"] == {"line": 1, "character": 4}

    found = client.request("textDocument/references", {**at(uri, *_position(USES_PARTS, "s.ball", offset=3)),
                                                       "context": {"includeDeclaration": True}})
    assert _starts(found) == [("parts.sdf", 2, 4), ("parts.sdf", 3, 20), ("parts.sdf", 3, 38),
                              ("scene.sdf", 1, 8)]
    lets = client.request("textDocument/references", {**at(uri, *_position(USES_PARTS, "s.radius", offset=4)),
                                                      "context": {"includeDeclaration": False}})
    assert _starts(lets) == [("parts.sdf", 2, 13), ("scene.sdf", *_position(USES_PARTS, "radius", offset=0))]

    hover = client.request("textDocument/hover", at(uri, *_position(USES_PARTS, "s.ball", offset=3)))["contents"]["value"]
    assert "def ball(r = radius) = sphere(r)" in hover and "defined in parts.sdf at line 3" in hover
    report = check_json(USES_PARTS, tmp_path)
    line, character = _position(USES_PARTS, "s.ball", offset=0)
    (ball,) = [n for n in report["nodes"] if (n["line"], n["column"], n["op"]) == (line + 1, character + 1, "sphere")]
    assert f"L = {ball['lipschitz']:g}\n" in hover
    assert f"inside {ball['exactness']['inside']}, outside {ball['exactness']['outside']}" in hover

    typing = "import \"parts.sdf\" as s\nunion(s."
    typed = client.open(tmp_path / "typing.sdf", typing)
    client.diagnostics_for(typed)
    items = client.request("textDocument/completion", at(typed, 1, 8))["items"]
    assert {i["label"] for i in items} == {"radius", "ball", "pair"}
    ball_item = next(i for i in items if i["label"] == "ball")
    assert ball_item["detail"] == "def ball(r = radius)" and ball_item["insertText"] == "ball()"
    assert next(i for i in items if i["label"] == "pair")["insertText"] == "pair(${1:d})"


def test_definition_and_references_across_a_plain_import(client, tmp_path):
    (tmp_path / "parts.sdf").write_text(PARTS)
    text = "import \"parts.sdf\"\nunion(pair(0.5), sphere(radius))\n"
    uri = client.open(tmp_path / "plain.sdf", text)
    assert client.diagnostics_for(uri) == []
    definition = client.request("textDocument/definition", at(uri, *_position(text, "pair(")))
    assert Path(definition["uri"]).name == "parts.sdf" and definition["range"]["start"] == {"line": 3, "character": 4}
    found = client.request("textDocument/references", {**at(uri, *_position(text, "radius")),
                                                       "context": {"includeDeclaration": True}})
    assert _starts(found) == [("parts.sdf", 1, 4), ("parts.sdf", 2, 13), ("plain.sdf", 1, 24)]


def test_a_def_s_parameters_inside_its_body(client, tmp_path):
    text = "let r = 1\ndef ring(r, t = 0.02) = torus(r, t)\nunion(ring(0.3), sphere(r))\n"
    uri = client.open(tmp_path / "scene.sdf", text)
    assert client.diagnostics_for(uri) == []
    in_body = _position(text, "torus(r", offset=6)
    definition = client.request("textDocument/definition", at(uri, *in_body))
    assert definition["uri"] == uri and definition["range"]["start"] == {"line": 1, "character": 9}
    found = client.request("textDocument/references", {**at(uri, *in_body), "context": {"includeDeclaration": True}})
    assert _starts(found) == [("scene.sdf", 1, 9), ("scene.sdf", 1, 30)]
    outer = client.request("textDocument/references", {**at(uri, 0, 4), "context": {"includeDeclaration": True}})
    assert _starts(outer) == [("scene.sdf", 0, 4), ("scene.sdf", 2, 24)], "the body's r is the parameter"
    hover = client.request("textDocument/hover", at(uri, *in_body))["contents"]["value"]
    assert "parameter of `def ring(r, t = 0.02)`" in hover

    typing = "def ring(radius, thickness = 0.02) = torus(ra"
    typed = client.open(tmp_path / "typing.sdf", typing)
    client.diagnostics_for(typed)
    labels = {i["label"] for i in client.request("textDocument/completion", at(typed, 0, len(typing)))["items"]}
    assert "radius" in labels
    done = "def ring(radius, thickness = 0.02) = torus(radius, thickness)\n\n"
    closed = client.open(tmp_path / "done.sdf", done)
    client.diagnostics_for(closed)
    inside = {i["label"] for i in client.request("textDocument/completion",
                                                 at(closed, *_position(done, "thickness)", offset=0)))["items"]}
    after = {i["label"] for i in client.request("textDocument/completion", at(closed, 1, 0))["items"]}
    assert {"radius", "thickness"} <= inside and not {"radius", "thickness"} & after


def test_signature_help_inside_calls_of_defs_and_imported_defs(client, tmp_path):
    (tmp_path / "parts.sdf").write_text(PARTS)
    text = "import \"parts.sdf\" as s\ndef ring(r, t = 0.02) = torus(r, t)\nunion(ring(0.3, t: 0.1), s.pair(0.5))\n"
    uri = client.open(tmp_path / "scene.sdf", text)
    assert client.diagnostics_for(uri) == []
    ring = client.request("textDocument/signatureHelp", at(uri, *_position(text, "t: 0.1", offset=3)))
    assert ring["signatures"][0]["label"] == "ring(r, t = 0.02)" and ring["activeParameter"] == 1
    assert ring["signatures"][0]["documentation"] == "defined in this file"
    pair = client.request("textDocument/signatureHelp", at(uri, *_position(text, "0.5)", offset=1)))
    assert pair["signatures"][0]["label"] == "pair(d)" and pair["activeParameter"] == 0
    assert pair["signatures"][0]["documentation"] == "defined in parts.sdf"
    inner = client.request("textDocument/signatureHelp", at(uri, *_position(text, "torus(r", offset=7)))
    assert inner["signatures"][0]["label"] == "torus(major, minor)"
