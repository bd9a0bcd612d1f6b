"""sdflang: a compiler from a small scene language of signed distance functions to GLSL.

Python API::

    import sdflang
    module = sdflang.parse(text, filename="scene.sdf")   # syntax tree
    result = sdflang.compile(text, target="sdf")        # GLSL + diagnostics
    print(result.glsl)
    report = sdflang.check_source(text, "scene.sdf")    # diagnostics, never an exception
    result = sdflang.compile_file("scene.sdf", target="sdf")  # the same for a file (sdflang.library)

Bad input raises :class:`sdflang.CompileError`, whose ``diagnostics`` locate each problem.
"""

from .version import __version__  # noqa: E402
from .diagnostics import CompileError, Diagnostic  # noqa: E402
from .parse import parse  # noqa: E402
from .compiler import CompileResult, compile  # noqa: E402
from .library import Report, Result, UsageError, check_file, check_source, compile_file, compile_text  # noqa: E402

__all__ = ["parse", "compile", "CompileResult", "CompileError", "Diagnostic", "__version__",
           "check_source", "check_file", "compile_text", "compile_file", "Report", "Result", "UsageError"]
