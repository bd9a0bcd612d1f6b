"""The command line: ``sdflang compile``, ``sdflang check``, ``sdflang bench``, ``sdflang render``,
``sdflang --version``.

Exit status: 0 on success, 1 for bad input (diagnostics on stderr), 2 for bad usage,
3 for sdflang's own bugs: it generated invalid GLSL (``compile --validate`` finds it, or
the GL driver of ``render`` rejects it), or an internal error (reported in one line;
SDFLANG_TRACEBACK=1 shows the traceback).
No input, however broken, produces a Python traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from typing import Optional, Sequence

from . import __version__, analysis, gl
from .compiler import DEFAULT_TARGET, TARGETS, analyse, compile_source
from .diagnostics import CompileError, Diagnostic
from .quality import PRESETS
from .views import VIEWS
from .source import SourceFile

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

    render_parser = commands.add_parser("render", help="render a scene to a PNG headlessly (moderngl, EGL)",
                                        description="Render the shadertoy target as Shadertoy would draw it. "
                                        "Channels without an image get the default textures of "
                                        "sdflang.render.default_texture.")
    render_parser.add_argument("scene", help="the .sdf file, or - for standard input")
    render_parser.add_argument("-o", "--output", help="the PNG to write (atomically)")
    render_parser.add_argument("--view", default="color", choices=VIEWS,
                               help="what to draw: the colour, or a debug view (steps: a heat map with a legend; "
                                    "lipschitz: |gradient| of the field, above 1 it overestimates)")
    render_parser.add_argument("--raw", metavar="OUT.npy",
                               help="also write the view's raw float values, (H, W, 4) float32 (see sdflang.views)")
    render_parser.add_argument("--quality", choices=sorted(PRESETS), help="a marcher preset (see compile --quality)")
    render_parser.add_argument("--size", default="640x360", type=_size, help="WIDTHxHEIGHT in pixels (default 640x360)")
    render_parser.add_argument("--time", default=0.0, type=float, help="iTime in seconds (default 0)")
    render_parser.add_argument("--mouse", default=None, type=_mouse, help="iMouse.xy in pixels, X,Y (orbit cameras)")
    for channel in range(4):
        render_parser.add_argument(f"--channel{channel}", metavar="IMAGE", help=f"the image bound to iChannel{channel}")
    return parser


def _size(text: str) -> tuple[int, int]:
    width, x, height = text.lower().partition("x")
    try:
        size = (int(width), int(height))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, e.g. 320x180, not {text!r}") from None
    if not x or min(size) < 1 or max(size) > 16384:
        raise argparse.ArgumentTypeError(f"expected WxH with sides from 1 to 16384, not {text!r}")
    return size


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive whole number, not {text!r}")
    return value


def _mouse(text: str) -> tuple[float, float, float, float]:
    try:
        x, y = (float(p) for p in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y in pixels, e.g. 100,50, not {text!r}") from None
    return (x, y, x, y)


def read_source(path: str) -> SourceFile:
    """The scene file's text; unreadable or non-UTF-8 files raise :class:`_UsageError` or decode loosely."""
    if path == "-":
        data = sys.stdin.buffer.read()
        name = "<stdin>"
    else:
        try:
            with open(path, "rb") as handle:
                data = handle.read()
        except OSError as error:
            raise _UsageError(f"cannot read {path}: {error.strerror}") from None
        name = path
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        column = error.start - (data.rfind(b"\n", 0, error.start) + 1) + 1
        from .source import Span

        text = data.decode("utf-8", errors="replace")
        message = f"the file is not valid UTF-8 text (byte 0x{data[error.start]:02x}); save it as UTF-8"
        raise CompileError([Diagnostic("error", message, Span.point(line, column))]) from _Decoded(text, name)
    if text.startswith("\ufeff"):
        text = text[1:]
    return SourceFile(text, name)


class _Decoded(Exception):
    def __init__(self, text: str, name: str):
        self.source = SourceFile(text, name)


def print_diagnostics(diagnostics: Sequence[Diagnostic], source: SourceFile, stream=None) -> None:
    stream = stream or sys.stderr
    for diagnostic in in_order(diagnostics):
        print(diagnostic.format(source), file=stream)


def in_order(diagnostics: Sequence[Diagnostic]) -> list[Diagnostic]:
    """Diagnostics in file order (errors before warnings at the same position)."""
    return sorted(diagnostics, key=lambda d: (d.span.line, d.span.column, d.severity != "error"))


