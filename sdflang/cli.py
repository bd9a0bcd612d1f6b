"""The command line: ``sdflang compile``, ``sdflang check``, ``sdflang bench``, ``sdflang render``,
``sdflang fmt``, ``sdflang watch``, ``sdflang lsp``, ``sdflang mesh``, ``sdflang --version``.

A thin layer over the library seam (:mod:`sdflang.library`): it reads the files, prints
the diagnostics, writes the outputs (:mod:`sdflang.output_files`) and chooses the exit status.

Exit status: 0 on success, 1 for bad input (diagnostics on stderr), 2 for bad usage,
3 for sdflang's own bugs: it generated invalid GLSL (``compile --validate`` finds it, or
the GL driver of ``render`` rejects it), or an internal error (reported in one line;
SDFLANG_TRACEBACK=1 shows the traceback).
No input, however broken, produces a Python traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
from typing import Optional, Sequence

from . import gl, library, validate
from .compiler import DEFAULT_TARGET, TARGETS
from .params import unknown_names
from .diagnostics import CompileError, Diagnostic
from .output_files import write_file
from .quality import PRESETS
from .source import SourceFile
from .version import __version__
from .views import VIEWS

EXAMPLES = """examples:
  sdflang compile scene.sdf                 print the shader for the scene
  sdflang compile scene.sdf -o scene.glsl   write it to a file (atomically)
  sdflang compile --target sdf scene.sdf    only float sceneSDF(vec3 p), for your own renderer
  echo 'sphere(0.2)' | sdflang compile -    read the scene from standard input
  sdflang compile --validate scene.sdf      also check the GLSL with glslangValidator
  sdflang check scene.sdf --json            diagnostics as JSON
  sdflang bench scene.sdf --plot cost.png   time against error over marcher settings
  sdflang bench scene.sdf --sweep steps=32,64,128 --sweep epsilon=1e-3,1e-4 --json out.json
  sdflang render scene.sdf -o scene.png --size 320x180 --time 1.5
  sdflang fmt scenes/*.sdf                  rewrite the files in the canonical layout
  sdflang fmt --check scenes/*.sdf          name the files fmt would change (exit 1 if any)
  sdflang lsp                               the language server, on standard input and output
  sdflang mesh scene.sdf -o scene.stl --resolution 256   a watertight mesh (also .obj, .ply; .svg in 2D)
"""

EXIT_STATUS = """exit status:
  0  success (warnings do not fail)
  1  bad input: the scene has errors, reported as FILE:LINE:COL: error: MESSAGE
  2  bad usage: unknown option or target, unreadable scene, unwritable output,
     or a missing system piece (no EGL driver for render and bench)
  3  a bug in sdflang (invalid GLSL found by --validate or render, or an internal error)
"""


INTERNAL_ERROR_STATUS = 3  # sdflang's own bug, as for invalid GLSL found by --validate


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse exits 2 with usage; keep that, without a traceback
        self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog}: error: {message}\n")


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="sdflang",
        description="Compile scenes of signed distance functions (.sdf files) to GLSL for Shadertoy.",
        epilog=EXAMPLES + "\n" + EXIT_STATUS,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"sdflang {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    compile_parser = commands.add_parser("compile", help="compile a scene to GLSL", epilog=EXAMPLES,
                                         formatter_class=argparse.RawDescriptionHelpFormatter)
    compile_parser.add_argument("scene", help="the .sdf file, or - for standard input")
    compile_parser.add_argument("-o", "--output", help="write the GLSL here instead of standard output")
    compile_parser.add_argument("--target", default=DEFAULT_TARGET, choices=sorted(TARGETS),
                                help=f"what to generate (default: {DEFAULT_TARGET})")
    compile_parser.add_argument("--quality", choices=sorted(PRESETS),
                                help="marcher steps and epsilon, where the scene states none (stated ones win): " + "; ".join(
                                    f"{name} {p.steps} steps, epsilon {p.epsilon:g}" for name, p in PRESETS.items()))
    compile_parser.add_argument("--view", choices=VIEWS,
                                help="add the debug views (#define SDF_VIEW n selects one; this one by default)")
    compile_parser.add_argument("--validate", action="store_true",
                                help="check the generated GLSL with glslangValidator (GLSL ES 3.00, linked) "
                                     "before writing it; exit 3 if sdflang generated invalid GLSL")

    check_parser = commands.add_parser("check", help="parse and check a scene, print its diagnostics")
    check_parser.add_argument("scene", help="the .sdf file, or - for standard input")
    check_parser.add_argument("--json", action="store_true", help="print a machine-readable report")

    bench_parser = commands.add_parser(
        "bench", help="measure time and error of a scene under a grid of marcher settings",
        description="Render the scene under marcher settings, measure time per frame (GL timer queries on a GPU, "
                    "the wall clock on a CPU rasterizer), iterations per pixel and the error against a strict "
                    "reference render; recommend the cheapest setting within the error budget.")
    bench_parser.add_argument("scene", nargs="?", help="the .sdf file (optional with --scene-size)")
    bench_parser.add_argument("--size", type=_size, default=(320, 180), metavar="WxH",
                              help="framebuffer size (default 320x180)")
    bench_parser.add_argument("--frames", type=_positive, default=10, metavar="N", help="timed frames (default 10)")
    bench_parser.add_argument("--warmup", type=_positive, default=3, metavar="N", help="warm-up frames (default 3)")
    bench_parser.add_argument("--sweep", action="append", default=[], metavar="NAME=V1,V2,...",
                              help="vary a setting (repeat for a grid); without it, the default sweep")
    bench_parser.add_argument("--budget", metavar="KEY=V,...",
                              help="error budget for the recommendation; keys hit, depth, depth_max, normal, rmse "
                                   "(default hit=0.01,normal=1,rmse=0.05)")
    bench_parser.add_argument("--clock", choices=("auto", "gl-timer-query", "wall"), default="auto",
                              help="timer queries on a GPU, wall clock on llvmpipe (default: auto)")
    bench_parser.add_argument("--json", metavar="OUT.json", help="write the results as JSON (- for standard output)")
    bench_parser.add_argument("--plot", metavar="OUT.png", help="plot time against error with the Pareto front")
    bench_parser.add_argument("--scene-size", metavar="N1,N2,...",
                              help="also measure generated scenes of N primitives (e.g. 1,10,100,1000)")
    bench_parser.add_argument("--quiet", action="store_true", help="no progress bar")
    bench_parser.add_argument("--param", action="append", default=[], type=_param, metavar="NAME=VALUE",
                              help="a value in its range for the scene's param NAME (repeatable)")
    bench_parser.add_argument("--compile-time", nargs="?", const="10,100,1000,10000,20000", metavar="N1,N2,...",
                              help="measure the compiler alone on generated scenes of N nodes, per stage "
                                   "(default 10,100,1000,10000,20000; no GL)")
    bench_parser.add_argument("--check-time", nargs="?", const="0.05,0.5,1,2,5", metavar="MB1,MB2,...",
                              help="measure `check` on files of let bindings of these sizes in MB, and the "
                                   "time to answer inputs at the size limits (default 0.05,0.5,1,2,5; no GL)")
    bench_parser.add_argument("--repeat", type=_positive, default=3, metavar="N",
                              help="runs of each --compile-time measurement, the best one kept (default 3)")

    fmt_parser = commands.add_parser(
        "fmt", help="rewrite scene files in the canonical layout (comments kept)",
        description="Rewrite each file in the canonical layout of sdflang.fmt: a statement per line, one "
                    "space around operators, calls longer than 100 columns one argument per line, comments "
                    "kept. A file with syntax errors is reported and no file is written. - reads standard "
                    "input and writes the result to standard output.")
    fmt_parser.add_argument("scene", nargs="+", metavar="SCENE", help="the .sdf files, or - for standard input")
    fmt_parser.add_argument("--check", action="store_true",
                            help="write nothing; print the names of the files that fmt would change, exit 1 if any")

    commands.add_parser(
        "lsp", help="run the language server (Language Server Protocol, on standard input and output)",
        description="The sdflang language server for editors: diagnostics, hover with exactness and Lipschitz "
                    "bounds, completion, signature help, definitions, references, symbols and formatting. "
                    "It speaks JSON-RPC on standard input and output; editors start it (see docs/editors.md).")
    mesh_parser = commands.add_parser(
        "mesh", help="write a watertight mesh (STL, OBJ, PLY) of a 3D scene, or an SVG outline of a 2D one",
        description="Sample the scene's float64 field on a grid, skipping the cells the analysis proves empty "
                    "(its Lipschitz bound holds for twists and deforms too), and triangulate it by dual "
                    "contouring or marching cubes (marching squares for a 2D scene's SVG outline). The format follows -o's extension.")
    mesh_parser.add_argument("scene", help="the .sdf file, or - for standard input")
    mesh_parser.add_argument("-o", "--output", required=True, help="OUT.stl, OUT.obj, OUT.ply (3D) or OUT.svg (2D)")
    size = mesh_parser.add_mutually_exclusive_group()
    size.add_argument("--resolution", type=_positive, metavar="N",
                      help="voxels along the longest side of the bounds (default 128)")
    size.add_argument("--voxel", type=float, metavar="SIZE", help="the voxel's side, in scene units")
    mesh_parser.add_argument("--bounds", default="auto", metavar="auto|x0,y0,z0,x1,y1,z1",
                             help="the region to mesh (default auto: the analysis's bounding box); "
                                  "write --bounds=-1,-1,-1,1,1,1 when a number starts with a minus")
    mesh_parser.add_argument("--method", choices=("mc", "dc"), default=None,
                             help="dc (the default): dual contouring, which keeps sharp edges and corners; "
                                  "mc: marching cubes, about 3x faster (docs/mesh.md measures both)")
    mesh_parser.add_argument("--evaluator", choices=("numpy", "gl", "auto"), default=None,
                             help="what samples the field: numpy (the default: the float64 reference), gl (the "
                                  "sdf target's GLSL, float32), auto (gl where a driver is found)")
    mesh_parser.add_argument("--time", default=0.0, type=_seconds, help="the time at which to mesh (default 0)")
    mesh_parser.add_argument("--param", action="append", default=[], type=_param, metavar="NAME=VALUE",
                             help="a value in its range for the scene's param NAME (repeatable)")
    mesh_parser.add_argument("--quiet", action="store_true", help="no progress bar and no summary line")

    render_parser = commands.add_parser("render", help="render a scene to a PNG headlessly (moderngl, EGL)",
                                        description="Render the shadertoy target as Shadertoy would draw it. "
                                        "Channels without an image get the default textures of "
                                        "sdflang.render.default_texture.")
    render_parser.add_argument("scene", help="the .sdf file, or - for standard input")
    render_parser.add_argument("-o", "--output", help="the PNG to write (atomically; -: standard output); with --duration, the "
                               "animation: out.gif, out.mp4 (needs imageio-ffmpeg) or frames/%%04d.png")
    render_parser.add_argument("--view", default="color", choices=VIEWS,
                               help="what to draw: the colour, or a debug view (steps: a heat map with a legend; "
                                    "lipschitz: |gradient| of the field, above 1 it overestimates)")
    render_parser.add_argument("--raw", metavar="OUT.npy",
                               help="also write the view's raw float values, (H, W, 4) float32 (see sdflang.views; "
                                    "-: standard output)")
    render_parser.add_argument("--quality", choices=sorted(PRESETS), help="a marcher preset (see compile --quality)")
    render_parser.add_argument("--size", default="640x360", type=_size, help="WIDTHxHEIGHT in pixels (default 640x360)")
    render_parser.add_argument("--time", default=0.0, type=_seconds,
                               help="iTime in seconds (default 0); with --duration, the first frame's")
    render_parser.add_argument("--duration", type=float, metavar="S",
                               help="render an animation of S seconds into -o (GIF, MP4 or numbered PNGs)")
    render_parser.add_argument("--fps", type=float, default=24.0, metavar="F",
                               help="frames per second of --duration (default 24)")
    render_parser.add_argument("--quiet", action="store_true", help="no progress bar for --duration")
    render_parser.add_argument("--mouse", default=None, type=_mouse, help="iMouse.xy in pixels, X,Y (orbit cameras)")
    render_parser.add_argument("--param", action="append", default=[], type=_param, metavar="NAME=VALUE",
                               help="a value in its range for the scene's param NAME (repeatable)")
    for channel in range(4):
        render_parser.add_argument(f"--channel{channel}", metavar="IMAGE", help=f"the image bound to iChannel{channel}")

    watch_parser = commands.add_parser("watch", help="a live preview in the browser, redrawn on every save",
                                       description="Serve the scene to a browser page that draws it in WebGL2 as "
                                       "Shadertoy does and redraws it on every save; errors show over the last "
                                       "good picture, and params get sliders.")
    watch_parser.add_argument("scene", help="the .sdf file")
    watch_parser.add_argument("--port", type=_port, default=8765, help="the port (default 8765; 0: any free one)")
    watch_parser.add_argument("--host", default="127.0.0.1",
                              help="the address to listen on (default 127.0.0.1: this machine only)")
    watch_parser.add_argument("--no-open", action="store_true", help="do not open a browser")
    return parser


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a port is a number from 0 to 65535, not {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"a port is a number from 0 to 65535, not {value}")
    return value


def _size(text: str) -> tuple[int, int]:
    width, x, height = text.lower().partition("x")
    try:
        size = (int(width), int(height))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, e.g. 320x180, not {text!r}") from None
    if not x or min(size) < 1 or max(size) > 16384:
        raise argparse.ArgumentTypeError(f"expected WxH with sides from 1 to 16384, not {text!r}")
    return size


def _seconds(text: str) -> float:
    """A --time: a finite number of seconds (nan or inf would reach iTime and blank the picture)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number of seconds, not {text!r}")
    return value


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive whole number, not {text!r}")
    return value


def _param(text: str) -> tuple[str, float]:
    from .params import parse_assignment

    try:
        return parse_assignment(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _param_values(pairs) -> dict:
    """``--param`` options as name -> value; a name given twice is bad usage."""
    values: dict = {}
    for name, value in pairs:
        if name in values:
            raise _UsageError(f"--param {name} is given twice")
        values[name] = value
    return values


def _mouse(text: str) -> tuple[float, float, float, float]:
    try:
        x, y = (float(p) for p in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y in pixels, e.g. 100,50, not {text!r}") from None
    return (x, y, x, y)


def _scene_text(path: str) -> library.SceneText:
    """The scene at ``path`` (``-``: standard input); unreadable files are bad usage (exit 2)."""
    if path == "-":
        return library.SceneText.from_bytes(sys.stdin.buffer.read(), "<stdin>")
    try:
        return library.read_scene(path)
    except OSError as error:
        raise _UsageError(f"cannot read {path}: {error.strerror or error}") from None


def print_diagnostics(diagnostics: Sequence[Diagnostic], source: SourceFile, stream=None) -> None:
    stream = stream or sys.stderr
    for diagnostic in library.in_order(diagnostics):
        print(diagnostic.format(source), file=stream)


class _OutputError(Exception):
    """Writing an output failed (exit 2); ``quiet`` when the reader of standard output left."""

    def __init__(self, message: str, quiet: bool = False):
        super().__init__(message)
        self.quiet = quiet


def _write_stdout(data) -> None:
    """Write text (or bytes: a PNG, an array) to standard output and flush, so that a failure (a
    full disk, a closed pipe) is reported here, as bad usage, and not when Python exits."""
    try:
        if isinstance(data, bytes):
            sys.stdout.flush()
            sys.stdout.buffer.write(data)
            sys.stdout.buffer.flush()
        else:
            sys.stdout.write(data)
            sys.stdout.flush()
    except OSError as error:
        _silence_stdout()
        if isinstance(error, BrokenPipeError):
            raise _OutputError("standard output was closed by its reader", quiet=True) from None
        raise _OutputError(f"cannot write to standard output: {error.strerror or error}") from None


def _silence_stdout() -> None:
    """Point standard output at /dev/null, so that Python's flush at exit has nothing to fail on."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def _write_output(path: str, data) -> None:
    """Write an output file by the rule of :mod:`sdflang.output_files` (``-``: standard output);
    failures exit 2."""
    if path == "-":
        _write_stdout(data)
        return
    try:
        write_file(path, data)
    except OSError as error:
        raise _OutputError(f"cannot write {path}: {error.strerror or error}") from None


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _one_file(a: str, b: str) -> bool:
    """Whether two paths name one file: the same file where both exist, else the same resolved path."""
    return _same_file(a, b) or os.path.realpath(a) == os.path.realpath(b)


def _refuse_clashing_outputs(scene: Optional[str], outputs: Sequence[tuple[str, Optional[str]]]) -> None:
    """Bad usage, before any work: an empty output name (`-o "$OUT"` with OUT unset), an output that is
    the scene file, or two outputs that are one file (the second would replace the first). "-"
    (standard input or output) is no file."""
    for option, path in outputs:
        if path == "":
            raise _UsageError(f"{option} needs a file name, not an empty one")
    given = [(option, path) for option, path in outputs if path and path != "-"]
    for option, path in given:
        if scene and scene != "-" and _same_file(scene, path):
            raise _UsageError(f"{option} {path} would overwrite the scene file itself")
    for i, (option, path) in enumerate(given):
        for other_option, other in given[i + 1:]:
            if _one_file(path, other):
                raise _UsageError(f"{option} {path} and {other_option} {other} are the same file: "
                                  "give each output its own name")


def _compile_reporting(scene_text: str, **options):
    """Compile the scene text and print its diagnostics (warnings too) on stderr: the result."""
    result = library.compile_scene_text(scene_text, **options)
    for line in result.formatted():
        print(line, file=sys.stderr)
    return result


def _command_compile(args) -> int:
    _refuse_clashing_outputs(args.scene, [("-o", args.output)])
    scene_text = _scene_text(args.scene)
    try:
        result = _compile_reporting(scene_text, target=args.target, quality=args.quality, view=args.view,
                                    validate=args.validate)
    except validate.ValidatorMissing as error:
        raise _UsageError(f"--validate: {error}") from None
    if not result.ok:
        return 1
    if result.internal_errors:
        print_diagnostics(result.internal_errors, result.source)
        return 3
    if args.output:
        _write_output(args.output, result.glsl)
    else:
        _write_stdout(result.glsl)
    return 0


def _command_check(args) -> int:
    report = library.check_scene_text(_scene_text(args.scene))
    if args.json:
        _write_stdout(json.dumps(report.to_json(), indent=2) + "\n")
    else:
        for line in report.formatted():
            print(line, file=sys.stderr)
    return 0 if report.ok else 1


def _command_fmt(args) -> int:
    results = []
    seen = set()
    for path in args.scene:
        key = path if path == "-" else os.path.realpath(path)
        if key in seen:
            continue
        seen.add(key)
        results.append((path, library.format_scene_text(_scene_text(path))))
    failed = [(path, result) for path, result in results if not result.ok]
    for _, result in failed:
        print_diagnostics(result.diagnostics, result.source)
    if failed:
        return 1  # no file is written when one has errors
    changed = [path for path, result in results if result.changed]
    if args.check:
        if changed:
            _write_stdout("".join(f"{'<stdin>' if path == '-' else path}\n" for path in changed))
        return 1 if changed else 0
    for path, result in results:
        if path == "-":
            _write_stdout(result.text)
        elif result.changed:
            _write_output(path, result.text)
    return 0


def _command_lsp(args) -> int:
    try:
        from . import lsp
    except ModuleNotFoundError as error:
        if (error.name or "").split(".")[0] not in ("pygls", "lsprotocol", "cattrs", "attrs"):
            raise
        raise _UsageError(f"sdflang lsp needs the pygls package (no module {error.name!r}): "
                          "pip install pygls, or reinstall sdflang") from None
    lsp.serve_stdio()
    return 0


def _check_writable_folder(option: str, path: str) -> None:
    """A usage error now if ``path`` cannot be written later (its folder is missing or read-only)."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise _UsageError(f"{option} {path}: the folder {os.path.dirname(path) or '.'} does not exist")
    if not os.access(folder, os.W_OK):
        raise _UsageError(f"{option} {path}: the folder {os.path.dirname(path) or '.'} is not writable")


def _command_bench(args) -> int:
    _refuse_clashing_outputs(args.scene, [("--json", args.json), ("--plot", args.plot)])
    if args.plot == "-":
        raise _UsageError("--plot - : the plot is a PNG file; give it a file name (standard output carries the table)")
    # Measure the driver's compiler, not its cache (set before the GL context exists).
    os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
    os.environ.setdefault("__GL_SHADER_DISK_CACHE", "0")
    compiler_document = _compiler_bench(args) if args.compile_time or args.check_time else {}
    if compiler_document and args.scene is None and not args.scene_size:
        if args.json:
            _write_bench_json(compiler_document, args.json)
        return 0
    from . import bench
    from .gl import GLError, renderer_name

    if args.scene is None and not args.scene_size:
        raise _UsageError("bench needs a scene file, --scene-size, --compile-time or --check-time")
    params = _param_values(args.param)
    if params and args.scene is None:
        raise _UsageError("--param gives values to a scene file's params: bench needs a scene file with it")
    backend = bench.default_backend(params)
    try:
        sweep = bench.parse_sweep(args.sweep, backend)
        budget = bench.parse_budget(args.budget) if args.budget else None
        counts = [int(n) for n in args.scene_size.split(",")] if args.scene_size else []
    except ValueError as error:
        raise _UsageError(str(error)) from None
    if any(n < 1 for n in counts):
        raise _UsageError("--scene-size takes positive counts of primitives")
    if args.plot:
        try:
            bench.check_plotting()  # before the bench's minutes of work, not after
        except ImportError as error:
            raise _UsageError(str(error)) from None
    for option, path in (("--json", args.json), ("--plot", args.plot)):
        if path and path != "-":
            _check_writable_folder(option, path)
    document = dict(compiler_document)
    source = SourceFile("", "<input>")
    try:
        if args.scene is not None:
            report = library.check_scene_text(_scene_text(args.scene))
            if not report.ok:
                for line in report.formatted():
                    print(line, file=sys.stderr)
                return 1
            unknown = unknown_names(params, report.scene.params)
            if unknown is not None:
                raise _UsageError(unknown)
            source = report.source
            settings = (bench.grid(backend.default_setting(source), sweep) if sweep
                        else bench.default_sweep(backend, source))
            result = bench.run_bench(source, settings, size=args.size, frames=args.frames, warmup=args.warmup,
                                     backend=backend, budget=budget, clock=args.clock, progress=not args.quiet)
            _write_stdout(bench.format_table(result) + ("\n" if counts else ""))
            document = {**document, **result.as_json()}
            if args.plot:
                try:
                    bench.plot(result, args.plot)
                except OSError as error:
                    raise _OutputError(f"cannot write {args.plot}: {error.strerror or error}") from None
        if counts:
            rows = bench.scene_size_bench(counts, size=args.size, frames=args.frames, warmup=args.warmup,
                                          backend=backend, clock=args.clock, progress=not args.quiet)
            _write_stdout(bench.format_size_table(rows, renderer_name()))
            document.setdefault("schema", bench.SCHEMA)
            document.setdefault("device", renderer_name())
            document["scene_size"] = [row.as_json() for row in rows]
    except CompileError as error:
        print_diagnostics(error.diagnostics, source)
        return 1
    except (GLError, ValueError) as error:
        print(f"sdflang: error: {error}", file=sys.stderr)
        return 1
    if args.json:
        _write_bench_json(document, args.json)
    return 0


def _compiler_bench(args) -> dict:
    """--compile-time and --check-time: the compiler's own time (sdflang.compile_bench), printed;
    the JSON document of the results."""
    from . import compile_bench

    try:
        counts = [int(n) for n in args.compile_time.split(",")] if args.compile_time else []
        sizes = [float(n) for n in args.check_time.split(",")] if args.check_time else []
    except ValueError:
        raise _UsageError("--compile-time takes counts of nodes, --check-time sizes in MB (N1,N2,...)") from None
    if any(n < 4 for n in counts) or any(not 0 < mb <= 100 for mb in sizes):
        raise _UsageError("--compile-time takes node counts >= 4, --check-time sizes in (0, 100] MB")
    import platform

    document: dict = {"schema": "sdflang-compile-bench/1",
                      "machine": {"cpus": os.cpu_count(), "python": platform.python_version()}}
    if counts:
        rows = compile_bench.compile_time_bench(counts, repeat=args.repeat)
        _write_stdout(compile_bench.format_compile_table(rows, "shadertoy"))
        document["compile_time"] = [row.as_json() for row in rows]
    if sizes:
        rows = compile_bench.check_time_bench(sizes)
        limits = compile_bench.limit_times()
        _write_stdout(compile_bench.format_check_table(rows, limits))
        document["check_time"] = [row.as_json() for row in rows]
        document["limits"] = {name: timed.as_json() for name, timed in limits.items()}
    return document


def _write_bench_json(document: dict, path: str) -> None:
    from . import bench

    if path == "-":
        _write_stdout(bench.json_text(document))
    else:
        _write_output(path, bench.json_text(document))


def _command_render(args) -> int:
    _refuse_clashing_outputs(args.scene, [("-o", args.output), ("--raw", args.raw)])
    from . import render

    channels = []
    for channel in range(4):
        path = getattr(args, f"channel{channel}")
        if path is None:
            channels.append(None)
            continue
        try:
            channels.append(render.load_image(path))
        except (OSError, ValueError) as error:
            raise _UsageError(f"cannot read the image {path} for iChannel{channel}: {error}") from None
    scene_text = _scene_text(args.scene)
    if args.duration is not None:
        return _render_animation(args, scene_text, channels)
    if args.output is None and args.raw is None:
        raise _UsageError("render needs -o OUT.png, --raw OUT.npy or both")
    _refuse_misnamed_frame_outputs(args.output, args.raw)
    view = None if args.view == "color" and args.raw is None else args.view
    result = _compile_reporting(scene_text, target="shadertoy", quality=args.quality, view=view,
                                params=_param_values(args.param))
    if not result.ok:
        return 1
    compiled = result.compiled
    inputs = dict(size=args.size, time=args.time, channels=channels, mouse=args.mouse or (0.0, 0.0, 0.0, 0.0))
    with _driver_failures(result.source):
        pixels = render.render_result(compiled, **inputs) if args.output else None
        raw = render.render_result(compiled, raw=True, **inputs) if args.raw else None
    if pixels is not None:
        if args.view == "steps":
            from .views import add_steps_labels

            pixels = add_steps_labels(pixels, compiled.plan.steps or compiled.scene.settings.marcher.steps)
        _write_output(args.output, render.png_bytes(pixels))
    if raw is not None:
        _write_output(args.raw, render.npy_bytes(raw))
    return 0


def _refuse_misnamed_frame_outputs(output: Optional[str], raw: Optional[str]) -> None:
    """Bad usage, before anything is rendered: one frame is written as a PNG (``-o``) and as a
    NumPy array (``--raw``), so a name of another kind (``shot.jpg``, ``anim.gif`` without
    ``--duration``) would get bytes its name does not promise. ``-`` is standard output, once."""
    if output == "-" and raw == "-":
        raise _UsageError("-o - and --raw - would both write to standard output: give one of them a file name")
    if output and output != "-":
        from . import frame_export

        extension = os.path.splitext(output)[1].lower()
        if extension in (".gif", ".mp4") or frame_export.is_numbered(output):
            raise _UsageError(f"-o {output} is an animation's name: add --duration S (and --fps F), "
                              "or name a PNG for one frame")
        if extension not in ("", ".png"):
            raise _UsageError(f"-o {output}: render writes one frame as a PNG image; name it .png")
    if raw and raw != "-" and os.path.splitext(raw)[1].lower() not in ("", ".npy"):
        raise _UsageError(f"--raw {raw}: the raw values are written as a NumPy array; name it .npy")


def _mesh_method_name(dim: int, method: str) -> str:
    if dim == 2:
        return "marching squares"
    return "dual contouring" if method == "dc" else "marching cubes"


def _command_mesh(args) -> int:
    _refuse_clashing_outputs(args.scene, [("-o", args.output)])
    from . import mesh, mesh_files

    extension = os.path.splitext(args.output)[1].lower()
    if extension not in mesh_files.WRITERS:
        raise _UsageError(f"-o {args.output}: mesh writes .stl, .obj, .ply (3D scenes) or .svg (2D outlines)")
    _check_writable_folder("-o", args.output)  # (-o - has no extension, refused above: a mesh is a file)
    result = _compile_reporting(_scene_text(args.scene), target="sdf", params=_param_values(args.param))
    if not result.ok:
        return 1
    scene, analysis = result.compiled.scene, result.compiled.analysis
    wanted = mesh_files.MESH_FORMATS if scene.dim == 3 else mesh_files.OUTLINE_FORMATS
    if extension not in wanted:
        raise _UsageError(f"-o {args.output}: a {scene.dim}D scene meshes to "
                          + ("an STL, OBJ or PLY file" if scene.dim == 3
                             else "an SVG outline (extrude or revolve it for a 3D mesh)"))
    try:
        bounds = mesh.parse_bounds(args.bounds, scene.dim)
    except mesh.MeshRequestError as error:
        raise _UsageError(str(error)) from None
    if bounds is None and not analysis.bbox.is_bounded:
        part = mesh.unbounded_part(scene, analysis)
        span = part.span if part is not None else scene.root.span
        print_diagnostics([Diagnostic("error", mesh.unbounded_message(part or scene.root, scene.dim), span)],
                          result.source)
        return 1
    progress = None
    if not args.quiet and sys.stderr.isatty():
        from tqdm import tqdm

        progress = tqdm(desc="mesh", unit=" points", file=sys.stderr, leave=False)
    try:
        shape = mesh.mesh_scene(scene, analysis, bounds, args.resolution, args.voxel, args.time, progress,
                                method=args.method or mesh.DEFAULT_METHOD,
                                evaluator=args.evaluator or mesh.DEFAULT_EVALUATOR)
    except mesh.MeshRequestError as error:
        raise _UsageError(str(error)) from None
    finally:
        if progress is not None:
            progress.close()
    _write_output(args.output, mesh_files.WRITERS[extension](shape))
    if not (len(shape.faces) if scene.dim == 3 else len(shape.loops)):
        print(f"sdflang: warning: the mesh is empty: no grid point fell inside the shape (parts thinner than "
              f"the voxel, {shape.sampled.grid.voxel:.4g}, vanish); use a larger --resolution or a smaller "
              "--voxel", file=sys.stderr)
    if not args.quiet:
        sampled = shape.sampled
        made = (f"{len(shape.vertices)} vertices, {len(shape.faces)} triangles" if scene.dim == 3
                else f"{len(shape.loops)} closed outlines")
        print(f"sdflang: wrote {args.output}: {made}; grid {' x '.join(map(str, sampled.grid.shape))} points, "
              f"voxel {sampled.grid.voxel:.4g}; {100 * sampled.skipped_fraction:.1f} % of cells skipped "
              f"(field: {sampled.field}); {sampled.seconds:.2f} s sampling; "
              f"{_mesh_method_name(scene.dim, args.method or mesh.DEFAULT_METHOD)}",
              file=sys.stderr)
    return 0


def _render_animation(args, scene_text, channels) -> int:
    """``render --duration S --fps F -o OUT``: every frame, after everything that could make the
    export fail (the name, the encoder, the folder, the scene) has been checked."""
    from . import frame_export, render

    if args.raw is not None:
        raise _UsageError("--raw writes one frame's values; --duration writes an animation to -o")
    if args.output is None or args.output == "-":
        raise _UsageError("render --duration needs -o out.gif, out.mp4 or frames/%04d.png")
    try:
        animation = frame_export.animation(args.time, args.duration, args.fps)
        kind = frame_export.output_kind(args.output)
        frame_export.check_encoder(kind)
    except frame_export.ExportError as error:
        raise _UsageError(str(error)) from None
    first = frame_export.frame_path(args.output, 0) if kind == frame_export.PNG_SEQUENCE else args.output
    _check_writable_folder("-o", first)
    result = _compile_reporting(scene_text, target="shadertoy", quality=args.quality,
                                params=_param_values(args.param))
    if not result.ok:
        return 1
    compiled = result.compiled
    with _driver_failures(result.source):
        frames = render.render_frames(compiled, args.size, animation.times(), channels,
                                      mouse=args.mouse or (0.0, 0.0, 0.0, 0.0))
    from tqdm import tqdm

    shown = tqdm(frames, total=animation.count, desc="frames", unit="frame", file=sys.stderr, disable=args.quiet,
                 leave=False)
    try:
        frame_export.export(args.output, kind, shown, animation.fps, args.size, render.write_png)
    except OSError as error:
        raise _OutputError(f"cannot write {args.output}: {error.strerror or error}") from None
    finally:
        shown.close()
    return 0


class _Reported(Exception):
    """The diagnostics are printed: exit with ``status``."""

    def __init__(self, status: int):
        super().__init__(status)
        self.status = status


@contextlib.contextmanager
def _driver_failures(source: SourceFile):
    """Rendering, with the driver's failures said as the CLI says them: a shader the driver
    rejects is sdflang's bug (its diagnostics at the scene's lines, exit 3); any other GL failure
    (no context, a size the driver refuses) is the user's setup (exit 2)."""
    from .render import InternalCompilerError

    try:
        yield
    except InternalCompilerError as error:
        print_diagnostics(error.diagnostics, source)
        raise _Reported(INTERNAL_ERROR_STATUS) from None
    except gl.GLError as error:
        raise _UsageError(str(error)) from None


def _command_watch(args) -> int:
    from .watch import serve

    return serve(args.scene, host=args.host, port=args.port, open_browser=not args.no_open)


def main(argv: Optional[Sequence[str]] = None) -> int:
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 20000))
    parser = _build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    handlers = {"compile": _command_compile, "check": _command_check, "bench": _command_bench,
                "render": _command_render, "fmt": _command_fmt, "watch": _command_watch,
                "lsp": _command_lsp, "mesh": _command_mesh}
    try:
        return handlers[args.command](args)
    except (_UsageError, library.UsageError, gl.GLUnavailable) as error:  # bad usage, or a system piece missing
        print(f"sdflang: error: {error}", file=sys.stderr)
        return 2
    except _Reported as reported:
        return reported.status
    except _OutputError as error:
        # An output that cannot be written is the file's or the device's problem: exit 2. A
        # reader that went away (`sdflang compile s.sdf | head`) needs no message.
        if not error.quiet:
            print(f"sdflang: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except Exception as error:  # a bug in sdflang: say so in one line, not with a traceback
        if os.environ.get("SDFLANG_TRACEBACK"):
            raise
        print(
            f"sdflang: internal error: {type(error).__name__}: {error}\n"
            "This is a bug in sdflang, not in your scene; please report it with the scene file "
            "(set SDFLANG_TRACEBACK=1 to see where it happened).",
            file=sys.stderr,
        )
        return INTERNAL_ERROR_STATUS


if __name__ == "__main__":
    sys.exit(main())
