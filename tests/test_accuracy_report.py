"""scripts/accuracy_report.py: where a case's run is not its device folder's, and where a table's
run is older than its scene's shader. Real bench JSON (llvmpipe), the repository's real history."""

import subprocess
import sys
from pathlib import Path

import pytest

from sdflang import cli

from project_scripts import load_script

ROOT = Path(__file__).resolve().parent.parent


def _commit(name: str) -> str:
    found = subprocess.run(["git", "rev-parse", "--short", name], cwd=ROOT, capture_output=True, text=True)
    if found.returncode != 0:
        pytest.skip(f"no git history here to find {name} in")
    return found.stdout.strip()


@pytest.fixture(scope="module")
def report():
    return load_script("accuracy_report")


def _glsl(source: Path, scene: str) -> str:
    """SCENE's Shadertoy shader as the sdflang in SOURCE compiles it (a subprocess, so that another
    copy of sdflang can be imported)."""
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import sdflang; sys.stdout.write(sdflang.compile("
            "open(sys.argv[2]).read(), target='shadertoy', filename=sys.argv[3]).glsl)")
    done = subprocess.run([sys.executable, "-P", "-c", code, str(source), str(ROOT / scene), scene],
                          capture_output=True, text=True, cwd="/")
    assert done.returncode == 0, done.stderr
    return done.stdout


def _code(glsl: str) -> str:
    """GLSL without its line comments and blank lines: what a timing depends on (the generated
    shader has no block comments), so that rewording a comment does not date a table."""
    lines = (line.split("//", 1)[0].rstrip() for line in glsl.splitlines())
    return "\n".join(line for line in lines if line)


@pytest.mark.parametrize("scene, since", [("examples/fig5_27_twisted_cube.sdf", "TWIST_GLSL_SINCE"),
                                          ("examples/fig4_5_shadows.sdf", "FIG45_GLSL_SINCE")])
def test_the_cases_name_the_commit_since_which_their_shader_is_todays(report, tmp_path, scene, since):
    """The commit a scene's cases name is right: the scene's shader at that commit is today's, and its
    parent's is not (comments aside). (When this fails, the scene's GLSL has changed again: the tables measured before
    are an earlier shader's; move the commit to the change, and re-measure the cases.)"""
    commit = _commit(getattr(report, since)[0])
    for name, tree in (("since", commit), ("parent", _commit(f"{commit}~1"))):
        folder = tmp_path / name
        folder.mkdir()
        archive = subprocess.run(["git", "archive", tree], cwd=ROOT, capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(folder)], input=archive, check=True)
    today = _code(_glsl(ROOT, scene))
    assert _code(_glsl(tmp_path / "since", scene)) == today
    assert _code(_glsl(tmp_path / "parent", scene)) != today
    assert {case.name for case in report.CASES if case.glsl_since == getattr(report, since)} == {
        case.name for case in report.CASES if case.scene == scene}