def write_atomically(path: str, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder, then rename.

    Readers see the old file or the new one, never a half-written one. The new file gets
    the old one's permissions, or those of a newly created file (0666 less the umask)
    rather than the temporary file's 0600.
    """
    folder = os.path.dirname(os.path.abspath(path))
    try:
        mode = os.stat(path).st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    handle, temporary = tempfile.mkstemp(prefix=".sdflang-", dir=folder)
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as out:
            out.write(text)
        os.chmod(temporary, mode)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def _source_of(error: CompileError, fallback: Optional[SourceFile]) -> SourceFile:
    cause = error.__cause__
    if isinstance(cause, _Decoded):
        return cause.source
    return fallback or SourceFile("", "<input>")


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _command_compile(args) -> int:
    source = None
    if args.output and args.scene != "-" and _same_file(args.scene, args.output):
        raise _UsageError(f"-o {args.output} would overwrite the scene file itself")
    try:
        source = read_source(args.scene)
        if args.view is not None and args.target != "shadertoy":
            raise _UsageError("--view needs the shadertoy target")
        result = compile_source(source, target=args.target, view=args.view, quality=args.quality)
    except CompileError as error:
        print_diagnostics(error.diagnostics, _source_of(error, source))
        return 1
    print_diagnostics(result.diagnostics, source)
    if args.validate:
        status = _validate(result, source)
        if status:
            return status
    if args.output:
        try:
            write_atomically(args.output, result.glsl)
        except OSError as error:
            raise _UsageError(f"cannot write {args.output}: {error.strerror}") from None
    else:
        sys.stdout.write(result.glsl)
    return 0


def _validate(result, source: SourceFile) -> int:
    from . import validate

    try:
        validation = validate.validate_result(result)
    except validate.ValidatorMissing as error:
        raise _UsageError(f"--validate: {error}") from None
    if validation.ok:
        return 0
    print_diagnostics(validate.internal_diagnostics(validation.problems), source)
    return 3


def _command_check(args) -> int:
    source = None
    try:
        source = read_source(args.scene)
        scene = analyse(source)
        scene_analysis = analysis.analyse(scene)
        diagnostics = list(scene.diagnostics) + list(scene_analysis.diagnostics)
        status = 0
    except CompileError as error:
        source = _source_of(error, source)
        diagnostics = error.diagnostics
        scene = None
        scene_analysis = None
        status = 1
    if args.json:
        report = {
            "file": source.filename,
            "ok": status == 0,
            "dimension": scene.dim if scene else None,
            "diagnostics": [d.as_json() for d in in_order(diagnostics)],
        }
        # The exactness/Lipschitz analysis: exactness, lipschitz, step_factor, bbox, nodes.
        report.update(scene_analysis.to_json() if scene_analysis else
                      {"exactness": None, "lipschitz": None, "step_factor": None, "bbox": None, "nodes": []})
        print(json.dumps(report, indent=2))
    else:
        print_diagnostics(diagnostics, source)
    return status


def _check_writable_folder(option: str, path: str) -> None:
    """A usage error now if ``path`` cannot be written later (its folder is missing or read-only)."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise _UsageError(f"{option} {path}: the folder {os.path.dirname(path) or '.'} does not exist")
    if not os.access(folder, os.W_OK):
        raise _UsageError(f"{option} {path}: the folder {os.path.dirname(path) or '.'} is not writable")


def _command_bench(args) -> int:
    # Measure the driver's compiler, not its cache (set before the GL context exists).
    os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
    os.environ.setdefault("__GL_SHADER_DISK_CACHE", "0")
    from . import bench
    from .gl import GLError, renderer_name

    if args.scene is None and not args.scene_size:
        raise _UsageError("bench needs a scene file, or --scene-size")
    backend = bench.default_backend()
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
    document = {}
    source = None
    try:
        if args.scene is not None:
            source = read_source(args.scene)
            analyse(source)
            settings = (bench.grid(backend.default_setting(source), sweep) if sweep
                        else bench.default_sweep(backend, source))
            result = bench.run_bench(source, settings, size=args.size, frames=args.frames, warmup=args.warmup,
                                     backend=backend, budget=budget, clock=args.clock, progress=not args.quiet)
            print(bench.format_table(result), end="" if not counts else "\n")
            document = result.as_json()
            if args.plot:
                bench.plot(result, args.plot)
        if counts:
            rows = bench.scene_size_bench(counts, size=args.size, frames=args.frames, warmup=args.warmup,
                                          backend=backend, clock=args.clock, progress=not args.quiet)
            print(bench.format_size_table(rows, renderer_name()), end="")
            document.setdefault("schema", bench.SCHEMA)
            document.setdefault("device", renderer_name())
            document["scene_size"] = [row.as_json() for row in rows]
    except CompileError as error:
        print_diagnostics(error.diagnostics, _source_of(error, source))
        return 1
    except (GLError, ValueError) as error:
        print(f"sdflang: error: {error}", file=sys.stderr)
        return 1
    if args.json:
        try:
            bench.write_json(document, args.json)
        except OSError as error:
            raise _UsageError(f"cannot write {args.json}: {error.strerror}") from None
    return 0


def _command_render(args) -> int:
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
    source = None
    try:
        source = read_source(args.scene)
        if args.output is None and args.raw is None:
            raise _UsageError("render needs -o OUT.png, --raw OUT.npy or both")
        view = None if args.view == "color" and args.raw is None else args.view
        result = compile_source(source, target="shadertoy", view=view, quality=args.quality)
    except CompileError as error:
        print_diagnostics(error.diagnostics, _source_of(error, source))
        return 1
    print_diagnostics(result.diagnostics, source)
    inputs = dict(size=args.size, time=args.time, channels=channels, mouse=args.mouse or (0.0, 0.0, 0.0, 0.0))
    try:
        pixels = render.render_result(result, **inputs) if args.output else None
        raw = render.render_result(result, raw=True, **inputs) if args.raw else None
    except render.InternalCompilerError as error:
        print_diagnostics(error.diagnostics, source)
        return 3
    except gl.GLError as error:
        raise _UsageError(str(error)) from None
    try:
        if pixels is not None:
            if args.view == "steps":
                from .views import add_steps_labels

                pixels = add_steps_labels(pixels, result.scene.settings.marcher.steps)
            render.write_png(args.output, pixels)
        if raw is not None:
            render.write_npy(args.raw, raw)
    except OSError as error:
        raise _UsageError(f"cannot write {args.output if raw is None else args.raw}: {error.strerror}") from None
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 20000))
    parser = _build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    handlers = {"compile": _command_compile, "check": _command_check, "bench": _command_bench,
                "render": _command_render}
    try:
        return handlers[args.command](args)
    except (_UsageError, gl.GLUnavailable) as error:  # bad usage, or a system piece missing
        print(f"sdflang: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        # The reader went away (`sdflang compile s.sdf | head`): not an error of ours.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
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
