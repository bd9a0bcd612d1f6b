"""No output of any command overwrites the scene it reads, and no two outputs of one run share a file.

`compile -o scene.sdf` was refused, but `render -o`/`--raw` and `bench --json`/`--plot` replaced
the scene file with a PNG, an array or JSON, and `render -o a.png --raw a.png` kept only the
array. Each is bad usage (exit 2), refused before any work, with every file left as it was.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

SCENE_TEXT = "sphere(0.2)\n"


def run(*args, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-P", "-m", "sdflang", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=120)


@pytest.mark.parametrize("args", [
    ("compile", "scene.sdf", "-o", "scene.sdf"),
    ("render", "scene.sdf", "-o", "scene.sdf"),
    ("render", "scene.sdf", "--raw", "./scene.sdf"),
    ("render", "scene.sdf", "-o", "link.sdf"),
    ("bench", "scene.sdf", "--json", "scene.sdf"),
    ("bench", "scene.sdf", "--plot", "link.sdf"),
])
def test_no_output_overwrites_the_scene(tmp_path, args):
    (tmp_path / "scene.sdf").write_text(SCENE_TEXT)
    os.symlink("scene.sdf", tmp_path / "link.sdf")
    done = run(*args, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "would overwrite the scene file itself" in done.stderr
    assert "Traceback" not in done.stderr
    assert (tmp_path / "scene.sdf").read_text() == SCENE_TEXT
    assert os.path.islink(tmp_path / "link.sdf")


@pytest.mark.parametrize("args", [
    ("render", "scene.sdf", "-o", "out", "--raw", "out"),
    ("render", "scene.sdf", "-o", "out", "--raw", "out.link"),
    ("bench", "scene.sdf", "--json", "out", "--plot", "./out"),
])
def test_two_outputs_of_one_run_are_not_one_file(tmp_path, args):
    (tmp_path / "scene.sdf").write_text(SCENE_TEXT)
    (tmp_path / "out").write_text("kept\n")
    os.symlink("out", tmp_path / "out.link")
    done = run(*args, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "the same file" in done.stderr
    assert "Traceback" not in done.stderr
    assert (tmp_path / "out").read_text() == "kept\n"


def test_outputs_that_do_not_exist_yet_are_compared_by_name(tmp_path):
    (tmp_path / "scene.sdf").write_text(SCENE_TEXT)
    done = run("render", "scene.sdf", "-o", "new", "--raw", "./sub/../new", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "the same file" in done.stderr
    assert not (tmp_path / "new").exists()



@pytest.mark.parametrize("args", [
    ("compile", "scene.sdf", "-o", ""),
    ("render", "scene.sdf", "-o", ""),
    ("render", "scene.sdf", "-o", "out.png", "--raw", ""),
    ("bench", "scene.sdf", "--json", ""),
    ("bench", "scene.sdf", "--plot", ""),
])
def test_an_empty_output_name_is_bad_usage(tmp_path, args):
    """`-o "$OUT"` with OUT unset: an error, not a run that writes nothing (render, bench) or that
    prints to standard output instead (compile)."""
    (tmp_path / "scene.sdf").write_text(SCENE_TEXT)
    done = run(*args, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "needs a file name, not an empty one" in done.stderr
    assert done.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.sdf"]
