"""What a machine lacks is reported as such, before any work, with what to install; exit 2.

The GL context is made to fail for real: ``__EGL_VENDOR_LIBRARY_FILENAMES`` points libglvnd's
EGL at a vendor file that does not exist, so EGL finds no device (the state of a machine
without Mesa's EGL or a GPU driver). A missing matplotlib is a real failed import: the child
process blocks it the way Python documents (``sys.modules[name] = None``).
"""

from __future__ import annotations

import importlib.metadata
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).parent.parent / "examples"
NO_EGL = {"__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent/sdflang-test/no_such_vendor.json"}


def run(args, env_extra=None, cwd=None, prelude=""):
    env = dict(os.environ, **(env_extra or {}))
    code = f"import sys\n{prelude}\nfrom sdflang.cli import main\nsys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-P", "-c", code, *args], capture_output=True, text=True, env=env,
                          cwd=cwd, timeout=300)


def test_no_egl_really_fails_here():
    """The environment used below does break context creation on this machine (else the tests prove nothing)."""
    code = "import moderngl\nmoderngl.create_standalone_context(backend='egl')"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=dict(os.environ, **NO_EGL), timeout=120)
    assert done.returncode != 0


@pytest.mark.parametrize("command", [
    ["render", str(EXAMPLES / "design_card.sdf"), "-o", "out.png", "--size", "16x16"],
    ["bench", str(EXAMPLES / "design_card.sdf"), "--frames", "1", "--warmup", "1", "--quiet"],
])
def test_without_an_egl_driver_render_and_bench_say_what_to_install(tmp_path, command):
    done = run(command, env_extra=NO_EGL, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith("sdflang: error: cannot create a headless OpenGL context through EGL")
    assert "libegl1 libegl-mesa0 libgl1-mesa-dri" in done.stderr
    assert "bug in sdflang" not in done.stderr and "internal" not in done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "out.png").exists()


def test_compile_and_check_need_no_gl(tmp_path):
    for command in (["compile", str(EXAMPLES / "design_card.sdf")], ["check", str(EXAMPLES / "design_card.sdf")]):
        done = run(command, env_extra=NO_EGL, cwd=tmp_path)
        assert done.returncode == 0, done.stderr


def test_bench_plot_without_matplotlib_fails_before_benching(tmp_path):
    done = run(["bench", str(EXAMPLES / "design_card.sdf"), "--plot", "p.png", "--json", "out.json"],
               cwd=tmp_path, prelude="sys.modules['matplotlib'] = None")
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith("sdflang: error: --plot needs the Python package matplotlib")
    assert "pip install matplotlib" in done.stderr
    assert done.stdout == ""  # no table: nothing was measured
    assert not (tmp_path / "p.png").exists() and not (tmp_path / "out.json").exists()


def test_the_main_job_needs_no_extra():
    """compile, check, render and bench work after a plain `pip install .`: their packages are dependencies."""
    unconditional = set()
    for requirement in importlib.metadata.requires("sdflang") or []:
        name, _, marker = requirement.partition(";")
        if "extra" not in marker:
            unconditional.add(re.split(r"[<>=!~\[ ]", name.strip(), maxsplit=1)[0].lower())
    assert {"lark", "jinja2", "numpy", "moderngl", "pillow", "matplotlib", "tqdm"} <= unconditional


@pytest.mark.parametrize("option", ["--json", "--plot"])
def test_bench_output_in_a_missing_folder_fails_before_benching(tmp_path, option):
    done = run(["bench", str(EXAMPLES / "design_card.sdf"), option, "no/such/folder/out"], cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr == f"sdflang: error: {option} no/such/folder/out: the folder no/such/folder does not exist\n"
    assert done.stdout == ""
