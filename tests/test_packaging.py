"""A non-editable install into a fresh venv works, far from the source tree.

The repository's tracked files are copied to a temporary folder (so no build/ folder is
left in the tree), built into a wheel without build isolation by the running Python, and
installed with ``--no-deps`` into a new venv made from the interpreter that runs the tests.
That venv sees the running environment's site-packages (for lark, jinja2, numpy, ...)
through a ``.pth`` file: whether the tests run with the system Python or inside a venv of
their own (as ``.ci/run`` does, and as a user following the README does), the dependencies
are the ones the running interpreter has; ``--system-site-packages`` would show the base
interpreter's instead, which a venv's user may not have filled. The installed ``sdflang``
command then compiles an example in a folder outside the repository: the grammar and the
templates must have shipped as package data, or it fails.

It runs in the normal suite, so ``.ci/run`` (the README's test command) runs it.
"""

from __future__ import annotations

import json
import shutil
import site
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parent.parent

pytestmark = pytest.mark.packaging


def tracked_files(root: Path) -> list[str]:
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=root, capture_output=True, check=False)
    if listed.returncode == 0 and listed.stdout:
        return [name for name in listed.stdout.decode().split("\0") if name]
    # Not a git checkout (an unpacked archive): every file but build products and caches.
    skip = {".git", ".venv", "build", "dist", "__pycache__", ".pytest_cache", ".hypothesis"}
    return [
        str(path.relative_to(root))
        for path in root.rglob("*")
        if path.is_file() and not skip & set(path.relative_to(root).parts) and not path.name.endswith(".egg-info")
    ]


def run(command, **kwargs) -> subprocess.CompletedProcess:
    result = subprocess.run([str(c) for c in command], capture_output=True, text=True, timeout=600, **kwargs)
    assert result.returncode == 0, f"{command}\n{result.stdout}\n{result.stderr}"
    return result


def running_site_folders() -> list[str]:
    """The site-packages folders of the interpreter running the tests (a venv's, then its base's if it sees them)."""
    folders = list(site.getsitepackages())
    if site.ENABLE_USER_SITE:
        folders.append(site.getusersitepackages())
    return [folder for folder in folders if Path(folder).is_dir()]


