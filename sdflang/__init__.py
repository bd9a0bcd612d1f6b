"""sdflang: a compiler from a small scene language of signed distance functions to GLSL.

Python API::

    import sdflang
    module = sdflang.parse(text, filename="scene.sdf")   # syntax tree
    result = sdflang.compile(text, target="sdf")        # GLSL + diagnostics
    print(result.glsl)

Bad input raises :class:`sdflang.CompileError`, whose ``diagnostics`` locate each problem.
"""

__version__ = "0.1.0"

from .diagnostics import CompileError, Diagnostic  # noqa: E402
from .parse import parse  # noqa: E402
from .compiler import CompileResult, compile  # noqa: E402

__all__ = ["parse", "compile", "CompileResult", "CompileError", "Diagnostic", "__version__"]