def test_case_provenance_and_tables_older_than_their_shader(report, tmp_path):
    """A case's own NAME.provenance.txt replaces its folder's line under its tables; a table (and the
    summary line) whose run is older than the scene's shader says so, one at or after it does not."""
    older = _commit("9c39d89")  # the GPU folder's runs: before ray clipping and 3fd44b6
    head = _commit("HEAD")
    case = report.CASES_BY_NAME["fig6_3_step_factors"]
    cpu, gpu = tmp_path / "cpu", tmp_path / "gpu"
    for folder in (cpu, gpu):
        folder.mkdir()
    assert cli.main(["bench", str(ROOT / case.scene), "--size", "32x24", "--frames", "1", "--warmup", "1", "--quiet",
                     "--sweep", "step_factor=auto,global,1,0.5", "--sweep", "steps=128",
                     "--json", str(cpu / f"{case.name}.json")]) == 0
    (gpu / f"{case.name}.json").write_bytes((cpu / f"{case.name}.json").read_bytes())
    (cpu / "provenance.txt").write_text(f"the folder's line, sdflang at {older}.\n")
    (cpu / f"{case.name}.provenance.txt").write_text(f"the case's own line, sdflang at {head}.\n")
    (gpu / "provenance.txt").write_text(f"the GPU folder's line, sdflang at {older}.\n")
    docs = tmp_path / "docs"
    assert report.main(["report", "--cpu", str(cpu), "--gpu", str(gpu), "--docs", str(docs)]) == 0
    text = (docs / "accuracy.md").read_text()
    section = text.split(f"## {case.title}")[1]
    cpu_table, gpu_table = section.split("### CPU")[1].split("### GPU")
    note = f"This scene's shader changed after this run: it is today's only since {report.TWIST_GLSL_SINCE[0]}"
    assert f"Measured: the case's own line, sdflang at {head}." in cpu_table
    assert "the folder's line" not in cpu_table and note not in cpu_table
    assert f"Measured: the GPU folder's line, sdflang at {older}." in gpu_table
    assert f"{note} ({report.TWIST_GLSL_SINCE[1]}), which came after {older}" in gpu_table
    summary = text.split("## Summary")[1].split("\n## ")[0]
    cpu_summary, gpu_summary = summary.split("**GPU**")
    twist_line = next(line for line in gpu_summary.splitlines() if line.startswith("- Twisted cube"))
    assert twist_line.endswith(f"(Measured at {older}, before {report.TWIST_GLSL_SINCE[0]}: an earlier shader.)")
    assert "an earlier shader" not in cpu_summary
    # a provenance line that names no commit, or a case without a GLSL commit, says nothing of it
    assert report._older_glsl(case, "measured some day") is None
    assert report._older_glsl(report.CASES_BY_NAME["many_primitives"], f"sdflang at {older}") is None


def _twist_shader(setting_changes: dict) -> str:
    from sdflang import bench
    from sdflang.source import SourceFile

    path = "examples/fig5_27_twisted_cube.sdf"
    source = SourceFile((ROOT / path).read_text(), path)
    backend = bench.default_backend()
    return backend.build(source, backend.default_setting(source).replace(**setting_changes), "color", False)


def test_what_the_twist_cases_say_of_auto_and_global_is_what_the_compiler_writes(report):
    """The twisted cube's cases state what `auto` (the default) and `global` do, with numbers: each is
    read back from the shader the bench times, and the bench's default is `sdflang compile`'s output."""
    import math
    import re

    import sdflang

    path = "examples/fig5_27_twisted_cube.sdf"
    default = _twist_shader({})
    assert default == sdflang.compile((ROOT / path).read_text(), target="shadertoy", filename=path).glsl
    auto, global_ = _twist_shader({"step_factor": "auto"}), _twist_shader({"step_factor": "global"})
    assert auto == default
    k, radius = map(float, re.search(r"dTwistRay\(sdBox\(.*\), p, ([0-9.]+), ([0-9.]+), ", auto).groups())
    lipschitz = (k * radius + math.sqrt(4 + (k * radius) ** 2)) / 2
    hit_scale = float(re.search(r"const float HIT_SCALE = ([0-9.]+);", auto)[1])
    assert hit_scale == pytest.approx(1 / lipschitz, rel=1e-5)  # both printed to 7 digits
    # the analysis rounds the radius outwards a little
    assert radius == pytest.approx(0.2 * math.sqrt(3), rel=1e-5)
    assert lipschitz == pytest.approx(2 + math.sqrt(3), rel=1e-5)
    assert "const int STEPS = 512;" in auto and math.ceil(lipschitz) == 512 // 128
    assert re.search(r"const float RELAX = 1\.2;", auto)
    assert f"const float STEP_FACTOR = {hit_scale:.7f};" in global_ and "const int STEPS = 128;" in global_
    assert not re.search(r"HIT_SCALE|RELAX|dTwist", global_)
    why = report.CASES_BY_NAME["fig6_3_step_factors"].why
    for said in ("`dTwistRay`", "`HIT_SCALE` = 1/L", "omega 1.2", f"ceil(L) = {math.ceil(lipschitz)}",
                 f"1/L = {1 / lipschitz:.3f}", f"k R = {k * radius:.2f}", f"= {lipschitz:.2f}"):
        assert said in why
    assert f"ceil(L) = {math.ceil(lipschitz)} times" in report.CASES_BY_NAME["fig5_27_grid"].why
