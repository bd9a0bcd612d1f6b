"""The library seam: check or compile a scene and get diagnostics and products back.

This is what the command line is built on, and what a watcher, an editor plug-in or a
language server calls. Nothing here prints, exits or writes a file: bad input comes back
as diagnostics in the result (``ok`` is false), never as an exception.

::

    import sdflang
    report = sdflang.check_source(text, "scene.sdf")      # parse, check, analyse
    report.ok, report.diagnostics, report.scene, report.analysis, report.to_json()
    result = sdflang.compile_file("scene.sdf", target="shadertoy", quality="draft", view=None)
    result.ok, result.diagnostics, result.glsl, result.compiled.source_map

Exceptions are kept for what is not the scene's fault: :class:`OSError` when a file
cannot be read, :class:`UsageError` for a request that no scene could meet (an unknown
target or quality, a debug view of the ``sdf`` target; a 2D scene's debug view is an
error located in the scene),
:class:`sdflang.validate.ValidatorMissing` when ``validate=True`` finds no
glslangValidator. Anything else raised is a bug in sdflang.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Optional

from . import compiler
from .analysis import SceneAnalysis
from .compiler import DEFAULT_TARGET, TARGETS, CompileResult
from .diagnostics import ERROR, CompileError, Diagnostic
from .params import OVER_RANGES, ParamMode, unknown_names
from .fmt import Formatted, format_source
from .imports import decode
from .quality import PRESETS, apply_quality
from .scene import Scene
from .source import SourceFile, Span
from .views import VIEWS


class UsageError(ValueError):
    """A request that no scene could satisfy: an unknown target, quality or view, a view of the sdf target."""


def in_order(diagnostics) -> tuple[Diagnostic, ...]:
    """Diagnostics in file order (errors before warnings at the same position), those of the
    scene's file first, then those located in imported files."""
    return tuple(sorted(diagnostics, key=lambda d: (d.source is not None, d.source.filename if d.source else "",
                                                    d.span.line, d.span.column, d.severity != ERROR)))


@dataclass(frozen=True)
class SceneText:
    """A scene file's text, and why it cannot be compiled as it is (not UTF-8), if so."""

    source: SourceFile
    problem: Optional[Diagnostic] = None

    @staticmethod
    def from_bytes(data: bytes, filename: str) -> "SceneText":
        """Decode a file's bytes as UTF-8 (one byte order mark dropped); other bytes are
        decoded loosely and reported at their line and column."""
        return SceneText(*decode(data, filename))


def read_scene(path: str) -> SceneText:
    """The scene file at ``path``; raises :class:`OSError` when it cannot be read."""
    with open(path, "rb") as handle:
        return SceneText.from_bytes(handle.read(), path)


# --- check -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Report:
    """What checking a scene found: its diagnostics in file order and, when it has no
    errors, the checked scene and its exactness/Lipschitz analysis. ``dependencies``: the
    files the scene imports (real paths, each once, also when there are errors);
    ``missing``: the files its imports name that do not exist (what a watcher waits for)."""

    source: SourceFile
    diagnostics: tuple[Diagnostic, ...]
    scene: Optional[Scene] = None
    analysis: Optional[SceneAnalysis] = None
    dependencies: tuple[str, ...] = ()
    missing: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return self.scene is not None

    @property
    def errors(self) -> tuple[Diagnostic, ...]:
        return tuple(d for d in self.diagnostics if d.severity == ERROR)

    def formatted(self) -> list[str]:
        """Each diagnostic as the command line prints it (``FILE:LINE:COL: error: ...``,
        the source line and a caret)."""
        return [d.format(self.source) for d in self.diagnostics]

    def to_json(self) -> dict:
        """The report of ``sdflang check --json``."""
        report = {
            "file": self.source.filename,
            "ok": self.ok,
            "dimension": self.scene.dim if self.scene else None,
            "diagnostics": [d.as_json() for d in self.diagnostics],
        }
        report.update(self.analysis.to_json() if self.analysis else
                      {"exactness": None, "lipschitz": None, "step_factor": None, "bbox": None, "nodes": []})
        # The ranges the analysis assumed: it holds for every value of every param in its range.
        report["params"] = [p.as_json() for p in self.scene.params] if self.scene else []
        return report


