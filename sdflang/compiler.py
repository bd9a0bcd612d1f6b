"""The pipeline: text -> parse -> check -> analyse -> plan -> emit, one stage after another.

Each stage consumes the previous stage's immutable product and nothing else:

1. :func:`sdflang.parse.parse_source`: the syntax tree (:mod:`sdflang.syntax`);
2. :func:`sdflang.check.check`: the checked scene (:class:`sdflang.scene.Scene`), or a
   :class:`~sdflang.diagnostics.CompileError` with every error;
3. :func:`sdflang.analysis.analyse`: exactness, Lipschitz bounds, boxes and local
   corrections (:class:`sdflang.analysis.SceneAnalysis`), computed once per compile;
4. the target's planner (:mod:`sdflang.march_plan`): what the target applies of the
   analysis (step factor, typed corrections);
5. the target's emitter (:mod:`sdflang.emit_sdf`, :mod:`sdflang.emit_shader`): the GLSL
   and its source map, recorded line by line while it is written (:mod:`sdflang.source_map`).

Only the emitters write GLSL. Targets are registered in :data:`TARGETS`. Tools that want
diagnostics rather than exceptions use :mod:`sdflang.library`.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Iterator, Optional

from . import analysis as _analysis
from .check import check, with_checker_errors
from .diagnostics import CompileError, Diagnostic
from .emit_sdf import generate_sdf_target
from .gc_pause import collector_paused
from .emit_shader import generate_shadertoy
from .march_plan import MarchPlan, plan_sdf, plan_shadertoy
from .params import CONSTANT, ParamMode, declares_params
from .parse import SyntaxErrors, parse_source
from .scene import Scene
from .source import SourceFile, Span
from .source_map import Generated, SourceMap


@dataclass(frozen=True)
class Target:
    """One kind of output: its planner (analysis -> plan) and its emitter (scene, plan, view -> GLSL)."""

    plan: Callable[[_analysis.SceneAnalysis], MarchPlan]
    emit: Callable[..., Generated]
    views: bool = False  # whether it takes the debug views (sdflang.views)


TARGETS: dict[str, Target] = {
    "sdf": Target(plan_sdf, lambda scene, plan, view: generate_sdf_target(scene, plan)),
    "shadertoy": Target(plan_shadertoy, lambda scene, plan, view: generate_shadertoy(scene, plan, view), views=True),
}
DEFAULT_TARGET = "shadertoy"


@dataclass(frozen=True)
class CompileResult:
    glsl: str
    diagnostics: tuple[Diagnostic, ...]
    scene: Scene
    source_map: SourceMap
    # The exactness/Lipschitz analysis of the scene (sdflang.analysis.SceneAnalysis).
    analysis: Optional[_analysis.SceneAnalysis] = field(default=None, compare=False)
    target: str = DEFAULT_TARGET
    plan: Optional[MarchPlan] = field(default=None, compare=False)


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


def front_end(source: SourceFile, params: ParamMode = CONSTANT, dependencies: Optional[list] = None,
              missing: Optional[list] = None) -> Scene:
    """Parse and check; raise :class:`CompileError` with every diagnostic on bad input.

    ``params``: the file's params as constants (the default) or over their ranges
    (:mod:`sdflang.params`). A file with params is checked over their ranges first, so that
    what cannot vary is an error whichever way it is compiled. ``dependencies``, when given,
    gets the paths of the files the scene imports, also on bad input; ``missing`` those its
    imports name that do not exist.
    """
    try:
        with deep_recursion():
            try:
                module = parse_source(source)
            except SyntaxErrors as failure:
                raise CompileError(with_checker_errors(failure, dependencies, missing)) from None
            if not params.vary and declares_params(module):
                check(module, params=ParamMode(vary=True, values=params.values), dependencies=dependencies,
                      missing=missing)
            return check(module, params=params, dependencies=dependencies, missing=missing)
    except RecursionError:
        raise CompileError(
            [Diagnostic("error", "the scene is nested too deeply to compile", Span(1, 1, 1, 2))]
        ) from None


# The front end's earlier name (parse and check; the analysis proper is sdflang.analysis.analyse).
analyse = front_end


def analyse_scene(scene: Scene) -> _analysis.SceneAnalysis:
    """The analysis stage, with the recursion limit deep scenes need."""
    with deep_recursion():
        return _analysis.analyse(scene)


def generate_sdf(scene: Scene, analysis: Optional[_analysis.SceneAnalysis] = None, policy="auto") -> str:
    """The ``sdf`` target's GLSL under a step-factor policy (``auto``: with the local
    corrections, a bound wherever the analysis finds one; ``global`` or a number: the field
    as written). ``analysis`` is the scene's, when the caller has it already."""
    analysis = analysis or analyse_scene(scene)
    with deep_recursion():
        return generate_sdf_target(scene, plan_sdf(analysis, policy)).glsl


def compile_source(source: SourceFile, target: str = DEFAULT_TARGET, view: Optional[str] = None,
                   quality: Optional[str] = None, params: ParamMode = CONSTANT) -> CompileResult:
    """Compile a source file. ``quality`` (a preset of :mod:`sdflang.quality`) sets the marcher's
    steps and epsilon; ``view`` adds the debug views to the shadertoy target (:mod:`sdflang.views`);
    ``params`` makes the params constants (the default) or uniforms (:mod:`sdflang.params`)."""
    if target not in TARGETS:
        raise ValueError(f"unknown target {target!r}; targets: {', '.join(sorted(TARGETS))}")
    with collector_paused():
        scene = front_end(source, params)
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


def compile_scene(scene: Scene, target: str = DEFAULT_TARGET, view: Optional[str] = None,
                  analysis: Optional[_analysis.SceneAnalysis] = None) -> CompileResult:
    """Analyse, plan and emit a checked scene (for tools that change its settings first, like
    bench). ``analysis`` is the scene's own, when the caller has computed it already."""
    chosen = TARGETS[target]
    if view is not None and not chosen.views:
        raise ValueError("debug views are part of the shadertoy target")
    if view is not None:
        require_3d(scene, "the debug views (--view, --raw) show what the marcher did: they need a 3D scene")
    with deep_recursion(), collector_paused():
        scene_analysis = analysis if analysis is not None else _analysis.analyse(scene)
        plan = chosen.plan(scene_analysis)
        generated = chosen.emit(scene, plan, view)
    diagnostics = tuple(scene.diagnostics) + tuple(scene_analysis.diagnostics)
    return CompileResult(generated.glsl, diagnostics, scene, generated.source_map, scene_analysis, target, plan)


def compile(text: str, target: str = DEFAULT_TARGET, filename: str = "<input>", view: Optional[str] = None,
            quality: Optional[str] = None) -> CompileResult:
    """Compile scene text to GLSL. Raises :class:`CompileError` (with ``.diagnostics``) on bad input."""
    return compile_source(SourceFile(text, filename), target, view=view, quality=quality)
