"""Source files and spans: where in the user's text a piece of the program came from."""

from __future__ import annotations

import functools
from dataclasses import dataclass

from .fast_init import fast_frozen_init


@fast_frozen_init
@dataclass(frozen=True)
class Span:
    """A region of a source file. Lines and columns count from 1; ``end_column`` is exclusive."""

    line: int
    column: int
    end_line: int
    end_column: int

    @staticmethod
    def point(line: int, column: int) -> "Span":
        return Span(line, column, line, column + 1)

    def to(self, other: "Span") -> "Span":
        """The span from the start of this one to the end of ``other``."""
        return Span(self.line, self.column, other.end_line, other.end_column)


UNKNOWN_SPAN = Span(1, 1, 1, 2)


@dataclass(frozen=True)
class SourceFile:
    """The text of one scene file and the name under which diagnostics report it."""

    text: str
    filename: str = "<input>"

    def __post_init__(self):
        # A byte order mark at the start says the file is UTF-8; it is not part of the text.
        # It is dropped here, where text becomes a source file, and nowhere else: one BOM at
        # the start is accepted, a second one is an unexpected character like any other.
        if self.text.startswith("\ufeff"):
            object.__setattr__(self, "text", self.text[1:])

    def lines(self) -> tuple[str, ...]:
        """The lines as the parser counts them: split at "\n" only (a "\r" before it dropped).

        ``str.splitlines`` also splits at form feeds, "\x1c", "\u2028" and more, which
        would put diagnostics on the wrong line. Split once per file: a file with tens of
        thousands of diagnostics formats each in constant time.
        """
        return self._lines

    @functools.cached_property
    def _lines(self) -> tuple[str, ...]:
        return tuple(line[:-1] if line.endswith("\r") else line for line in self.text.split("\n"))

    def line_text(self, line: int) -> str:
        lines = self._lines
        if 1 <= line <= len(lines):
            return lines[line - 1]
        return ""

    def end(self) -> "Span":
        """Where the end of the file is reported: just after its last non-blank character."""
        content = self.text.rstrip()
        line = content.count("\n") + 1
        column = len(content) - (content.rfind("\n") + 1) + 1
        return Span.point(line, column)
