"""Textures (thesis 7): a material's ``texture:`` laid on by its ``projection``, with the thesis's blend of two."""

from __future__ import annotations

from dataclasses import dataclass

from ..expr import glsl_float
from ..settings import MaterialSpec
from ..source_map import Chunk
from .base import Effect, Frame

_PLANES = {"planar": "xy", "planar_xz": "xz", "planar_yz": "yz"}
_DESCRIPTIONS = {
    "spherical": "spherical projection uv = (atan(n.x, n.z) / 2pi + 0.5, n.y / 2 + 0.5), n = normalize(p)",
    "planar": "planar projection onto the XY plane",
    "planar_xz": "planar projection onto the XZ plane",
    "planar_yz": "planar projection onto the YZ plane",
    "triplanar": "triplanar projection weighted by |n|",
}


def function_name(material: MaterialSpec) -> str:
    """The GLSL function giving the texture's colour of ``material`` at (p, n)."""
    return f"texture{material.material_id}"


@dataclass(frozen=True)
class Texture(Effect):
    def used(self, frame: Frame) -> bool:
        return bool(textured(frame))

    def functions(self, frame: Frame) -> list[Chunk]:
        return [Chunk(self.render(self.material_context(material)), material.span) for material in textured(frame)]

    def material_context(self, material: MaterialSpec) -> dict:
        texture = material.texture
        blend = texture.blend
        description = _DESCRIPTIONS[texture.projection]
        if texture.scale != 1.0:
            description += f", {texture.scale:g} repetitions per unit"
        return dict(
            function=function_name(material),
            label=f"material '{material.name}'" if material.name else f"material {material.material_id}",
            description=description,
            channel=texture.channel,
            blend=blend,
            power=glsl_float(blend.power) if blend else "",
            mask_uv="uv" if not blend or blend.scale == 1.0 else f"uv * {glsl_float(blend.scale)}",
            mask_gain="" if not blend or blend.gain == 1.0 else f" * {glsl_float(blend.gain)}",
            projection=texture.projection,
            plane=_PLANES.get(texture.projection, ""),
            scaled="" if texture.scale == 1.0 else f" * {glsl_float(texture.scale)}",
        )


def textured(frame: Frame) -> list[MaterialSpec]:
    return [m for m in frame.surfaces.materials if m.texture is not None]

EFFECT = Texture("texture", "a material's texture by projection (spherical, planar, triplanar), optionally the "
                 "thesis's blend of two through a mask", "texture.glsl.j2", summary="textures",
                 when="a material with a texture")