def check_scene_text(scene_text: SceneText) -> Report:
    """Parse, check and analyse a scene (see :func:`check_source`); its params over their
    ranges, so that the analysis holds for every value of each (:mod:`sdflang.params`)."""
    source = scene_text.source
    if scene_text.problem is not None:
        return Report(source, (scene_text.problem,))
    dependencies: list[str] = []
    missing: list[str] = []
    try:
        scene = compiler.front_end(source, OVER_RANGES, dependencies, missing)
    except CompileError as error:
        return Report(source, in_order(error.diagnostics), dependencies=tuple(dependencies), missing=tuple(missing))
    analysis = compiler.analyse_scene(scene)
    return Report(source, in_order(tuple(scene.diagnostics) + tuple(analysis.diagnostics)), scene, analysis,
                  tuple(dependencies), tuple(missing))


def check_source(text: str, filename: str = "<input>") -> Report:
    """Parse, check and analyse scene text: its diagnostics and, without errors, the scene
    and its analysis."""
    return check_scene_text(SceneText(SourceFile(text, filename)))


def check_file(path: str) -> Report:
    """:func:`check_source` on a file (raises :class:`OSError` when it cannot be read)."""
    return check_scene_text(read_scene(path))


# --- format ----------------------------------------------------------------------------------


def format_scene_text(scene_text: SceneText) -> Formatted:
    """The canonical layout of a scene (:mod:`sdflang.fmt`), or its syntax errors."""
    if scene_text.problem is not None:
        return Formatted(scene_text.source, None, (scene_text.problem,))
    return format_source(scene_text.source)


def format_text(text: str, filename: str = "<input>") -> Formatted:
    """:func:`format_scene_text` on scene text: ``.text`` is the formatted text, None with syntax errors."""
    return format_scene_text(SceneText(SourceFile(text, filename)))


# --- compile ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Result:
    """What compiling a scene gave: its diagnostics in file order and, when it has no
    errors, the compile result (GLSL, source map, scene, analysis, plan).

    ``internal_errors``: with ``validate=True``, glslangValidator's errors on the generated
    GLSL, located in the .sdf file; each is a bug in sdflang, not in the scene.
    ``dependencies``, ``missing``: the files the scene imports and those its imports name that
    do not exist, as in :class:`Report`.
    """

    source: SourceFile
    diagnostics: tuple[Diagnostic, ...]
    compiled: Optional[CompileResult] = None
    internal_errors: tuple[Diagnostic, ...] = ()
    dependencies: tuple[str, ...] = ()
    missing: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return self.compiled is not None

    @property
    def errors(self) -> tuple[Diagnostic, ...]:
        return tuple(d for d in self.diagnostics if d.severity == ERROR)

    @property
    def glsl(self) -> Optional[str]:
        return self.compiled.glsl if self.compiled else None

    def formatted(self) -> list[str]:
        return [d.format(self.source) for d in self.diagnostics]


def _check_request(target: str, quality: Optional[str], view: Optional[str]) -> None:
    if target not in TARGETS:
        raise UsageError(f"unknown target {target!r}; targets: {', '.join(sorted(TARGETS))}")
    if quality is not None and quality not in PRESETS:
        raise UsageError(f"unknown quality {quality!r}; presets: {', '.join(PRESETS)}")
    if view is not None and view not in VIEWS:
        raise UsageError(f"unknown view {view!r}; views: {', '.join(VIEWS)}")
    if view is not None and not TARGETS[target].views:
        raise UsageError("--view needs the shadertoy target")


