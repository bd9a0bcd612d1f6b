"""`sdflang bench --compile-time/--check-time`: what it measures and writes (not how fast)."""

from __future__ import annotations

import json
import subprocess
import sys

import sdflang
from sdflang.compile_bench import lets_of_size, scene_of_nodes
from sdflang.scene import walk


def test_generated_scenes_have_the_nodes_asked_for():
    for nodes in (10, 100, 1000):
        scene = sdflang.compile(scene_of_nodes(nodes), target="sdf").scene
        assert sum(1 for _ in walk(scene.root)) == nodes
    text = lets_of_size(20_000)
    assert 20_000 <= len(text.encode()) < 20_100 and "sdSphere" in sdflang.compile(text, target="sdf").glsl


def test_the_generated_scene_is_seen_from_above_its_ground():
    """The default eye (0, 0, -1) is outside the scene's solid: 0.5 above the ground and the
    nearest primitive's grid, by the float64 reference (the ground was once the half-space
    y < 0.5, and every march started inside it)."""
    import numpy as np

    from sdflang import reference

    scene = sdflang.compile(scene_of_nodes(2 * 100 + 2), target="sdf").scene
    assert reference.distance(scene, np.array([[0.0, 0.0, -1.0]]))[0] == 0.5
    below = reference.distance(scene, np.array([[0.0, -0.6, -1.0], [0.3, -0.7, 2.0]]))
    assert np.allclose(below, [-0.1, -0.2])


def test_the_command_prints_and_writes_every_stage(tmp_path):
    out = tmp_path / "compiler.json"
    done = subprocess.run([sys.executable, "-m", "sdflang", "bench", "--compile-time", "10,100", "--repeat", "1",
                           "--check-time", "0.01", "--json", str(out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("compile time against scene size")
    document = json.loads(out.read_text())
    assert [row["nodes"] for row in document["compile_time"]] == [10, 100]
    for row in document["compile_time"]:
        for stage in ("total", "parse", "check", "analysis", "generate"):
            assert row[stage]["wall_s"] > 0 and row[stage]["cpu_s"] >= 0
            assert row[stage]["wall_max_s"] >= row[stage]["wall_s"]
        assert len(row["others_running"]) == 2 and all(n is None or n >= 0 for n in row["others_running"])
    assert document["check_time"][0]["text_bytes"] >= 10_000
    assert set(document["limits"]) == {"just over the size limit", "5 MB block comment"}


def test_the_accuracy_report_shows_the_runs_spread_load_and_baseline(tmp_path):
    from project_scripts import load_script

    cpu = tmp_path / "cpu"
    cpu.mkdir()
    for name in ("compiler.json", "compiler-baseline.json"):
        done = subprocess.run([sys.executable, "-m", "sdflang", "bench", "--compile-time", "10,20", "--repeat", "2",
                               "--json", str(cpu / name)], capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
    baseline = json.loads((cpu / "compiler-baseline.json").read_text())
    (cpu / "compiler-baseline.json").write_text(json.dumps({**baseline, "commit": "abc1234"}))
    docs = tmp_path / "docs"
    assert load_script("accuracy_report").main(["report", "--cpu", str(cpu), "--gpu", str(tmp_path / "none"),
                                                "--docs", str(docs)]) == 0
    section = (docs / "accuracy.md").read_text().split("## The compiler's own time against scene size")[1]
    assert section.count("| nodes | total | slowest total |") == 2
    assert "at commit abc1234" in section
    rows = [line for line in section.splitlines() if line.startswith("| 10 |") or line.startswith("| 20 |")]
    assert len(rows) == 4 and all(line.count("|") == 10 for line in rows)


def test_bad_counts_are_bad_usage():
    done = subprocess.run([sys.executable, "-m", "sdflang", "bench", "--compile-time", "ten"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "--compile-time" in done.stderr


def test_the_interleaved_runs_gather_each_trees_rows_and_the_baselines_commit(tmp_path):
    from project_scripts import load_script

    runs = load_script("compile_time_runs")
    assert runs.main(["--baseline", str(runs.ROOT), "--counts", "10,12", "--repeat", "1", "--no-check-time",
                      "--out", str(tmp_path)]) == 0
    this = json.loads((tmp_path / "compiler.json").read_text())
    baseline = json.loads((tmp_path / "compiler-baseline.json").read_text())
    assert [row["nodes"] for row in this["compile_time"]] == [row["nodes"] for row in baseline["compile_time"]] == [10, 12]
    head = subprocess.run(["git", "-C", str(runs.ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    assert baseline["commit"] == head and "commit" not in this
