"""Golden files: the ``--target sdf`` output of every example, byte for byte.

For each scene (``*.sdf``) under ``examples/`` (recursively), ``sdflang compile --target sdf
examples/PATH -o OUT`` (run from the repository root, so the banner names
``examples/PATH``) must give exactly the bytes of ``tests/golden/PATH.glsl``.

When a change to the generated GLSL is intended (a new banner, a reworded helper
comment, a new helper), regenerate the golden files and review the diff:

    SDFLANG_UPDATE_GOLDEN=1 python -P -m pytest -q tests/test_golden.py
    git diff tests/golden/

Golden files of examples that no longer exist are removed by the same command.
The determinism tests check that compiling twice, and compiling in fresh Python
processes with different hash seeds, gives identical bytes.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from sdflang import cli

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
GOLDEN = Path(__file__).resolve().parent / "golden"
UPDATE = os.environ.get("SDFLANG_UPDATE_GOLDEN") == "1"
REGENERATE = "regenerate with: SDFLANG_UPDATE_GOLDEN=1 python -P -m pytest -q tests/test_golden.py (then review git diff tests/golden/)"

SOURCES = sorted(path.relative_to(EXAMPLES) for path in EXAMPLES.rglob("*.sdf"))


def golden_path(relative: Path) -> Path:
    return GOLDEN / relative.parent / (relative.name + ".glsl")


def compile_with_cli(relative: Path, output: Path, monkeypatch) -> bytes:
    monkeypatch.chdir(ROOT)
    status = cli.main(["compile", "--target", "sdf", str(Path("examples") / relative), "-o", str(output)])
    assert status == 0, f"examples/{relative} does not compile"
    return output.read_bytes()


@pytest.mark.parametrize("relative", SOURCES, ids=str)
def test_sdf_output_matches_golden_file(relative, tmp_path, monkeypatch):
    produced = compile_with_cli(relative, tmp_path / "out.glsl", monkeypatch)
    golden = golden_path(relative)
    if UPDATE:
        golden.parent.mkdir(parents=True, exist_ok=True)
        if not golden.exists() or golden.read_bytes() != produced:
            golden.write_bytes(produced)
        return
    assert golden.exists(), f"no golden file {golden.relative_to(ROOT)}; {REGENERATE}"
    assert produced == golden.read_bytes(), f"--target sdf output of examples/{relative} changed; {REGENERATE}"


def test_no_stale_golden_files():
    expected = {golden_path(relative) for relative in SOURCES}
    stale = sorted(path for path in GOLDEN.rglob("*.glsl") if path not in expected)
    if UPDATE:
        for path in stale:
            path.unlink()
        return
    assert not stale, f"golden files without an example: {[str(p.relative_to(ROOT)) for p in stale]}; {REGENERATE}"


def test_compiling_twice_gives_identical_bytes(tmp_path, monkeypatch):
    for relative in SOURCES:
        first = compile_with_cli(relative, tmp_path / "first.glsl", monkeypatch)
        second = compile_with_cli(relative, tmp_path / "second.glsl", monkeypatch)
        assert first == second, f"examples/{relative}"


_COMPILE_ALL = """
import sys
from pathlib import Path
from sdflang import cli
out = Path(sys.argv[1])
for index, relative in enumerate(sys.argv[2:]):
    assert cli.main(["compile", "--target", "sdf", relative, "-o", str(out / f"{index}.glsl")]) == 0
"""


@pytest.mark.parametrize("seed", ["0", "4242"])
def test_fresh_process_with_another_hash_seed_gives_identical_bytes(seed, tmp_path, monkeypatch):
    paths = [str(Path("examples") / relative) for relative in SOURCES]
    environment = {**os.environ, "PYTHONHASHSEED": seed}
    subprocess.run([sys.executable, "-P", "-c", _COMPILE_ALL, str(tmp_path), *paths], cwd=ROOT, env=environment, check=True)
    for index, relative in enumerate(SOURCES):
        here = compile_with_cli(relative, tmp_path / "here.glsl", monkeypatch)
        assert (tmp_path / f"{index}.glsl").read_bytes() == here, f"examples/{relative} with PYTHONHASHSEED={seed}"
