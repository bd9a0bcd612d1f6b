"""One rule for every "wrong kind of scene": bad input, exit status 1, located at the scene's expression.

A 2D scene is drawn as its distance field; nothing is marched, so the marcher's debug views
(``--view``, ``--raw``) and ``bench`` have nothing to show. Every command says so the same way.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

import sdflang

SCENE = "// a disc\ncircle(0.3) @ id 1\n"


def run(args, cwd):
    return subprocess.run([sys.executable, "-P", "-m", "sdflang", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=300)


@pytest.mark.parametrize("command", [
    ["compile", "--view", "steps"],
    ["compile", "--view", "color"],
    ["render", "--view", "depth", "-o", "out.png"],
    ["render", "--raw", "out.npy"],
    ["bench", "--frames", "1", "--warmup", "1", "--quiet"],
])
def test_a_2d_scene_where_a_3d_one_is_needed_is_a_located_error(tmp_path, command):
    (tmp_path / "disc.sdf").write_text(SCENE)
    done = run([*command, "disc.sdf"], tmp_path)
    assert done.returncode == 1, done.stderr
    first, source_line, caret = done.stderr.splitlines()[:3]
    assert first.startswith("disc.sdf:2:1: error: ") and "a 3D scene, but this scene is 2D" in first
    assert source_line == "    circle(0.3) @ id 1" and caret.startswith("    ^~~~")
    assert "internal error" not in done.stderr and "Traceback" not in done.stderr
    assert done.stdout == ""
    assert not (tmp_path / "out.png").exists() and not (tmp_path / "out.npy").exists()


def test_the_library_raises_the_same_compile_error():
    with pytest.raises(sdflang.CompileError) as caught:
        sdflang.compile(SCENE, filename="disc.sdf", view="normal")
    [diagnostic] = caught.value.diagnostics
    assert (diagnostic.severity, diagnostic.span.line, diagnostic.span.column) == ("error", 2, 1)


def test_a_2d_scene_still_renders_its_field_view(tmp_path):
    (tmp_path / "disc.sdf").write_text(SCENE)
    done = run(["render", "disc.sdf", "-o", "out.png", "--size", "16x16"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "out.png").is_file()
