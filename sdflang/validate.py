"""Validation of generated GLSL by tools nobody here wrote, with errors mapped to the .sdf file.

:func:`run_glslang` runs Khronos's reference front end, ``glslangValidator`` (Debian
package ``glslang-tools``), on a complete GLSL ES 3.00 fragment shader and links it
(``-l``), so that a called function without a body or a recursion is caught too.

* A ``shadertoy`` target shader is checked inside Shadertoy's own header and ``main``,
  exactly as :func:`sdflang.gl.wrap_shadertoy` builds them (the browser's and
  ``sdflang render``'s shader are then the same text).
* An ``sdf`` target output is checked inside a small fragment shader whose ``main``
  calls ``sceneSDF`` (and ``sceneMaterial`` when there is one).

A GLSL compiler's message (glslang's and a WebGL driver's ``ERROR: FILE:LINE: ...``,
or Mesa's ``0:LINE(COLUMN): error: ...`` that moderngl passes on) is parsed by
:func:`parse_log`; its line, less the wrapper's
lines, is a line of the generated text, which the compile result's
:class:`~sdflang.source_map.SourceMap` (recorded by the emitter as it wrote each line)
maps to the .sdf position that produced it.
Such an error is sdflang's bug, never the user's: :func:`internal_diagnostics` words it so.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from typing import Optional

from . import gl
from .diagnostics import ERROR, Diagnostic
from .source import UNKNOWN_SPAN, Span
from .source_map import SourceMap

GLSLANG = "glslangValidator"
GLSLANG_TIMEOUT_S = 60

INTERNAL_ERROR = "sdflang generated invalid GLSL — this is a bug in sdflang, not in your scene"

# glslang writes "ERROR: 0:12: 'x' : undeclared identifier" (or "FILE:12:"); ANGLE, Mesa
# and browsers write the same form with a source-string number.
_LOCATED = re.compile(r"^(ERROR|WARNING):\s*(?:[^:\n]*):(\d+):\s*(.*)$")
# Mesa (moderngl on llvmpipe): "0:23(50): error: `uvv' undeclared"
_MESA = re.compile(r"^\d+:(\d+)\(\d+\):\s*(error|warning):\s*(.*)$")
# Link errors name a function in glslang's mangled form: "f(f1;" or "sdBox(vf3;vf3;".
_LINK_ERROR = re.compile(r"^(ERROR|WARNING):\s*Linking [a-z]+ stage:\s*(.*)$")
_MANGLED_FUNCTION = re.compile(r"\b([A-Za-z_]\w*)\((?:[a-z0-9]*\d*;)*")
_SUMMARY = re.compile(r"^ERROR: \d+ compilation errors?\.")


class ValidatorMissing(RuntimeError):
    """``glslangValidator`` is not installed (Debian package ``glslang-tools``)."""


@dataclass(frozen=True)
class GlslProblem:
    """One message of a GLSL compiler about a generated shader.

    ``glsl_line`` counts lines of the generated text (the wrapper's lines removed), or is
    None for a message without a line inside it; ``span`` is the .sdf position that
    produced that line, where the source map knows one.
    """

    severity: str
    message: str
    glsl_line: Optional[int] = None
    glsl_text: str = ""
    span: Optional[Span] = None


@dataclass(frozen=True)
class Validation:
    """The outcome of validating one generated shader."""

    ok: bool
    problems: tuple[GlslProblem, ...]
    log: str
    shader: str  # the complete fragment shader that was validated

    @property
    def errors(self) -> tuple[GlslProblem, ...]:
        return tuple(p for p in self.problems if p.severity == ERROR)


def glslang_available() -> bool:
    return shutil.which(GLSLANG) is not None


# --- wrappers ------------------------------------------------------------------------------

SDF_HOST_HEADER = """#version 300 es
precision highp float;
precision highp int;
uniform float iTime;
out vec4 sdflang_out_color;
"""


def sdf_host_header_line_count() -> int:
    return SDF_HOST_HEADER.count("\n")


def wrap_sdf(sdf_glsl: str) -> str:
    """A complete GLSL ES 3.00 fragment shader around an ``sdf`` target output."""
    scene_sdf = re.search(r"^float sceneSDF\(vec([23]) p\)", sdf_glsl, re.MULTILINE)
    dim = scene_sdf.group(1) if scene_sdf else "3"
    point = "gl_FragCoord.xy" if dim == "2" else "vec3(gl_FragCoord.xy, 0.5)"
    calls = [f"sceneSDF({point})"]
    if re.search(r"^float sceneMaterial\(", sdf_glsl, re.MULTILINE):
        calls.append(f"sceneMaterial({point})")
    values = ", ".join(calls + ["0.0"] * (3 - len(calls)))
    footer = f"\nvoid main(void) {{\n    sdflang_out_color = vec4({values}, 1.0);\n}}\n"
    return SDF_HOST_HEADER + sdf_glsl + footer


# --- running glslang -----------------------------------------------------------------------

def run_glslang(fragment_shader: str) -> tuple[int, str]:
    """Compile and link one complete fragment shader; returns (exit status, glslang's output)."""
    executable = shutil.which(GLSLANG)
    if executable is None:
        raise ValidatorMissing(f"{GLSLANG} is not installed (Debian package glslang-tools)")
    with tempfile.TemporaryDirectory(prefix="sdflang-glslang-") as folder:
        path = os.path.join(folder, "shader.frag")
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(fragment_shader)
        completed = subprocess.run([executable, "-l", path], capture_output=True, text=True,
                                   timeout=GLSLANG_TIMEOUT_S, cwd=folder)
    log = (completed.stdout + completed.stderr).replace(path, "0")
    return completed.returncode, log


# --- mapping messages back -----------------------------------------------------------------

def parse_log(log: str, shader: str, header_lines: int, source_map: Optional[SourceMap] = None) -> tuple[GlslProblem, ...]:
    """The messages of a GLSL compiler's log, located in the generated text and the .sdf file.

    ``shader`` is the complete text that was compiled; ``header_lines`` how many lines the
    wrapper put before the generated text. Link errors that name a function are located
    at that function's definition (or declaration).
    """
    all_lines = shader.splitlines()
    problems = []
    lines = log.splitlines()
    index = 0
    while index < len(lines):
        text = lines[index].rstrip()
        index += 1
        located = _LOCATED.match(text)
        if located:
            severity = ERROR if located.group(1) == "ERROR" else "warning"
            message = located.group(3).strip()
            if message.startswith("'' : compilation terminated"):
                continue
            problems.append(_locate(severity, message, int(located.group(2)), all_lines, header_lines, source_map))
            continue
        mesa = _MESA.match(text)
        if mesa:
            severity = ERROR if mesa.group(2) == "error" else "warning"
            problems.append(_locate(severity, mesa.group(3).strip(), int(mesa.group(1)), all_lines, header_lines,
                                    source_map))
            continue
        link = _LINK_ERROR.match(text)
        if link:
            severity = ERROR if link.group(1) == "ERROR" else "warning"
            message = link.group(2).strip()
            # glslang continues a link message on indented lines ("    f(f1;")
            while index < len(lines) and lines[index].startswith("    "):
                message = f"{message} {lines[index].strip()}".strip()
                index += 1
            problems.append(_locate_link(severity, message, all_lines, header_lines, source_map))
            continue
        if text.startswith("ERROR:") and not _SUMMARY.match(text):
            problems.append(GlslProblem(ERROR, text[len("ERROR:"):].strip()))
    return tuple(problems)


def _locate(severity: str, message: str, line: int, all_lines: list[str], header_lines: int,
            source_map: Optional[SourceMap]) -> GlslProblem:
    generated = line - header_lines
    text = all_lines[line - 1].strip() if 1 <= line <= len(all_lines) else ""
    if generated < 1:
        return GlslProblem(severity, message, None, text, None)
    span = source_map.locate(generated) if source_map is not None else None
    return GlslProblem(severity, message, generated, text, span)


def _locate_link(severity: str, message: str, all_lines: list[str], header_lines: int,
                 source_map: Optional[SourceMap]) -> GlslProblem:
    for match in _MANGLED_FUNCTION.finditer(message.split(":", 1)[-1]):
        name = match.group(1)
        if name == "calling":
            continue
        definition = re.compile(rf"^\s*\w+\s+{re.escape(name)}\s*\(")
        for number, text in enumerate(all_lines, start=1):
            if number > header_lines and definition.match(text):
                return _locate(severity, message, number, all_lines, header_lines, source_map)
    return GlslProblem(severity, message)


# --- the entry points ----------------------------------------------------------------------

def shadertoy_problems(log: str, image_shader: str, source_map: Optional[SourceMap] = None) -> tuple[GlslProblem, ...]:
    """A GL driver's log for ``gl.wrap_shadertoy(image_shader)`` (moderngl's or WebGL's), located."""
    return parse_log(log, gl.wrap_shadertoy(image_shader), gl.header_line_count(), source_map)


def validate_shader(fragment_shader: str, header_lines: int, source_map: Optional[SourceMap] = None) -> Validation:
    """glslang on one complete fragment shader whose generated part starts after ``header_lines``."""
    status, log = run_glslang(fragment_shader)
    problems = parse_log(log, fragment_shader, header_lines, source_map)
    if any(p.severity == ERROR and p.glsl_line is not None for p in problems):
        # glslang links even after a failed compile and then misses main: not news
        problems = tuple(p for p in problems if not p.message.startswith("Missing entry point"))
    if status != 0 and not any(p.severity == ERROR for p in problems):
        problems += (GlslProblem(ERROR, f"{GLSLANG} exited with status {status}: {log.strip()}"),)
    return Validation(status == 0, problems, log, fragment_shader)


def validate_shadertoy(image_shader: str, source_map: Optional[SourceMap] = None) -> Validation:
    """glslang on a Shadertoy Image-tab shader inside Shadertoy's header (see :func:`sdflang.gl.wrap_shadertoy`)."""
    return validate_shader(gl.wrap_shadertoy(image_shader), gl.header_line_count(), source_map)


def validate_sdf(sdf_glsl: str, source_map: Optional[SourceMap] = None) -> Validation:
    """glslang on an ``sdf`` target output inside a fragment shader whose ``main`` calls it."""
    return validate_shader(wrap_sdf(sdf_glsl), sdf_host_header_line_count(), source_map)


def validate_result(result) -> Validation:
    """Validate a :class:`~sdflang.compiler.CompileResult` inside the wrapper of its target,
    errors located through the source map its emitter recorded."""
    if result.target == "shadertoy":
        return validate_shadertoy(result.glsl, result.source_map)
    return validate_sdf(result.glsl, result.source_map)


def internal_diagnostics(problems) -> list[Diagnostic]:
    """GLSL compiler errors as diagnostics at the .sdf positions that produced them.

    Worded as what they are: sdflang's bug. Each names the generated line and the
    compiler's message, so that a bug report can be written from it alone.
    """
    out = []
    for problem in problems:
        if problem.severity != ERROR:
            continue
        where = ""
        if problem.glsl_line is not None:
            where = f" at generated line {problem.glsl_line}"
            if problem.glsl_text:
                where += f" `{problem.glsl_text}`"
        message = f"internal compiler error: {INTERNAL_ERROR}: GLSL compiler says{where}: {problem.message}"
        if problem.span is None:
            message += " (no .sdf position for this line)"
        out.append(Diagnostic(ERROR, message, problem.span or UNKNOWN_SPAN))
    return out
