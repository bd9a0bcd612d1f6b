"""The docs are real: generated files are current, and every scene in them compiles (or fails, if it says so)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

import sdflang
from sdflang import catalogue as cat
from sdflang import docs
from sdflang.expr import FUNCTIONS

ROOT = Path(__file__).parent.parent
MARKDOWN = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```(sdf|sdf-error)\n(.*?)^```$", re.M | re.S)


def blocks(kind: str) -> list[tuple[str, str]]:
    found = []
    for path in MARKDOWN:
        for number, match in enumerate(FENCE.finditer(path.read_text(encoding="utf-8"))):
            if match[1] == kind:
                found.append((f"{path.name}#{number}", match[2]))
    return found


def test_generated_files_are_current():
    outdated = docs.stale(ROOT)
    assert outdated == [], f"stale: {outdated}; run python -m sdflang.docs"


def test_docs_check_command_agrees():
    result = subprocess.run([sys.executable, "-m", "sdflang.docs", "--check", "--root", str(ROOT)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr


def test_docs_check_command_finds_a_stale_file(tmp_path):
    for path, text in docs.render_all().items():
        (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / path).write_text(text)
    (tmp_path / "editors" / "keywords.txt").write_text("sphere\n")
    result = subprocess.run([sys.executable, "-m", "sdflang.docs", "--check", "--root", str(tmp_path)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 1
    assert "editors/keywords.txt is stale" in result.stderr


def test_catalogue_md_describes_every_entry():
    text = (ROOT / "docs" / "catalogue.md").read_text()
    for entry in cat.ENTRIES:
        assert f"### `{entry.signature}` ({entry.dim}D)" in text
        assert entry.example in text
        for helper in docs.glsl_helpers(entry):
            assert helper in text
    for name in FUNCTIONS:
        assert f"| `{name}` |" in text


@pytest.mark.parametrize("entry", cat.ENTRIES, ids=lambda e: f"{e.name}-{e.dim}d-{len(e.params)}")
def test_every_catalogue_example_compiles_to_its_own_variant(entry):
    result = sdflang.compile(entry.example, target="sdf")
    assert result.scene.dim == entry.dim
    assert result.scene.root.entry is entry
    # the checker's diagnostics (the analysis warns about twist and deform by design)
    assert not result.scene.diagnostics


def test_entry_sections_show_parameter_ranges():
    text = (ROOT / "docs" / "catalogue.md").read_text()
    sphere = text[text.index("### `sphere(r)` (3D)"):]
    sphere = sphere[:sphere.index("```sdf")]
    assert "| `r` | number | required | >= 0 | radius |" in sphere
    plane = text[text.index("### `plane(normal, offset=0)` (3D)"):]
    assert "| `offset` | number | 0 | any |" in plane[:plane.index("```sdf")]


def test_a_new_column_appears_in_the_table_and_in_each_section():
    docs.COLUMNS.append(docs.Column("arity", lambda e: str(len(e.params))))
    try:
        text = docs.catalogue_markdown()
    finally:
        docs.COLUMNS.pop()
    assert "| signature | dimension | kind | GLSL helpers | doc | exactness | Lipschitz | arity |" in text
    assert text.count("- arity: ") == len(cat.ENTRIES)


def test_keyword_lists_cover_the_language():
    lines = (ROOT / "editors" / "keywords.txt").read_text().splitlines()
    words = {line for line in lines if line and not line.startswith(("#", "["))}
    expected = {*cat.names(), *FUNCTIONS, "let", "id", "pi", "tau", "time", "x", "y", "z"}
    assert expected <= words
    vim = (ROOT / "editors" / "sdflang.vim").read_text()
    vim_words = [w for line in vim.splitlines() if line.startswith("syntax keyword") for w in line.split()[3:]]
    assert sorted(vim_words) == sorted(words)  # each word once, in one group


@pytest.mark.parametrize("name, text", blocks("sdf"), ids=[n for n, _ in blocks("sdf")])
def test_scenes_in_the_docs_compile(name, text):
    for target in ("sdf", "shadertoy"):
        result = sdflang.compile(text, target=target)
        assert not [d for d in result.diagnostics if d.severity == "error"]


@pytest.mark.parametrize("name, text", blocks("sdf-error"), ids=[n for n, _ in blocks("sdf-error")])
def test_error_examples_in_the_docs_fail(name, text):
    with pytest.raises(sdflang.CompileError) as error:
        sdflang.compile(text)
    assert all(d.span.line >= 1 for d in error.value.diagnostics)


def test_docs_have_scenes_of_both_kinds():
    assert len(blocks("sdf")) >= 8
    assert len(blocks("sdf-error")) >= 5


def setup_commands() -> list[str]:
    """The commands of the README's "Set-up on a fresh machine" section, in order."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index("## Set-up on a fresh machine"):]
    section = section[:section.index("\n## ", 1)]
    return [line.strip() for line in section.splitlines() if line.startswith("    ")]


def test_readme_has_exactly_two_setup_commands():
    commands = setup_commands()
    assert len(commands) == 2
    assert commands[0].startswith("pip install . && sdflang compile examples/")
    assert (ROOT / commands[0].split()[-1]).is_file()
    assert commands[1] == "bash scripts/run-tests.sh"


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "set -euo pipefail" in ci  # a failing test fails CI
    assert setup_commands()[1] in [line.strip() for line in ci.splitlines()]
    runner = (ROOT / "scripts" / "run-tests.sh").read_text(encoding="utf-8")
    assert "-P -m pytest" in runner  # the suite runs against the installed package
