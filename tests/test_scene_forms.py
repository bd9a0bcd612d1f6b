"""scripts/scene_forms.py: the scene-size runs of the forms (real GL, llvmpipe here) and the
big-scenes section of docs/accuracy.md that scripts/accuracy_report.py writes from them."""

from __future__ import annotations

import json

from project_scripts import load_script


def test_a_run_of_the_forms_gives_the_big_scenes_section_and_says_the_gpu_is_not_measured(tmp_path):
    forms = load_script("scene_forms")
    cpu = tmp_path / "cpu"
    assert forms.main(["run", "--out", str(cpu), "--counts", "1,20", "--forms", "flat,grid", "--seconds", "0.2",
                       "--timeout", "120"]) == 0
    run = json.loads((cpu / "scene_forms.json").read_text())
    assert "llvmpipe" in run["renderer"] and run["clock"] == "cpu-time" and run["size"] == [320, 180]
    assert [(row["n"], row["form"]) for row in run["cases"]] == [(1, "flat"), (1, "grid"), (20, "flat"), (20, "grid")]
    for row in run["cases"]:
        assert row["glsl_bytes"] > 1000 and row["compile_s"] > 0 and row["link_s"] > 0 and row["first_frame_s"] > 0
        assert 0 < row["ms_min"] <= row["ms_median"] and row["frames"] >= 2
    one, twenty = (next(row for row in run["cases"] if row["n"] == n and row["form"] == "grid") for n in (1, 20))
    assert one["glsl_bytes"] < twenty["glsl_bytes"]
    assert len(run["baseline"]) == 2 and all(row["ms_min"] > 0 for row in run["baseline"])
    docs = tmp_path / "docs"
    assert load_script("accuracy_report").main(["report", "--cpu", str(cpu), "--gpu", str(tmp_path / "none"),
                                                "--docs", str(docs)]) == 0
    section = (docs / "accuracy.md").read_text().split("## Big scenes: the forms of the scene function")[1]
    assert f"### CPU: `{run['renderer']}`, 320x180" in section
    assert "### GPU: not measured on a GPU" in section
    rows = [line for line in section.splitlines() if line.startswith("| 20 | grid |")]
    assert len(rows) == 1 and rows[0].count("|") == 10
    assert (docs / "accuracy" / "scene_forms.png").read_bytes()[:4] == b"\x89PNG"


def test_a_step_past_the_time_limit_is_reported_and_the_other_forms_go_on(tmp_path):
    """A shader the driver takes minutes to link (a constant array of 8,000 vec4 read at a
    computed index: past llvmpipe's uniform space, see sdflang.cull_grid.MAX_DATA) is stopped at
    the limit and reported as such; the next form of the same N is still timed."""
    forms = load_script("scene_forms")
    bundle = tmp_path / "bundle"
    forms.main(["prepare", str(bundle), "--counts", "1", "--forms", "flat,grid"])
    elements = ", ".join(f"vec4({i}.0)" for i in range(8000))
    (bundle / "cases" / "flat_00001.glsl").write_text(
        f"const vec4 BIG[8000] = vec4[]({elements});\n"
        "void mainImage(out vec4 fragColor, in vec2 fragCoord) {\n"
        "    fragColor = BIG[int(fragCoord.x * 37.0 + fragCoord.y) % 8000];\n}\n")
    out = tmp_path / "out"
    assert forms.main(["time", str(bundle), "--out", str(out), "--size", "64x36", "--seconds", "0.2",
                       "--timeout", "10"]) == 0
    run = json.loads((out / "scene_forms.json").read_text())
    flat, grid = run["cases"]
    assert flat["error"].endswith(": timed out after 10 s") and "ms_min" not in flat
    assert grid["ms_min"] > 0 and "error" not in grid
    lines = forms.report_lines({"CPU": str(out)})
    assert any(line.startswith("| 1 | flat |") and "timed out after 10 s" in line for line in lines)


def test_record_merges_a_run_split_over_several_calls(tmp_path):
    forms = load_script("scene_forms")

    def run(counts, ms):
        return {"renderer": "NVIDIA H100", "clock": "gl-timer-query", "size": [1920, 1080], "measured": f"m{counts}",
                "commit": "abc", "note": "", "load": {"start": [0, 0, 0], "end": [0, 0, 0]},
                "baseline": [{"n": n, "ms_min": 3.0, "ms_median": 3.1, "frames": 9} for n in counts],
                "cases": [{"n": n, "form": form, "compile_s": 0.1, "glsl_bytes": 9000, "glsl_lines": 100,
                           "link_s": 0.5, "first_frame_s": 0.1, "ms_min": ms, "ms_median": ms, "frames": 9}
                          for n in counts for form in ("flat", "grid")]}

    target = tmp_path / "gpu" / "scene_forms.json"
    for counts, ms, note in (((1, 10), 1.0, "first call"), ((10, 100), 2.0, "second call")):
        times = tmp_path / f"times{counts[0]}.json"
        times.write_text(json.dumps(run(counts, ms)))
        assert forms.main(["record", str(times), note, "--target", str(target)]) == 0
    merged = json.loads(target.read_text())
    assert [(row["n"], row["form"], row["ms_min"]) for row in merged["cases"]] == [
        (1, "flat", 1.0), (1, "grid", 1.0), (10, "flat", 2.0), (10, "grid", 2.0), (100, "flat", 2.0), (100, "grid", 2.0)]
    assert [row["n"] for row in merged["baseline"]] == [1, 10, 100]
    assert merged["note"] == "first call; second call"


def test_the_scene_is_seen_from_outside_its_solid_and_its_primitives_are_hit():
    """The eye is outside the scene's solid (float64 reference: the ground is 0.5 below it), and at
    N = 100 a good share of the rays stop on the primitives' grid at z = 0.5 - 0.028, in front of
    the ground (the depth view)."""
    import numpy as np

    import sdflang
    from sdflang import gl, reference

    forms = load_script("scene_forms")
    for count in (1, 100):
        scene = sdflang.compile(forms.scene_text(count, "flat"), target="sdf").scene
        assert reference.distance(scene, np.array([[0.0, 0.0, -1.0]]))[0] == 0.5
    glsl = sdflang.compile(forms.scene_text(100, "grid"), view="depth").glsl
    depth = gl.render_shadertoy("#define SDF_RAW\n" + glsl, (64, 36), float_output=True)
    t, hit = depth[..., 0], depth[..., 1] > 0.5
    on_the_grid = hit & (t > 1.45) & (t < 1.55)
    assert on_the_grid.mean() > 0.05
