"""Soft shadows (Quilez's improved penumbra) for lights with ``shadow: soft`` and their ``softness``."""

from __future__ import annotations

from .shadow_hard import Shadow

EFFECT = Shadow("shadow_soft", "a soft shadow: the penumbra estimate of Quilez, sharper with a larger softness k",
                "shadow_soft.glsl.j2", summary="shadows", kind="soft", when="a light with shadow: soft")