def see_running_environment(venv: Path) -> None:
    """Let ``venv`` import what the running interpreter imports, after its own packages.

    The folders are appended to the venv's ``sys.path`` by a ``.pth`` file; ``.pth`` files
    inside them are not run, so an editable sdflang there does not shadow the venv's copy.
    """
    code = "import sysconfig; print(sysconfig.get_paths()['purelib'])"
    own = Path(run([venv / "bin" / "python", "-c", code]).stdout.strip())
    own.mkdir(parents=True, exist_ok=True)
    (own / "running-environment.pth").write_text("".join(f"{folder}\n" for folder in running_site_folders()))


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The bin/ folder of a fresh venv with sdflang installed from a wheel of the tracked files."""
    base = tmp_path_factory.mktemp("packaging")
    source = base / "source"
    for name in tracked_files(ROOT):
        target = source / name
        target.parent.mkdir(parents=True, exist_ok=True)
        if (ROOT / name).is_file():
            shutil.copy2(ROOT / name, target)
    wheels = base / "wheels"
    run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation",
         "--wheel-dir", wheels, source])
    venv = base / "venv"
    run([sys.executable, "-m", "venv", "--without-pip", venv])
    see_running_environment(venv)
    [wheel] = wheels.glob("sdflang-*.whl")
    # The running pip installs into the new venv (no pip of its own to set up: faster).
    run([sys.executable, "-m", "pip", "--python", venv / "bin" / "python", "install", "--quiet", "--no-deps",
         "--no-index", "--ignore-installed", wheel])  # its own copy even if the system Python has one
    return venv / "bin"


def test_installed_package_is_the_venv_copy(installed, tmp_path):
    result = run([installed / "python", "-c", "import sdflang; print(sdflang.__file__)"], cwd=tmp_path)
    location = Path(result.stdout.strip()).resolve()
    assert installed.parent.resolve() in location.parents, location
    assert ROOT.resolve() not in location.parents


def test_dependencies_come_from_the_running_environment(installed, tmp_path):
    """The venv imports lark and numpy from where the interpreter running the tests does (not its base's)."""
    code = "import lark, numpy; print(lark.__file__); print(numpy.__file__)"
    ours = run([sys.executable, "-c", code], cwd=tmp_path).stdout
    theirs = run([installed / "python", "-c", code], cwd=tmp_path).stdout
    assert theirs == ours


def test_grammar_and_templates_ship_as_package_data(installed, tmp_path):
    code = (
        "import json\n"
        "from importlib import resources\n"
        "print(resources.files('sdflang.grammar').joinpath('sdflang.lark').is_file())\n"
        "print(json.dumps(sorted(p.name for p in resources.files('sdflang.templates').iterdir() if p.name.endswith('.j2'))))\n"
    )
    lines = run([installed / "python", "-c", code], cwd=tmp_path).stdout.splitlines()
    assert lines[0] == "True"
    shipped = json.loads(lines[1])
    assert sorted(p.name for p in (ROOT / "templates").glob("*.j2")) == shipped


def test_the_watch_page_ships_as_package_data(installed, tmp_path):
    code = ("from importlib import resources\n"
            "print(sorted(p.name for p in resources.files('sdflang.watch').joinpath('assets').iterdir()))\n")
    shipped = run([installed / "python", "-c", code], cwd=tmp_path).stdout.strip()
    assert shipped == str(sorted(p.name for p in (ROOT / "sdflang" / "watch" / "assets").iterdir()))


@pytest.mark.parametrize("target", ["sdf", "shadertoy"])
def test_installed_command_compiles_an_example_outside_the_repo(installed, tmp_path, target):
    scene = tmp_path / "design_card.sdf"
    shutil.copy(ROOT / "examples" / "design_card.sdf", scene)
    result = run([installed / "sdflang", "compile", "--target", target, scene.name, "-o", "out.glsl"], cwd=tmp_path)
    assert result.stderr == ""
    glsl = (tmp_path / "out.glsl").read_text()
    assert glsl.startswith("// Generated by sdflang")
    assert "float sceneSDF(vec3 p)" in glsl


def test_installed_command_imports_the_standard_library(installed, tmp_path):
    """``import "std/..."`` reads the library shipped inside the installed package."""
    scene = tmp_path / "std_scene.sdf"
    scene.write_text('import "std/shapes.sdf" as shapes\nimport "std/math.sdf"\n'
                     "rotXZ(shapes.table(0.3, 0.2, 0.25), radians(30))\n")
    result = run([installed / "sdflang", "compile", scene.name, "-o", "out.glsl"], cwd=tmp_path)
    assert result.stderr == ""
    assert "pRotXZ(p, 0.5235988)" in (tmp_path / "out.glsl").read_text()


def test_installed_command_reports_errors(installed, tmp_path):
    scene = tmp_path / "bad.sdf"
    scene.write_text("sphre(0.2)\n")
    result = subprocess.run([installed / "sdflang", "check", scene.name], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 1
    assert result.stderr.startswith("bad.sdf:1:1: error: unknown function 'sphre'; did you mean 'sphere'?")


def test_installed_command_renders(installed, tmp_path):
    shutil.copy(ROOT / "examples" / "design_card.sdf", tmp_path / "design_card.sdf")
    result = run([installed / "sdflang", "render", "design_card.sdf", "-o", "card.png", "--size", "16x16"],
                 cwd=tmp_path)
    assert result.stderr == ""
    assert (tmp_path / "card.png").read_bytes().startswith(b"\x89PNG")


def test_ci_runs_the_readme_test_command_inside_a_fresh_venv():
    """CI sees what a user of the README sees: the test command runs in a new venv, not the system Python."""
    lines = [line.strip() for line in (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()]
    made = next(i for i, line in enumerate(lines) if line.startswith("python3 -m venv "))
    activated = next(i for i, line in enumerate(lines) if line.startswith("source ") and line.endswith("/bin/activate\""))
    assert "--system-site-packages" not in lines[made]
    assert made < activated < lines.index("bash scripts/run-tests.sh")