def compile_scene_text(scene_text: SceneText, target: str = DEFAULT_TARGET, quality: Optional[str] = None,
                       view: Optional[str] = None, validate: bool = False,
                       params: Optional[Mapping[str, float]] = None, vary_params: bool = False) -> Result:
    """Compile a scene (see :func:`compile_file`)."""
    _check_request(target, quality, view)
    return _compile(scene_text, target, quality, lambda scene: view, validate, params, vary_params)


def compile_preview(scene_text: SceneText) -> Result:
    """What a live preview draws (``sdflang watch``): the shadertoy target with the params as
    uniforms over their ranges and, for a 3D scene, every debug view in the shader (its
    ``#define SDF_VIEW n`` line picks one, :mod:`sdflang.views`)."""
    return _compile(scene_text, DEFAULT_TARGET, None, lambda scene: "color" if scene.dim == 3 else None,
                    False, None, True)


def _compile(scene_text: SceneText, target: str, quality: Optional[str], view_of, validate: bool,
             params: Optional[Mapping[str, float]], vary_params: bool) -> Result:
    """Compile a scene; ``view_of`` picks the debug view from the checked scene."""
    source = scene_text.source
    if scene_text.problem is not None:
        return Result(source, (scene_text.problem,))
    values = dict(params or {})
    dependencies: list[str] = []
    missing: list[str] = []
    try:
        scene = compiler.front_end(source, ParamMode(vary=vary_params, values=values), dependencies, missing)
    except CompileError as error:
        return Result(source, in_order(error.diagnostics), dependencies=tuple(dependencies), missing=tuple(missing))
    found = tuple(dependencies)
    unknown = unknown_names(values, scene.params)
    if unknown is not None:
        raise UsageError(unknown)
    if quality is not None:
        scene = apply_quality(scene, quality)
    view = view_of(scene)
    try:
        compiled = compiler.compile_scene(scene, target, view)
    except CompileError as error:  # a scene of the wrong kind for the request (a 2D scene's --view)
        return Result(source, in_order(tuple(scene.diagnostics) + tuple(error.diagnostics)), dependencies=found,
                      missing=tuple(missing))
    internal: tuple[Diagnostic, ...] = ()
    if validate:
        from . import validate as validation

        checked = validation.validate_result(compiled)
        internal = tuple(validation.internal_diagnostics(checked.problems))
    return Result(source, in_order(compiled.diagnostics), compiled, internal, found)


def compile_text(text: str, filename: str = "<input>", target: str = DEFAULT_TARGET, quality: Optional[str] = None,
                 view: Optional[str] = None, validate: bool = False,
                 params: Optional[Mapping[str, float]] = None, vary_params: bool = False) -> Result:
    """Compile scene text: diagnostics and, without errors, the GLSL and its source map."""
    return compile_scene_text(SceneText(SourceFile(text, filename)), target, quality, view, validate, params, vary_params)


def compile_file(path: str, target: str = DEFAULT_TARGET, quality: Optional[str] = None,
                 view: Optional[str] = None, validate: bool = False,
                 params: Optional[Mapping[str, float]] = None, vary_params: bool = False) -> Result:
    """Compile the scene file at ``path`` for ``target`` (``shadertoy`` or ``sdf``), with a
    ``quality`` preset (:mod:`sdflang.quality`) and a debug ``view`` (:mod:`sdflang.views`,
    shadertoy target only); ``validate`` also runs glslangValidator on the GLSL.

    ``params`` (name -> number) gives the file's ``param`` statements other values of their
    ranges; ``vary_params`` makes them GLSL uniforms instead (``sdfParam0``, ... in the order
    they are declared, :mod:`sdflang.params`), with the analysis over their whole ranges:
    what ``sdflang watch`` draws with sliders.

    Raises :class:`OSError` when the file cannot be read, :class:`UsageError` for an
    impossible request (a ``params`` name the scene does not declare); the scene's own
    errors come back in ``diagnostics``.
    """
    _check_request(target, quality, view)
    return compile_scene_text(read_scene(path), target, quality, view, validate, params, vary_params)
