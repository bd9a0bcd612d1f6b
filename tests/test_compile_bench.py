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
    assert document["check_time"][0]["text_bytes"] >= 10_000
    assert set(document["limits"]) == {"just over the size limit", "5 MB block comment"}


def test_bad_counts_are_bad_usage():
    done = subprocess.run([sys.executable, "-m", "sdflang", "bench", "--compile-time", "ten"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "--compile-time" in done.stderr
