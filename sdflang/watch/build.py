"""One compile of the watched scene: what ``/scene.json`` and ``/events`` send to the page.

A build goes through the library seam (:func:`sdflang.library.compile_preview`): the
shadertoy target with the params as uniforms and the debug views in the shader. A build
with errors carries its diagnostics, both as ``check --json`` writes them and as the
command line prints them (``FILE:LINE:COL: error: ...``, the source line, the caret), for
the page's overlay; the page keeps drawing the last good build meanwhile.
"""

from __future__ import annotations

import hashlib
import os
import time
from dataclasses import dataclass
from typing import Optional

from .. import library
from ..diagnostics import ERROR, Diagnostic
from ..params import ParamDeclaration
from ..source import SourceFile, Span
from ..source_map import SourceMap
from ..validate import internal_diagnostics, shadertoy_problems
from ..views import VIEW_IDS, VIEWS
from ..webgl import shadertoy_program


@dataclass(frozen=True)
class Build:
    """The result of compiling the scene file once; ``version`` counts the builds from 1."""

    version: int
    source: SourceFile
    diagnostics: tuple[Diagnostic, ...]
    glsl: Optional[str]  # None when the scene has errors
    source_map: Optional[SourceMap]
    params: tuple[ParamDeclaration, ...]
    dimension: Optional[int]
    files: tuple[str, ...]  # the files the build read: the scene, the files it imports, those missing
    seconds: float
    inputs: tuple = ()  # (path, sha256 of its bytes or None where unreadable) of each file read
    started: float = 0.0  # when the build began (time.time(), seconds): where a save's latency splits

    @property
    def ok(self) -> bool:
        return self.glsl is not None

    def formatted(self) -> list[str]:
        return [d.format(self.source) for d in self.diagnostics]

    def as_json(self) -> dict:
        """``{version, ok, glsl, diagnostics}`` and what the page needs to draw and explain it."""
        document = {
            "version": self.version,
            "ok": self.ok,
            "glsl": self.glsl,
            "diagnostics": [d.as_json() for d in self.diagnostics],
            "formatted": self.formatted(),
            "file": self.source.filename,
            "dimension": self.dimension,
            "params": [p.as_json() for p in self.params],
            "views": list(VIEWS) if self.dimension == 3 else [],
            "compile_ms": round(self.seconds * 1000.0, 1),
        }
        if self.glsl is not None:
            document["program"] = shadertoy_program(self.glsl)
            document["view_define"] = f"#define SDF_VIEW {VIEW_IDS['color']}"
        return document

    def glsl_errors(self, log: str, view: str = "color") -> list[str]:
        """A browser's compile log of this build's shader (with ``view`` selected), as
        diagnostics at the .sdf lines that produced the failing GLSL lines, formatted."""
        if self.glsl is None:
            return []
        shader = self.glsl.replace(f"#define SDF_VIEW {VIEW_IDS['color']}", f"#define SDF_VIEW {VIEW_IDS.get(view, 0)}", 1)
        problems = shadertoy_problems(log, shader, self.source_map)
        diagnostics = internal_diagnostics(problems)
        if not diagnostics and log.strip():
            diagnostics = [Diagnostic(ERROR, f"the browser rejected the shader: {log.strip()}", _FIRST)]
        return [d.format(self.source) for d in diagnostics]


_FIRST = Span(1, 1, 1, 2)


def file_digest(path: str) -> Optional[str]:
    """The sha256 of a file's bytes; None where it cannot be read."""
    try:
        with open(path, "rb") as handle:
            return hashlib.sha256(handle.read()).hexdigest()
    except OSError:
        return None


def build_scene(path: str, version: int, known: tuple[str, ...] = ()) -> Build:
    """Compile the scene file at ``path``; an unreadable file is a build with one error.

    The build's ``files`` are the scene, the files it imports (the library seam's
    ``dependencies``) and those its imports name that do not exist (``missing``): what the
    watcher watches, so that a save of an imported file, or its creation, rebuilds. ``known``: the imported files of the
    build before, whose digests are taken before the compile reads them, so that a save
    of one during the compile is seen as a change after it (a file first imported by this
    build is digested after the compile).
    """
    started = time.time()
    start = time.perf_counter()
    before = {file: file_digest(file) for file in known}
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except OSError as error:
        problem = Diagnostic(ERROR, f"cannot read {path}: {error.strerror or error}", _FIRST)
        return Build(version, SourceFile("", path), (problem,), None, None, (), None, (path,),
                     time.perf_counter() - start, ((path, None),), started)
    result = library.compile_preview(library.SceneText.from_bytes(data, path))
    imported = tuple(file for file in (*result.dependencies, *result.missing)
                     if os.path.realpath(file) != os.path.realpath(path))
    inputs = ((path, hashlib.sha256(data).hexdigest()),
              *((file, before[file] if file in before else file_digest(file)) for file in imported))
    files = (path, *imported)
    compiled = result.compiled
    if compiled is None:
        return Build(version, result.source, result.diagnostics, None, None, (), None, files,
                     time.perf_counter() - start, inputs, started)
    return Build(version, result.source, result.diagnostics, compiled.glsl, compiled.source_map,
                 tuple(compiled.scene.params), compiled.scene.dim, files, time.perf_counter() - start, inputs,
                 started)
