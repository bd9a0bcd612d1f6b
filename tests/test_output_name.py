"""Generated output names its scene without absolute paths, and is the same wherever it is built."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from sdflang.output_name import output_name

ROOT = Path(__file__).parent.parent
SCENE = ROOT / "examples" / "soft_shadows.sdf"


def compile_in(cwd: Path, name: str, target: str) -> str:
    done = subprocess.run([sys.executable, "-P", "-m", "sdflang", "compile", "--target", target, name],
                          capture_output=True, text=True, cwd=cwd, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.mark.parametrize("target", ["shadertoy", "sdf"])
def test_the_same_scene_gives_the_same_shader_from_any_folder(tmp_path, target):
    first, second = tmp_path / "alice" / "work", tmp_path / "bob"
    for folder in (first, second):
        folder.mkdir(parents=True)
        shutil.copy(SCENE, folder / "scene.sdf")
    outputs = {
        "relative, first folder": compile_in(first, "scene.sdf", target),
        "relative, second folder": compile_in(second, "scene.sdf", target),
        "absolute, from its folder": compile_in(first, str(first / "scene.sdf"), target),
        "absolute, from elsewhere": compile_in(second, str(first / "scene.sdf"), target),
        "./ prefixed": compile_in(first, "./scene.sdf", target),
    }
    assert len(set(outputs.values())) == 1, {k: v.splitlines()[0] for k, v in outputs.items()}
    shader = outputs["absolute, from elsewhere"]
    assert shader.splitlines()[0].endswith(" from scene.sdf: edit the .sdf file, not this one.")
    assert str(tmp_path) not in shader and "alice" not in shader


def test_names_under_the_working_directory_are_relative_to_it(tmp_path):
    assert output_name(str(tmp_path / "scenes" / "a.sdf"), cwd=str(tmp_path)) == "scenes/a.sdf"
    assert output_name("./scenes/../a.sdf", cwd=str(tmp_path)) == "a.sdf"
    assert output_name("../elsewhere/a.sdf", cwd=str(tmp_path)) == "../elsewhere/a.sdf"
    assert output_name(str(tmp_path / "a.sdf"), cwd=str(tmp_path / "other")) == "a.sdf"
    assert output_name("<stdin>", cwd=str(tmp_path)) == "<stdin>"
