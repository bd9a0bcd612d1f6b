"""How generated output names the scene file it came from, without leaking where it was built.

A shader's banner (and a bench report) names its scene so a reader can find the source, but
output that is published must not carry the author's directory names, and the same scene
must give the same bytes wherever it is compiled. So the name is:

* relative to the working directory when the file is under it (``examples/card.sdf``,
  also when it was given as an absolute path or as ``./examples/card.sdf``);
* else the name as given when it is relative (``../card.sdf``);
* else, an absolute path outside the working directory, its base name (``card.sdf``).

Names that are not paths (``<stdin>``, ``<input>``) stay as they are.
"""

from __future__ import annotations

import os
import posixpath
from typing import Optional


def output_name(filename: str, cwd: Optional[str] = None) -> str:
    """``filename`` as generated output shows it (see the module's docstring)."""
    if filename.startswith("<") and filename.endswith(">"):
        return filename
    here = os.path.abspath(cwd or os.getcwd())
    absolute = os.path.normpath(os.path.join(here, filename))
    if os.path.commonpath([here, absolute]) == here and absolute != here:
        return os.path.relpath(absolute, here).replace(os.sep, posixpath.sep)
    if not os.path.isabs(filename):
        return filename
    return os.path.basename(filename)
