"""Mapping generated GLSL lines back to the .sdf positions that produced them.

Every statement the generator writes ends with a ``// LINE:COL name`` tag; a helper
function maps to the first scene node that needed it: the ``helper_uses`` the
generator kept, or else the first tagged line that calls it (directly, or through
the helpers that call it). Lines written by templates (the marcher, the lighting, a
light's code) map to the statement that asked for them (``regions``), or to the scene
expression where they come from a default. A GLSL compiler's error at an output line is thus
reported at the .sdf line, as a compiler bug rather than the user's fault.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Optional

from .source import Span

_TAG = re.compile(r"//\s*(\d+):(\d+)\b")
_FUNCTION_HEADER = re.compile(r"^\s*(?:float|vec[234]|void|bool|int|mat[234])\s+(\w+)\s*\(")


@dataclass(frozen=True)
class SourceMap:
    # output line number (1-based) -> .sdf span
    lines: dict = field(default_factory=dict)

    @staticmethod
    def from_glsl(glsl: str, helper_uses: Optional[dict] = None, regions: Optional[dict] = None) -> "SourceMap":
        """The map of a generated text: its ``// L:C`` tags first, then ``regions``
        (output line -> the span of the statement whose template wrote that line), then
        for untagged lines of a function the first tag in that function."""
        mapping: dict[int, Span] = {}
        current_function: Optional[str] = None
        first_tag_in_function: dict[str, Span] = {}
        pending: list[tuple[int, str]] = []
        lines: list[tuple[Optional[str], str, Optional[Span]]] = []
        for number, text in enumerate(glsl.splitlines(), start=1):
            header = _FUNCTION_HEADER.match(text)
            if header:
                current_function = header.group(1)
            tag = _TAG.search(text)
            span = None
            if tag:
                span = Span.point(int(tag.group(1)), int(tag.group(2)))
                mapping[number] = span
                if current_function:
                    first_tag_in_function.setdefault(current_function, span)
            elif current_function:
                pending.append((number, current_function))
            lines.append((current_function, text.split("//", 1)[0], span))
        for number, span in (regions or {}).items():
            mapping.setdefault(number, span)
        uses = dict(helper_uses or {})
        for function in {function for _, function in pending}:
            if function not in uses:
                found = _first_call(function, lines)
                if found is not None:
                    uses[function] = found
        for number, function in pending:
            span = uses.get(function) or first_tag_in_function.get(function)
            if span is not None:
                mapping.setdefault(number, span)
        return SourceMap(mapping)

    def locate(self, glsl_line: int) -> Optional[Span]:
        return self.lines.get(glsl_line)


def _first_call(function: str, lines, seen: frozenset = frozenset()) -> Optional[Span]:
    """The .sdf span of the earliest tagged line that calls ``function``, directly or through helpers."""
    found = _earliest_call(function, lines, seen)
    return found[1] if found else None


def _earliest_call(function: str, lines, seen: frozenset) -> Optional[tuple[int, Span]]:
    seen = seen | {function}
    call = re.compile(rf"\b{re.escape(function)}\s*\(")
    best: Optional[tuple[int, Span]] = None
    for number, (caller, code, span) in enumerate(lines):
        if caller == function or not call.search(code):
            continue
        if span is not None:
            candidate = (number, span)
        elif caller is not None and caller not in seen:
            candidate = _earliest_call(caller, lines, seen)
        else:
            candidate = None
        if candidate is not None and (best is None or candidate[0] < best[0]):
            best = candidate
    return best
