"""Diagnostics: errors and warnings located at a span of the user's file.

Every problem with the user's input becomes a :class:`Diagnostic`; stages collect
them and raise :class:`CompileError` when they cannot go on. The CLI prints them as
``FILE:LINE:COL: error: MESSAGE`` followed by the source line and a caret.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from typing import Iterable, Optional

from .source import SourceFile, Span

ERROR = "error"
WARNING = "warning"
NOTE = "note"

SHOWN_WIDTH = 100  # characters of a long source line shown under a diagnostic


@dataclass(frozen=True)
class Diagnostic:
    severity: str
    message: str
    span: Span
    # The file the span is in, where it is not the scene's own file (an imported file).
    source: Optional[SourceFile] = None

    def format(self, source: SourceFile) -> str:
        """The diagnostic as a compiler prints it: location line, source line, caret line.

        ``source`` is the scene's file; a diagnostic located in an imported file is printed
        with that file's name and line. A long source line is cut to a window of
        :data:`SHOWN_WIDTH` characters around the column, marked with "..." at the cut ends.
        """
        source = self.source or source
        head = f"{source.filename}:{self.span.line}:{self.span.column}: {self.severity}: {self.message}"
        text = source.line_text(self.span.line).expandtabs(1)
        if not text.strip():
            return head
        shown = _printable(text)
        start = max(self.span.column - 1, 0)
        if self.span.end_line == self.span.line:
            width = max(self.span.end_column - self.span.column, 1)
        else:
            width = max(len(text) - start, 1)
        width = min(width, max(len(shown) - start, 1))
        if len(shown) > SHOWN_WIDTH:
            first = min(max(start - SHOWN_WIDTH // 3, 0), max(len(shown) - SHOWN_WIDTH, 0))
            last = first + SHOWN_WIDTH
            prefix = "..." if first > 0 else ""
            suffix = "..." if last < len(shown) else ""
            shown = prefix + shown[first:last] + suffix
            start = start - first + len(prefix)
            width = max(min(width, len(prefix) + SHOWN_WIDTH - start), 1)
        marker = " " * min(start, len(shown)) + "^" + "~" * (width - 1)
        return f"{head}\n    {shown}\n    {marker}"

    def as_json(self) -> dict:
        """The diagnostic as ``check --json`` lists it; ``file`` only for one located in an imported file."""
        report = {
            "severity": self.severity,
            "line": self.span.line,
            "column": self.span.column,
            "end_line": self.span.end_line,
            "end_column": self.span.end_column,
            "message": self.message,
        }
        if self.source is not None:
            report["file"] = self.source.filename
        return report


def _printable(text: str) -> str:
    """The line with control and non-printable characters replaced, one for one."""
    return "".join(ch if ch.isprintable() else "?" for ch in text)


class CompileError(Exception):
    """Raised by a stage that found errors it cannot go past; carries every diagnostic so far."""

    def __init__(self, diagnostics: Iterable[Diagnostic]):
        self.diagnostics = list(diagnostics)
        first = self.diagnostics[0].message if self.diagnostics else "compile error"
        super().__init__(first)


@dataclass
class DiagnosticSink:
    """Collects the diagnostics of one compilation."""

    items: list[Diagnostic] = field(default_factory=list)

    def error(self, message: str, span: Span) -> None:
        self.add(Diagnostic(ERROR, message, span))

    def warning(self, message: str, span: Span) -> None:
        self.add(Diagnostic(WARNING, message, span))

    def add(self, diagnostic: Diagnostic) -> None:
        self.items.append(diagnostic)

    @property
    def has_errors(self) -> bool:
        return any(d.severity == ERROR for d in self.items)

    def raise_if_errors(self) -> None:
        if self.has_errors:
            raise CompileError(self.items)


def closest(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate that ``name`` most likely misspells, or None."""
    close = difflib.get_close_matches(name, sorted(set(candidates)), n=1, cutoff=0.6)
    return close[0] if close else None


def did_you_mean(name: str, candidates: Iterable[str]) -> str:
    """A "; did you mean 'x'?" suffix for a misspelt name, or an empty string."""
    close = closest(name, candidates)
    return f"; did you mean '{close}'?" if close else ""
