"""Large inputs (issue 19, finding 5): behaviour at sizes where quadratic code used to run for
minutes. Timings are measured by `sdflang bench --check-time` (docs/accuracy.md), not here."""

from __future__ import annotations

import pytest

import sdflang
from sdflang.check import MAX_EXPANDED_SIZE
from sdflang.source import SourceFile


def test_each_of_many_diagnostics_formats_its_own_line():
    count = 20_000
    text = "".join(f"let a{i} = {i}  // line {i + 1}\n" for i in range(count)) + "sphere(0.2)\n"
    source = SourceFile(text, "many.sdf")
    diagnostics = sdflang.compile(text, target="sdf", filename="many.sdf").diagnostics
    assert len(diagnostics) == count
    for index, diagnostic in enumerate(sorted(diagnostics, key=lambda d: d.span.line)):
        head, shown, caret = diagnostic.format(source).split("\n")
        name = f"a{index}"
        assert head == f"many.sdf:{index + 1}:5: warning: '{name}' is bound but never used"
        assert shown == f"    let {name} = {index}  // line {index + 1}"
        assert caret == "    " + " " * 4 + "^" + "~" * (len(name) - 1)


def test_a_file_just_over_the_size_limit_is_rejected_at_its_expression():
    # Each sphere is two nodes (the shape and its radius), the union one more.
    spheres = MAX_EXPANDED_SIZE // 2
    text = "union(\n" + ",\n".join("sphere(0.01)" for _ in range(spheres)) + "\n)\n"
    with pytest.raises(sdflang.CompileError) as raised:
        sdflang.compile(text, target="sdf")
    (diagnostic,) = raised.value.diagnostics
    assert (diagnostic.span.line, diagnostic.span.column) == (1, 1)
    assert diagnostic.message.startswith(f"the expression is too large to compile: more than {MAX_EXPANDED_SIZE}")


def test_megabytes_of_block_comment_are_read():
    body = "x * y /" * 200_000 + "\n" * 1000 + "*" * 1000
    module = sdflang.parse("/*" + body + "*/ sphere(0.2)")
    assert module.statements[0].span.line == 1001
    with pytest.raises(sdflang.CompileError) as raised:
        sdflang.parse("sphere(0.2) /*" + body)
    (diagnostic,) = raised.value.diagnostics
    assert (diagnostic.span.line, diagnostic.span.column) == (1, 13)
    assert diagnostic.message == "unterminated block comment: this '/*' is never closed"
