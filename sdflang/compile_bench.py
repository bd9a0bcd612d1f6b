"""How long the compiler itself takes, against the size of its input (no GL involved).

:func:`compile_time_bench` compiles generated scenes of a given number of nodes (a union of
translated primitives over a plane, the scene of issue 10) and times the whole compile and
each stage on its own: parsing, checking, the analysis, and generating the GLSL from the
checked scene (which, for the shadertoy target, includes the analysis it runs itself).
:func:`check_time_bench` times what ``sdflang check`` does (parse, check, analysis) on files
of let bindings of a given size, and :func:`limit_times` how long the size limits take to
answer. Every figure is the best of ``repeat`` runs of the wall clock
(``time.perf_counter``), with the process's CPU time beside it: on a shared machine the wall
clock also counts the time other processes held the CPU.
"""

from __future__ import annotations

import importlib
import math
import time
from dataclasses import dataclass
from typing import Callable, Iterable, Optional

NODE_COUNTS = (10, 100, 1000, 10000, 20000)
CHECK_SIZES_MB = (0.05, 0.5, 1.0, 2.0, 5.0)


def grid_primitives(count: int) -> list[str]:
    """``count`` small translated primitives (spheres, boxes, tori in turn) on a grid facing the
    camera, one ``translate(...)`` call per line (also the scenes of ``bench --scene-size``)."""
    side = max(1, math.ceil(math.sqrt(count)))
    spacing = 0.8 / side
    radius = 0.35 * spacing
    shapes = []
    for index in range(count):
        x = -0.4 + spacing * (index % side + 0.5)
        y = -0.4 + spacing * (index // side + 0.5)
        kind = index % 3
        shape = (f"sphere({radius:.5f})" if kind == 0 else f"box({radius * 0.8:.5f})" if kind == 1
                 else f"torus({radius * 0.7:.5f}, {radius * 0.3:.5f})")
        shapes.append(f"    translate({shape}, ({x:.5f}, {y:.5f}, 0.5))")
    return shapes


def scene_of_nodes(nodes: int) -> str:
    """A union of (nodes - 2) / 2 translated primitives (spheres, boxes, tori) over the ground
    y = -0.5 (``plane(n, offset)`` is the half-space dot(p, n) < offset: the default eye at y = 0
    is above it)."""
    shapes = grid_primitives(max(1, (nodes - 2) // 2))
    return "union(\n    plane((0, 1, 0), -0.5),\n" + ",\n".join(shapes) + "\n)\n"


def lets_of_size(size_bytes: int) -> str:
    """A file of about ``size_bytes`` of let bindings, each using the one before, and a sphere."""
    lines = ["let a0 = 0.5"]
    total = len(lines[0]) + 1
    index = 0
    while total < size_bytes:
        index += 1
        line = f"let a{index} = a{index - 1} * 0.999 + 0.0005"
        lines.append(line)
        total += len(line) + 1
    lines.append(f"sphere(a{index})")
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Timed:
    wall_s: float  # the best run's
    cpu_s: float
    wall_max_s: float = math.nan  # the slowest run's: the spread of the runs is wall_max_s - wall_s

    def as_json(self) -> dict:
        return {"wall_s": self.wall_s, "cpu_s": self.cpu_s, "wall_max_s": self.wall_max_s}


def _best(run: Callable[[], object], repeat: int) -> tuple[Timed, object]:
    """The best wall and CPU time of ``repeat`` runs (and the slowest wall time), each with the
    cycle collector paused as ``sdflang.compile`` pauses it (:mod:`sdflang.gc_pause`), so that
    the stages add up."""
    from .gc_pause import collector_paused

    wall = cpu = math.inf
    slowest = 0.0
    result = None
    for _ in range(repeat):
        start_wall, start_cpu = time.perf_counter(), time.process_time()
        with collector_paused():
            result = run()
        took = time.perf_counter() - start_wall
        wall, slowest = min(wall, took), max(slowest, took)
        cpu = min(cpu, time.process_time() - start_cpu)
    return Timed(wall, cpu, slowest), result


def other_running_processes() -> Optional[int]:
    """How many other processes were running (or ready to run) on the machine just now: the
    count in ``/proc/loadavg`` less this one; None where there is no such file."""
    try:
        running = open("/proc/loadavg", encoding="ascii").read().split()[3].split("/")[0]
    except (OSError, IndexError):
        return None
    return max(int(running) - 1, 0)


@dataclass(frozen=True)
class CompileTimeRow:
    nodes: int
    text_bytes: int
    glsl_bytes: int
    total: Timed  # sdflang.compile(text): text -> GLSL
    parse: Timed
    check: Timed
    analysis: Timed
    generate: Timed  # checked scene -> GLSL (the target's own analysis included)
    # Other processes running when the row was measured (before and after it; None: unknown).
    others_running: tuple[Optional[int], Optional[int]] = (None, None)

    def as_json(self) -> dict:
        return {"nodes": self.nodes, "text_bytes": self.text_bytes, "glsl_bytes": self.glsl_bytes,
                **{name: getattr(self, name).as_json() for name in ("total", "parse", "check", "analysis", "generate")},
                "others_running": list(self.others_running)}


def _stages():
    # sdflang.parse and sdflang.compile are also the package's functions: import the modules.
    return tuple(importlib.import_module(f"sdflang.{name}") for name in ("parse", "check", "analysis", "compiler"))


def compile_time_bench(node_counts: Iterable[int] = NODE_COUNTS, target: str = "shadertoy",
                       repeat: int = 3) -> list[CompileTimeRow]:
    from .scene import walk
    from .source import SourceFile

    parse, check, analysis, compiler = _stages()
    compiler.compile("sphere(0.2)", target=target)  # imports, grammar tables, templates
    rows = []
    for nodes in node_counts:
        text = scene_of_nodes(nodes)
        source = SourceFile(text, f"<{nodes} nodes>")
        before = other_running_processes()
        with compiler.deep_recursion():
            total, result = _best(lambda: compiler.compile_source(source, target), repeat)
            parse_time, module = _best(lambda: parse.parse_source(source), repeat)
            check_time, scene = _best(lambda: check.check(module), repeat)
            analysis_time, _ = _best(lambda: analysis.analyse(scene), repeat)
            generate_time, _ = _best(lambda: compiler.compile_scene(scene, target), repeat)
        counted = sum(1 for _ in walk(scene.root))
        rows.append(CompileTimeRow(counted, len(text.encode()), len(result.glsl.encode()), total, parse_time,
                                   check_time, analysis_time, generate_time, (before, other_running_processes())))
    return rows


@dataclass(frozen=True)
class CheckTimeRow:
    text_bytes: int
    lets: int
    check: Timed  # parse + check + analysis, what `sdflang check` does

    def as_json(self) -> dict:
        return {"text_bytes": self.text_bytes, "lets": self.lets, "check": self.check.as_json()}


def check_time_bench(sizes_mb: Iterable[float] = CHECK_SIZES_MB, repeat: int = 1) -> list[CheckTimeRow]:
    from .source import SourceFile

    parse, check, analysis, compiler = _stages()
    rows = []
    for size in sizes_mb:
        text = lets_of_size(int(size * 1_000_000))
        source = SourceFile(text, f"<{size:g} MB>")
        timed, _ = _best(lambda: analysis.analyse(compiler.front_end(source)), repeat)
        rows.append(CheckTimeRow(len(text.encode()), text.count("\nlet ") + 1, timed))
    return rows


def limit_times(repeat: int = 1) -> dict[str, Timed]:
    """How long the compiler takes to answer inputs at its limits (each answer is an error)."""
    from .check import MAX_EXPANDED_SIZE
    from .diagnostics import CompileError
    from .source import SourceFile

    _, _, _, compiler = _stages()
    cases = {
        # Each sphere is two nodes (the shape and its radius), the union one more.
        "just over the size limit": "union(\n" + ",\n".join("sphere(0.01)" for _ in range(MAX_EXPANDED_SIZE // 2)) + "\n)\n",
        "5 MB block comment": "/*" + "x * y /\n" * 625_000 + "*/ sphere(0.2)\n",
    }
    times = {}
    for name, text in cases.items():
        def run(text=text):
            try:
                compiler.compile_source(SourceFile(text, "<limit>"), "sdf")
            except CompileError as error:
                return error
            return None
        times[name], _ = _best(run, repeat)
    return times


def others_text(others: tuple[Optional[int], Optional[int]]) -> str:
    """Other running processes before and after a measurement, as a table shows them."""
    known = [str(n) for n in others if n is not None]
    return "/".join(known) if known else "?"


def format_compile_table(rows: list[CompileTimeRow], target: str) -> str:
    header = ["nodes", "total", "slowest", "parse", "check", "analysis", "GLSL+analysis", "us/node", "others"]
    table = []
    for row in rows:
        cells = [str(row.nodes), f"{row.total.wall_s:.4f} ({row.total.cpu_s:.4f})", f"{row.total.wall_max_s:.4f}"]
        cells += [f"{t.wall_s:.4f} ({t.cpu_s:.4f})" for t in (row.parse, row.check, row.analysis, row.generate)]
        table.append(cells + [f"{row.total.wall_s / row.nodes * 1e6:.1f}", others_text(row.others_running)])
    widths = [max(len(header[i]), *(len(r[i]) for r in table)) for i in range(len(header))]
    lines = [f"compile time against scene size ({target} target; best of the runs, and the slowest total; wall clock s, "
             "CPU s in brackets; others: other processes running before/after the row)",
             "  ".join(h.rjust(w) for h, w in zip(header, widths))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in table]
    return "\n".join(lines) + "\n"


def format_check_table(rows: list[CheckTimeRow], limits: dict[str, Timed]) -> str:
    lines = ["check time against file size (lets; parse + check + analysis; wall clock s, CPU s in brackets)",
             "bytes       lets     check                 us/KB"]
    for row in rows:
        lines.append(f"{row.text_bytes:>9}  {row.lets:>7}  {row.check.wall_s:8.3f} ({row.check.cpu_s:.3f})  "
                     f"{row.check.wall_s / row.text_bytes * 1e9:8.1f}")
    for name, timed in limits.items():
        lines.append(f"{name}: answered in {timed.wall_s:.3f} s ({timed.cpu_s:.3f} s CPU)")
    return "\n".join(lines) + "\n"
