"""Loading the jinja2 templates of generated GLSL (shipped as the ``sdflang.templates`` package)."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Optional

import jinja2

from .data_files import data_folder


@functools.lru_cache(maxsize=None)
def environment(folder: Optional[Path] = None) -> jinja2.Environment:
    """The templates of ``folder`` (default: the package's; an effect may keep its own beside it)."""
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(folder or data_folder("templates"))),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )


def render(name: str, **context) -> str:
    return environment().get_template(name).render(**context)


def comment_safe(text: str) -> str:
    """``text`` fit for a GLSL line comment: printable ASCII only, so that no file name
    can end the comment (a newline), continue it (a final backslash) or upset a WebGL
    front end that accepts only ASCII source."""
    safe = "".join(ch if " " <= ch <= "~" else "?" for ch in text)
    return safe[:-1] + "?" if safe.endswith("\\") else safe
