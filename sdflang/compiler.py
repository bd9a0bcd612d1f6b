"""The pipeline: text -> parse -> check -> generate GLSL, as one call.

Stages are separate and data flows one way: :func:`sdflang.parse.parse_source`
gives a syntax tree, :func:`sdflang.check.check` the scene IR, and a target's
generator the GLSL. Targets are registered in :data:`TARGETS`.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Iterator, Optional

from . import __version__
from . import analysis as _analysis
from .check import check, with_checker_errors
from .diagnostics import CompileError, Diagnostic
from .emit_sdf import emit_scene_functions
from .emit_shader import Generated, generate_shadertoy
from .output_name import output_name
from .parse import SyntaxErrors, parse_source
from .scene import Scene
from .source import SourceFile
from .source_map import SourceMap
from .template_loader import comment_safe, render


@dataclass(frozen=True)
class CompileResult:
    glsl: str
    diagnostics: tuple[Diagnostic, ...]
    scene: Scene
    source_map: SourceMap
    # The exactness/Lipschitz analysis of the scene (sdflang.analysis.SceneAnalysis).
    analysis: Optional[_analysis.SceneAnalysis] = field(default=None, compare=False)


# The checker admits scenes a few hundred levels deep (check.MAX_NESTING and
# check.MAX_EXPANDED_DEPTH); every stage walks them recursively, a few frames a level.
RECURSION_LIMIT = 20_000


@contextmanager
def deep_recursion() -> Iterator[None]:
    """Run with a recursion limit high enough for the deepest scene the checker admits."""
    previous = sys.getrecursionlimit()
    sys.setrecursionlimit(max(previous, RECURSION_LIMIT))
    try:
        yield
    finally:
        sys.setrecursionlimit(previous)


def analyse(source: SourceFile) -> Scene:
    """Parse and check; raise :class:`CompileError` with every diagnostic on bad input."""
    try:
        with deep_recursion():
            try:
                module = parse_source(source)
            except SyntaxErrors as failure:
                raise CompileError(with_checker_errors(failure)) from None
            return check(module)
    except RecursionError:
        raise CompileError(
            [Diagnostic("error", "the scene is nested too deeply to compile", _first_span(source))]
        ) from None


def _first_span(source: SourceFile):
    from .source import Span

    return Span(1, 1, 1, 2)


def generate_sdf(scene: Scene, analysis: Optional[_analysis.SceneAnalysis] = None, policy="auto") -> str:
    """The ``sdf`` target: ``sceneSDF`` and the helpers it needs, nothing else.

    With the step-factor policy ``auto`` (the default) ``sceneSDF`` carries the
    analysis's local corrections: it is a bound wherever the analysis finds one. With
    ``global`` or a number it is the field as written. The banner says which.
    """
    analysis = analysis or _analysis.analyse(scene)
    helpers, functions = emit_scene_functions(scene, corrections=analysis.corrections(policy))
    return render(
        "sdf.glsl.j2",
        version=__version__,
        filename=comment_safe(output_name(scene.source.filename)),
        dim=scene.dim,
        exactness=analysis.banner(policy),
        uses_time=scene.uses_time,
        helpers=helpers.sources(),
        functions=[f.text() for f in functions],
    )


# A target returns the GLSL, or a Generated (GLSL + the .sdf span of each template line).
TARGETS: dict[str, Callable[[Scene], "str | Generated"]] = {"sdf": generate_sdf, "shadertoy": generate_shadertoy}
DEFAULT_TARGET = "shadertoy"


def compile_source(source: SourceFile, target: str = DEFAULT_TARGET, view: Optional[str] = None,
                   quality: Optional[str] = None) -> CompileResult:
    """Compile a source file. ``quality`` (a preset of :mod:`sdflang.quality`) sets the marcher's
    steps and epsilon; ``view`` adds the debug views to the shadertoy target (:mod:`sdflang.views`)."""
    if target not in TARGETS:
        raise ValueError(f"unknown target {target!r}; targets: {', '.join(sorted(TARGETS))}")
    scene = analyse(source)
    if quality is not None:
        from .quality import apply_quality

        scene = apply_quality(scene, quality)
    return compile_scene(scene, target, view)


def require_3d(scene: Scene, reason: str) -> None:
    """Raise :class:`CompileError` at the scene's expression if it is 2D; ``reason`` says what needs 3D.

    The one rule for every "wrong kind of scene" (the debug views, ``--raw``, bench): bad
    input, exit status 1, located where the scene's shape is written.
    """
    if scene.dim != 3:
        message = f"{reason}, but this scene is 2D (drawn as its distance field: no rays are marched)"
        raise CompileError([Diagnostic("error", message, scene.root.span)])


def compile_scene(scene: Scene, target: str = DEFAULT_TARGET, view: Optional[str] = None) -> CompileResult:
    """Generate a target from a checked scene (for tools that change its settings first, like bench)."""
    if view is not None and target != "shadertoy":
        raise ValueError("debug views are part of the shadertoy target")
    if view is not None:
        require_3d(scene, "the debug views (--view, --raw) show what the marcher did: they need a 3D scene")
    with deep_recursion():
        result = _analysis.analyse(scene)
        generator = TARGETS[target]
        options = {} if view is None else {"view": view}
        if _takes_analysis(generator):
            options["analysis"] = result
        output = generator(scene, **options)
    if isinstance(output, Generated):
        glsl, regions = output.glsl, output.line_spans
    else:
        glsl, regions = output, {}
    diagnostics = tuple(scene.diagnostics) + tuple(result.diagnostics)
    return CompileResult(glsl, diagnostics, scene, SourceMap.from_glsl(glsl, regions=regions), result)


def _takes_analysis(generator: Callable) -> bool:
    """Whether a target's generator takes the analysis (keyword ``analysis``)."""
    import inspect

    return "analysis" in inspect.signature(generator).parameters


def compile(text: str, target: str = DEFAULT_TARGET, filename: str = "<input>", view: Optional[str] = None,
            quality: Optional[str] = None) -> CompileResult:
    """Compile scene text to GLSL. Raises :class:`CompileError` (with ``.diagnostics``) on bad input."""
    return compile_source(SourceFile(text, filename), target, view=view, quality=quality)
