"""Every example under examples/ (the thesis figures included) compiles, and glslang accepts its GLSL."""

from pathlib import Path

import pytest

import sdflang
from sdflang import validate

ROOT = Path(__file__).parent.parent
EXAMPLES = sorted((ROOT / "examples").rglob("*.sdf"))


def _name(path: Path) -> str:
    return str(path.relative_to(ROOT / "examples"))


def test_examples_include_the_thesis_figures():
    assert any(path.parent.name == "thesis" for path in EXAMPLES)


@pytest.mark.parametrize("path", EXAMPLES, ids=_name)
def test_example_compiles_and_glslang_accepts_it(path):
    result = sdflang.compile(path.read_text(), filename=path.name)
    assert not [d for d in result.diagnostics if d.severity == "error"]
    validation = validate.validate_result(result)
    assert validation.ok, validation.log
