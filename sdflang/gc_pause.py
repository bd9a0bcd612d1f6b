"""The cycle collector paused while the compiler runs.

Python's collector walks every live container object in its full passes, and allocating
many objects triggers them: while a compile builds a scene of 10,000 nodes (syntax tree,
scene IR, analysis, GLSL lines) the collector took about a third of its time. The
compiler's objects are trees that reference counting frees; they form no cycles worth
finding mid-compile. So compiling pauses the collector and resumes it afterwards, when
whatever cycles there are get collected as usual.
"""

from __future__ import annotations

import gc
from contextlib import contextmanager
from typing import Iterator


@contextmanager
def collector_paused() -> Iterator[None]:
    """Run with the cycle collector off (and leave it as it was: nested uses keep it off)."""
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()
