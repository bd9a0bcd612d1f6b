"""The VS Code extension's TextMate grammar and configuration (editors/vscode/).

The grammar is tokenised two ways: by vscode-textmate on Oniguruma through node, as VS Code
does (editors/vscode/scripts/tokenize.js; the test is skipped where node or the two npm
modules are missing: ``npm install`` in editors/vscode, or NODE_PATH), and by the small
tokeniser of sdflang.editor_grammar, which runs everywhere. Each must leave no character of
any example (or of tests/golden's inputs, the same files) outside a scope, and scope every
catalogue name as a function; the two must agree token for token where both run.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from sdflang import catalogue as cat
from sdflang.docs import keyword_groups
from sdflang.editor_grammar import SCOPE, tokenize

ROOT = Path(__file__).resolve().parent.parent
VSCODE = ROOT / "editors" / "vscode"
GRAMMAR_PATH = VSCODE / "syntaxes" / "sdflang.tmLanguage.json"
GRAMMAR = json.loads(GRAMMAR_PATH.read_text(encoding="utf-8"))
EXAMPLES = sorted((ROOT / "examples").rglob("*.sdf")) + sorted((ROOT / "sdflang" / "std").glob("*.sdf"))  # and the std library
FUNCTION = "support.function.sdflang"


def unscoped(text: str, lines_tokens) -> list[tuple[int, int, str]]:
    """(line, column, character) of each non-blank character that has no scope but the root."""
    found = []
    for number, (line, tokens) in enumerate(zip(text.split("\n"), lines_tokens), 1):
        covered = [False] * len(line)
        for start, end, scopes in tokens:
            if len(scopes) > 1:
                for index in range(start, min(end, len(line))):
                    covered[index] = True
        found += [(number, i + 1, c) for i, c in enumerate(line.rstrip("\r")) if not c.isspace() and not covered[i]]
    return found


def names_text() -> str:
    return "\n".join(f"{name}(" for name in cat.names()) + "\n"


def scopes_of_names(lines_tokens) -> dict[str, tuple[str, ...]]:
    out = {}
    for name, tokens in zip(cat.names(), lines_tokens):
        first = next(t for t in tokens if t[0] == 0)
        assert first[1] == len(name), (name, first)
        out[name] = tuple(first[2])
    return out


# --- the Python tokeniser ----------------------------------------------------------------------------


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_example_is_scoped_everywhere(path):
    text = path.read_text(encoding="utf-8")
    assert unscoped(text, tokenize(GRAMMAR, text)) == []


def test_every_catalogue_name_is_scoped_as_a_function():
    scopes = scopes_of_names(tokenize(GRAMMAR, names_text()))
    assert all(FUNCTION in s for s in scopes.values()), [n for n, s in scopes.items() if FUNCTION not in s]


def test_the_main_kinds_of_token_get_their_scopes():
    text = ("let r = 0.5e-1 // radius\nparam k = 1 in [0, 2] step 0.1\n"
            "material gold = material(color: (1, 0.8, 0.2), projection: triplanar)\n"
            "/* a\nblock */ union(sphere(r) @ gold, box(sin(pi * time)) @ id 2, deform(circle(1), (x, y)))\n")
    tokens = tokenize(GRAMMAR, text)
    by_text = {}
    for line, line_tokens in zip(text.split("\n"), tokens):
        for start, end, scopes in line_tokens:
            by_text.setdefault(line[start:end], set()).update(scopes)
    expected = {"let": "keyword.other.sdflang", "param": "keyword.other.sdflang", "in": "keyword.other.sdflang",
                "step": "keyword.other.sdflang", "0.5e-1": "constant.numeric.sdflang",
                "// radius": "comment.line.double-slash.sdflang", "block */": "comment.block.sdflang",
                "color": "variable.parameter.sdflang", "triplanar": "constant.other.symbol.sdflang",
                "union": FUNCTION, "sin": "support.function.math.sdflang", "pi": "constant.language.sdflang",
                "r": "variable.other.sdflang", "@": "keyword.operator.tag.sdflang", "x": "variable.language.coordinate.sdflang"}
    for word, scope in expected.items():
        assert scope in by_text.get(word, set()), (word, by_text.get(word))
    assert "support.class.settings.sdflang" in by_text["material"]
    imported = tokenize(GRAMMAR, 'import "std/math.sdf" as m\n')[0]
    assert ("string.quoted.double.sdflang" in imported[2][2] and imported[2][:2] == (7, 21)), imported


def test_the_grammar_is_the_generated_one():
    from sdflang import docs

    assert docs.render_all()["editors/vscode/syntaxes/sdflang.tmLanguage.json"] == GRAMMAR_PATH.read_text()
    assert all(re.compile(p["match"]) for p in GRAMMAR["patterns"] if "match" in p)


# --- vscode-textmate through node --------------------------------------------------------------------


def node_tokens(paths: list[Path]) -> dict:
    node = shutil.which("node")
    modules = [VSCODE / "node_modules", *[Path(p) for p in os.environ.get("NODE_PATH", "").split(os.pathsep) if p]]
    if node is None or not any((m / "vscode-textmate").is_dir() and (m / "vscode-oniguruma").is_dir() for m in modules):
        pytest.skip("needs node with vscode-textmate and vscode-oniguruma (npm install in editors/vscode)")
    env = {**os.environ, "NODE_PATH": os.pathsep.join(str(m) for m in modules)}
    result = subprocess.run([node, str(VSCODE / "scripts" / "tokenize.js"), str(GRAMMAR_PATH), *map(str, paths)],
                            capture_output=True, text=True, timeout=300, env=env)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def test_vscode_textmate_scopes_every_example_and_agrees_with_the_python_tokeniser():
    tokens = node_tokens(EXAMPLES)
    for path in EXAMPLES:
        text = path.read_text(encoding="utf-8")
        theirs = tokens[str(path)]
        assert unscoped(text, theirs) == [], path
        ours = tokenize(GRAMMAR, text)
        for number, (line, mine, node_line) in enumerate(zip(text.split("\n"), ours, theirs), 1):
            significant = [(s, e, tuple(sc)) for s, e, sc in node_line if line[s:e].strip() or len(sc) > 1]
            merged = [t for t in mine]
            assert _cover(significant, line) == _cover(merged, line), f"{path}:{number}"


def _cover(tokens, line: str) -> list[tuple[str, tuple[str, ...]]]:
    """Each non-blank character of the line with its scopes."""
    scopes = [()] * len(line)
    for start, end, names in tokens:
        for index in range(start, min(end, len(line))):
            scopes[index] = tuple(names)
    return [(c, scopes[i]) for i, c in enumerate(line) if not c.isspace()]


def test_vscode_textmate_scopes_every_catalogue_name_as_a_function(tmp_path):
    names = tmp_path / "names.sdf"
    names.write_text(names_text())
    scopes = scopes_of_names(node_tokens([names])[str(names)])
    assert all(FUNCTION in s for s in scopes.values()), [n for n, s in scopes.items() if FUNCTION not in s]


# --- the extension's manifest and configuration -----------------------------------------------------


def test_the_manifest_names_the_language_grammar_and_client():
    manifest = json.loads((VSCODE / "package.json").read_text())
    (language,) = manifest["contributes"]["languages"]
    assert language["id"] == "sdflang" and language["extensions"] == [".sdf"]
    assert (VSCODE / language["configuration"]).is_file()
    (grammar,) = manifest["contributes"]["grammars"]
    assert grammar["language"] == "sdflang" and grammar["scopeName"] == SCOPE == GRAMMAR["scopeName"]
    assert (VSCODE / grammar["path"]).resolve() == GRAMMAR_PATH
    assert (VSCODE / manifest["main"]).is_file()
    assert manifest["contributes"]["configuration"]["properties"]["sdflang.server.command"]["default"] == ["sdflang", "lsp"]
    assert "vscode-languageclient" in manifest["dependencies"]
    client = (VSCODE / manifest["main"]).read_text()
    assert 'require("vscode-languageclient/node")' in client and '"sdflang"' in client


def test_the_language_configuration_pairs_brackets_and_knows_the_comments():
    configuration = json.loads((VSCODE / "language-configuration.json").read_text())
    assert configuration["comments"] == {"lineComment": "//", "blockComment": ["/*", "*/"]}
    assert ["(", ")"] in configuration["brackets"] and ["[", "]"] in configuration["brackets"]
    assert {"open": "(", "close": ")"} in configuration["autoClosingPairs"]
    assert {"open": '"', "close": '"', "notIn": ["string", "comment"]} in configuration["autoClosingPairs"]  # import "x"
    word = re.compile(configuration["wordPattern"])
    assert [m[0] for m in word.finditer("smooth_union(k: 0.5e-1)")] == ["smooth_union", "k", "0.5e-1"]
    assert set(keyword_groups()["keywords"]) <= {m[0] for m in word.finditer(" ".join(keyword_groups()["keywords"]))}


def test_the_vsix_script_says_what_it_needs_without_npm(tmp_path):
    """Where npm is missing the build script exits 2 naming it, before installing anything."""
    (tmp_path / "dirname").symlink_to(shutil.which("dirname"))
    result = subprocess.run([shutil.which("bash"), str(VSCODE / "scripts" / "build-vsix.sh")], capture_output=True,
                            text=True, timeout=60, env={"PATH": str(tmp_path)})
    assert result.returncode == 2 and "npm is not installed" in result.stderr, result.stderr


def test_the_client_is_valid_javascript():
    node = shutil.which("node")
    if node is None:
        pytest.skip("needs node")
    result = subprocess.run([node, "--check", str(VSCODE / "extension.js")], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
