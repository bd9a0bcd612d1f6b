"""The cycle collector paused while the compiler runs.

Python's collector walks every live container object in its full passes, and allocating
many objects triggers them: while a compile builds a scene of 10,000 nodes (syntax tree,
scene IR, analysis, GLSL lines) the collector took about a third of its time. The
compiler's objects are trees that reference counting frees; they form no cycles worth
finding mid-compile. So compiling pauses the collector and resumes it afterwards.

Resuming it plainly would cost a collection at once: every object the compile made and
that still lives (the result: scene, analysis, GLSL) waits in the youngest generation,
whose count is far past its threshold, so the next allocation walks them all (0.11 s of a
0.87 s compile of 10,000 nodes, to find no garbage). Instead those objects move to the
oldest generation before the collector resumes (``gc.freeze`` then ``gc.unfreeze``: two
list splices), where the next full collection walks them as it walks every long-lived
object; what dies before then is freed by reference counting, and any cycle among them is
found by that full collection. Where something else has frozen objects (``gc.freeze``
before a fork), their freeze is left alone and the collector resumes plainly.
"""

from __future__ import annotations

import gc
from contextlib import contextmanager
from typing import Iterator


def _resume() -> None:
    if gc.get_freeze_count() == 0:
        gc.freeze()
        gc.unfreeze()
    gc.enable()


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
        _resume()
