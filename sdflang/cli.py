"""The command line: ``sdflang compile``, ``sdflang check``, ``sdflang --version``.

Exit status: 0 on success, 1 for bad input (diagnostics on stderr), 2 for bad usage,
3 when ``compile --validate`` finds that sdflang generated invalid GLSL (sdflang's bug).
No input, however broken, produces a Python traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from typing import Optional, Sequence

from . import __version__
from .compiler import DEFAULT_TARGET, TARGETS, analyse, compile_source
from .diagnostics import CompileError, Diagnostic
from .source import SourceFile

EXAMPLES = """examples:
  sdflang compile scene.sdf                 print the shader for the scene
  sdflang compile scene.sdf -o scene.glsl   write it to a file (atomically)
  sdflang compile --target sdf scene.sdf    only float sceneSDF(vec3 p), for your own renderer
  echo 'sphere(0.2)' | sdflang compile -    read the scene from standard input
  sdflang compile --validate scene.sdf      also check the GLSL with glslangValidator
  sdflang check scene.sdf --json            diagnostics as JSON
"""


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
        epilog=EXAMPLES,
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
    compile_parser.add_argument("--validate", action="store_true",
                                help="check the generated GLSL with glslangValidator (GLSL ES 3.00, linked) "
                                     "before writing it; exit 3 if sdflang generated invalid GLSL")

    check_parser = commands.add_parser("check", help="parse and check a scene, print its diagnostics")
    check_parser.add_argument("scene", help="the .sdf file, or - for standard input")
    check_parser.add_argument("--json", action="store_true", help="print a machine-readable report")
    return parser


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
        raise CompileError([Diagnostic("error", "the file is not valid UTF-8 text", Span.point(line, column))]) from _Decoded(text, name)
    if text.startswith("\ufeff"):
        text = text[1:]
    return SourceFile(text, name)


class _Decoded(Exception):
    def __init__(self, text: str, name: str):
        self.source = SourceFile(text, name)


def print_diagnostics(diagnostics: Sequence[Diagnostic], source: SourceFile, stream=None) -> None:
    stream = stream or sys.stderr
    for diagnostic in sorted(diagnostics, key=lambda d: (d.span.line, d.span.column, d.severity != "error")):
        print(diagnostic.format(source), file=stream)


def write_atomically(path: str, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder, then rename."""
    folder = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(prefix=".sdflang-", dir=folder)
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as out:
            out.write(text)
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


def _command_compile(args) -> int:
    source = None
    try:
        source = read_source(args.scene)
        result = compile_source(source, target=args.target)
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
        diagnostics = list(scene.diagnostics)
        status = 0
    except CompileError as error:
        source = _source_of(error, source)
        diagnostics = error.diagnostics
        scene = None
        status = 1
    if args.json:
        report = {
            "file": source.filename,
            "ok": status == 0,
            "dimension": scene.dim if scene else None,
            "diagnostics": [d.as_json() for d in diagnostics],
        }
        print(json.dumps(report, indent=2))
    else:
        print_diagnostics(diagnostics, source)
    return status


def main(argv: Optional[Sequence[str]] = None) -> int:
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 20000))
    parser = _build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    handlers = {"compile": _command_compile, "check": _command_check}
    try:
        return handlers[args.command](args)
    except _UsageError as error:
        print(f"sdflang: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
