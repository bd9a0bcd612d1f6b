"""Debug views of a rendered scene: what the marcher did at each pixel, not only the colour.

A generated shader selects its view with one line, ``#define SDF_VIEW n`` (so the views
work on Shadertoy too: edit the number); ``#define SDF_RAW`` in addition makes the view
write raw float values instead of display colours, for tools that render into a float
framebuffer (``sdflang render --raw OUT.npy``, ``sdflang bench``).

Raw channels of each view (``hit`` is 1.0 where the ray converged to the surface, else 0.0):

=========  ==================================================================
color      the shaded colour (r, g, b, 1)
steps      (steps taken, hit, 1.0 where the ray stopped at the step limit, 1)
depth      (distance t along the ray where it stopped, hit, 0, 1)
normal     (nx, ny, nz, hit): the unit normal at the hit (0 where no hit)
id         (material id, hit, 0, 1)
lipschitz  (largest |gradient| estimate along the ray, hit, 0, 1): each step's
           secant slope |f(p') - f(p)| / |p' - p|, and the gradient length at the
           hit. Above 1 the field overestimates the distance there.
cost       (primitive evaluations, hit, steps, primitives in the scene): the
           primitives the pixel's scene evaluations computed (the primary march and
           the normal), which a bounding volume hierarchy (marcher(form: tree))
           lowers; the display is a heat map of log(1 + cost) up to
           log(1 + (STEPS + 6) * primitives).
=========  ==================================================================
"""

from __future__ import annotations

from dataclasses import dataclass
import numpy as np

VIEWS: tuple[str, ...] = ("color", "steps", "depth", "normal", "id", "lipschitz", "cost")
VIEW_IDS: dict[str, int] = {name: index for index, name in enumerate(VIEWS)}

# The display colours of the steps view: a heat map from dark blue (few steps) over
# green and yellow to red (the step limit), the same stops in GLSL and in the legend.
HEAT_STOPS: tuple[tuple[float, float, float], ...] = (
    (0.05, 0.05, 0.35), (0.0, 0.45, 0.85), (0.1, 0.75, 0.3), (0.95, 0.85, 0.1), (0.85, 0.1, 0.05),
)


def view_defines(view: str, raw: bool = False) -> str:
    """The lines that select ``view`` in a generated shader (put before the shader)."""
    if view not in VIEW_IDS:
        raise ValueError(f"unknown view {view!r}; views: {', '.join(VIEWS)}")
    lines = [f"#define SDF_VIEW {VIEW_IDS[view]}"]
    if raw:
        lines.append("#define SDF_RAW")
    return "\n".join(lines) + "\n"


def heat_glsl() -> str:
    """``vec3 sdfHeat(float x)``: the steps view's colour for x in [0, 1]."""
    stops = ", ".join(f"vec3({r:.2f}, {g:.2f}, {b:.2f})" for r, g, b in HEAT_STOPS)
    count = len(HEAT_STOPS)
    return f"""vec3 sdfHeat(float x) {{
    vec3 stops[{count}] = vec3[{count}]({stops});
    float s = clamp(x, 0.0, 1.0) * {float(count - 1):.1f};
    int i = int(min(floor(s), {float(count - 2):.1f}));
    return mix(stops[i], stops[i + 1], s - float(i));
}}"""


def heat(x: np.ndarray) -> np.ndarray:
    """The heat map of :func:`heat_glsl` in numpy: (..., 3) floats for x in [0, 1]."""
    stops = np.array(HEAT_STOPS)
    s = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0) * (len(stops) - 1)
    i = np.minimum(np.floor(s), len(stops) - 2).astype(int)
    f = (s - i)[..., None]
    return stops[i] * (1 - f) + stops[i + 1] * f


@dataclass(frozen=True)
class ViewPixels:
    """The raw channels of one view: ``values`` (H, W, 4) float32, top row first."""

    view: str
    values: np.ndarray

    @property
    def hit(self) -> np.ndarray:
        if self.view == "normal":
            return self.values[..., 3] > 0.5
        return self.values[..., 1] > 0.5


def add_steps_labels(image: np.ndarray, steps: int) -> np.ndarray:
    """Number the steps view's legend: the shader draws the colour bar along the bottom edge
    (0 at the left, ``steps`` at the right, white ticks at quarters); this puts the tick values
    on a strip under the image. ``image`` is (H, W, 3|4) uint8; returns the same channels."""
    from PIL import Image, ImageDraw

    height, width, channels = image.shape
    strip = Image.new("RGB", (width, 14), (0, 0, 0))
    draw = ImageDraw.Draw(strip)
    for quarter in range(5):
        x = width * quarter / 4
        text = f"{steps * quarter // 4}" if quarter else "steps: 0"
        text_width = draw.textlength(text)
        left = min(max(x - text_width / 2, 0), width - text_width)
        draw.text((left, 1), text, fill=(255, 255, 255))
    labels = np.asarray(strip, dtype=np.uint8)
    if channels == 4:
        labels = np.concatenate([labels, np.full((14, width, 1), 255, dtype=np.uint8)], axis=-1)
    return np.concatenate([image, labels], axis=0)
