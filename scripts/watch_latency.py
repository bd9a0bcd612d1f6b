#!/usr/bin/env python3
"""Save-to-new-frame latency of ``sdflang watch``: a benchmark, not a test.

A real ``sdflang watch`` server (sdflang.watch.Watch) serves a scene to a real headless
Chromium page (sdflang.watch.browser.Page, WebGL2 on SwiftShader). Each of ``--saves``
saves writes a new version of the scene the way editors do (a new file renamed over the
old one) and measures the wall-clock time from just before the rename to the end of the
first frame the page draws of the new version: the page stamps that frame with
``Date.now()`` after a ``readPixels`` that waits for it, on the same machine's clock. The
time between saves lets the previous frame settle. The server's own compile time per
build is reported beside it.

    python scripts/watch_latency.py                      # 20 saves of examples/soft_shadows.sdf
    python scripts/watch_latency.py --json latency.json  # also the raw numbers
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

from sdflang.watch import Watch
from sdflang.watch.browser import Page

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_SCENE = ROOT / "examples" / "soft_shadows.sdf"
STAGES = {  # where a save's latency goes, in order
    "event": "the rename to the build's start (the file event and the wait that gathers a save's changes)",
    "compile": "sdflang's compile",
    "push": "the build's end to the page having it (JSON, the event stream, the page's busy main thread)",
    "gl_compile": "the browser's shader compile and link",
    "wait": "the program ready to its first frame asked for (the next animation frame)",
    "first_frame": "the first frame: drawn and read back (SwiftShader's pipeline compile and the render)",
}


def percentile(values: list[float], fraction: float) -> float:
    """The nearest-rank percentile: the smallest value with at least ``fraction`` of them at or below it."""
    ordered = sorted(values)
    rank = max(1, -(-len(ordered) * fraction // 1))
    return ordered[int(rank) - 1]


def edited(text: str, save: int) -> str:
    """The scene with a visible change per save: a comment line and the first 0.2 moved a little."""
    changed = text.replace("0.2", f"{0.2 + 0.002 * (save % 10):.3f}", 1)
    return f"// save {save}\n{changed}"


def measure(scene: Path, saves: int, size: tuple[int, int], pause_s: float) -> dict:
    text = scene.read_text(encoding="utf-8")
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="sdflang-watch-latency-") as folder:
        path = os.path.join(folder, scene.name)
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(text)
        with Watch(path) as watch, Page(watch.url, size=size, timeout_s=120) as page:
            page.wait_for("window.sdfWatch && sdfWatch.drawn[1] !== undefined")
            latencies, compiles, arrivals, programs = [], [], [], []
            stages: dict[str, list[float]] = {name: [] for name in STAGES}
            for save in range(1, saves + 1):
                time.sleep(pause_s)
                version = save + 1
                temporary = path + ".tmp-save"
                with open(temporary, "w", encoding="utf-8") as handle:
                    handle.write(edited(text, save))
                start_ms = time.time() * 1000.0
                os.replace(temporary, path)
                frame_ms = page.wait_for(f"sdfWatch.drawn[{version}]", timeout_s=60, poll_s=0.01)
                latencies.append(frame_ms - start_ms)
                stamps = page.evaluate(f"[sdfWatch.received[{version}], sdfWatch.compiled[{version}], "
                                       f"sdfWatch.issued[{version}], sdfWatch.drawn[{version}]]")
                build = watch.state.build
                received, compiled, issued, drawn = stamps
                built_ms = (build.started + build.seconds) * 1000.0
                stages["event"].append(build.started * 1000.0 - start_ms)
                stages["compile"].append(build.seconds * 1000.0)
                stages["push"].append(received - built_ms)
                stages["gl_compile"].append(compiled - received)
                stages["wait"].append(issued - compiled)
                stages["first_frame"].append(drawn - issued)
                arrivals.append(received - start_ms)
                programs.append(compiled - received)
                compiles.append(build.seconds * 1000.0)
                if watch.state.builds != version:
                    raise RuntimeError(f"save {save} made {watch.state.builds - save} builds, not one")
            fps = page.evaluate("sdfWatch.moving ? sdfWatch.fps : 0")
            canvas = page.evaluate("[document.getElementById('view').width, document.getElementById('view').height]")
    return {
        "scene": scene.name, "saves": saves, "canvas": canvas, "fps_at_end": fps,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores", "python": platform.python_version(),
        "load_average": [round(load_before, 2), round(os.getloadavg()[0], 2)],
        "latency_ms": latencies, "compile_ms": compiles, "arrival_ms": arrivals, "browser_compile_ms": programs,
        "p50_ms": percentile(latencies, 0.5), "p95_ms": percentile(latencies, 0.95), "max_ms": max(latencies),
        "compile_p50_ms": percentile(compiles, 0.5), "compile_p95_ms": percentile(compiles, 0.95),
        "arrival_p50_ms": percentile(arrivals, 0.5), "arrival_p95_ms": percentile(arrivals, 0.95),
        "browser_compile_p50_ms": percentile(programs, 0.5), "browser_compile_p95_ms": percentile(programs, 0.95),
        "mean_ms": statistics.fmean(latencies),
        "stages_ms": {name: {"p50": percentile(values, 0.5), "p95": percentile(values, 0.95)}
                      for name, values in stages.items()},
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scene", nargs="?", type=Path, default=DEFAULT_SCENE)
    parser.add_argument("--saves", type=int, default=20)
    parser.add_argument("--size", default="480x270", help="the page's size in CSS pixels, WxH (default 480x270)")
    parser.add_argument("--pause", type=float, default=0.5, help="seconds between saves (default 0.5)")
    parser.add_argument("--json", type=Path, help="write the numbers here")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.split("x"))
    result = measure(args.scene, args.saves, (width, height), args.pause)
    print(f"{result['scene']}: {result['saves']} saves, canvas {result['canvas'][0]}x{result['canvas'][1]}, "
          f"{result['machine']}, load average {result['load_average'][0]:.1f} before, {result['load_average'][1]:.1f} after, "
          + (f"{result['fps_at_end']:.1f} fps at the end" if result["fps_at_end"] else "a still picture (not redrawn between saves)"))
    print(f"save to new frame: p50 {result['p50_ms']:.0f} ms, p95 {result['p95_ms']:.0f} ms, "
          f"max {result['max_ms']:.0f} ms (mean {result['mean_ms']:.0f} ms)")
    print(f"save to the page having the build (watch, debounce, compile, push): "
          f"p50 {result['arrival_p50_ms']:.0f} ms, p95 {result['arrival_p95_ms']:.0f} ms")
    print(f"  of which sdflang's compile: p50 {result['compile_p50_ms']:.0f} ms, p95 {result['compile_p95_ms']:.0f} ms")
    print("where it goes (p50 / p95 ms of each stage):")
    for name, text in STAGES.items():
        stage = result["stages_ms"][name]
        print(f"  {name:12s} {stage['p50']:6.0f} / {stage['p95']:4.0f}  {text}")
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
