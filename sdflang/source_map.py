"""The .sdf position of every generated GLSL line, recorded while the GLSL is written.

A target assembles its output from :class:`Chunk` values, each holding its text and the
.sdf span that asked for it: the scene node of a ``sceneSDF`` line, the first node that
needed a helper, the statement whose template wrote a part (a ``light`` for its lighting
lines, ``marcher(...)`` for the march, the scene expression where the part comes from a
default). :func:`assemble` joins them and records, line by line, the span each came from,
as Jinja2's compiler records its ``debug_info`` while it writes Python: nothing is read
back from the generated comments. A GL compiler's error at an output line is thus
reported at the .sdf line, as sdflang's bug rather than the user's fault
(:mod:`sdflang.validate`).

A template that writes lines for different statements places :class:`SpanMarks` markers
in its output; :meth:`Chunk.marked` removes them and keeps their spans.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping, Optional, Sequence

from .source import Span

_MARK = "\x00"


@dataclass(frozen=True)
class SourceMap:
    """Output line number (1-based) -> the .sdf span that produced it (lines absent: the
    file's banner comments, which no statement wrote)."""

    lines: Mapping[int, Span] = field(default_factory=lambda: MappingProxyType({}))

    def locate(self, glsl_line: int) -> Optional[Span]:
        return self.lines.get(glsl_line)


@dataclass(frozen=True)
class Chunk:
    """Some lines of generated GLSL and the .sdf span that asked for them.

    ``line_spans`` (optional) gives a span per line of ``text``; where it is shorter or
    holds None, the line gets ``span``.
    """

    text: str
    span: Optional[Span]
    line_spans: tuple[Optional[Span], ...] = ()

    @staticmethod
    def marked(text: str, span: Optional[Span], marks: "SpanMarks") -> "Chunk":
        """A chunk from text holding ``marks``' markers: each marked line gets its marker's span."""
        lines, spans = [], []
        for line in text.split("\n"):
            pieces = line.split(_MARK)
            spans.append(marks.spans[int(pieces[1])] if len(pieces) > 1 else None)
            lines.append("".join(pieces[0::2]))
        return Chunk("\n".join(lines), span, tuple(spans))


class SpanMarks:
    """Markers that a template's caller puts into the values it renders, one per span.

    ``marks(span)`` is a marker string (two NUL characters around an index: never GLSL);
    :meth:`Chunk.marked` strips them from the rendered text and records their spans.
    """

    def __init__(self) -> None:
        self.spans: list[Span] = []

    def __call__(self, span: Span) -> str:
        self.spans.append(span)
        return f"{_MARK}{len(self.spans) - 1}{_MARK}"


@dataclass(frozen=True)
class Generated:
    """A target's output: the GLSL and the .sdf span of each of its lines."""

    glsl: str
    source_map: SourceMap


def assemble(chunks: Sequence[Chunk]) -> Generated:
    """The chunks' lines, one after another, and the span of each line."""
    lines: list[str] = []
    spans: dict[int, Span] = {}
    for chunk in chunks:
        for index, text in enumerate(chunk.text.splitlines()):
            lines.append(text)
            span = chunk.line_spans[index] if index < len(chunk.line_spans) else None
            span = span or chunk.span
            if span is not None:
                spans[len(lines)] = span
    return Generated("\n".join(lines) + "\n", SourceMap(MappingProxyType(spans)))
