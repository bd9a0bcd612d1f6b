"""What accuracy costs in time: render a scene under a grid of marcher settings and measure.

For each setting, :func:`run_bench` measures the time per frame (GL timer queries on a GPU;
the wall clock around draw + ``ctx.finish()`` on a CPU rasterizer, whose timer queries do
not measure shading), the iterations per pixel (from the steps view) and the error against a
reference render at strict settings (from the steps, normal and colour views, rendered raw
into a float framebuffer). :func:`scene_size_bench` measures how compile time, GLSL size,
driver compile time and frame time grow with the number of primitives.

Every figure says which clock it comes from; nothing here is estimated.
"""

from __future__ import annotations

import dataclasses
import io
import itertools
import json
import math
import os
import statistics
import sys
import time
from dataclasses import dataclass
from typing import Callable, Iterable, Optional, Sequence

import numpy as np

from . import gl
from .compile_bench import grid_primitives
from .options import CONSTRUCTORS, POINT, Option, swept_options, swept_values, with_swept
from .output_name import output_name
from .output_files import write_file
from .views import ViewPixels

SCHEMA = "sdflang-bench/1"

# Renderers whose GL timer queries do not measure the shading work (CPU rasterizers).
CPU_RENDERERS = ("llvmpipe", "softpipe", "swrast", "swiftshader", "lavapipe")


# --- settings -------------------------------------------------------------------------------


def _choice(*options: str) -> Callable[[str], str]:
    def parse(text: str) -> str:
        if text not in options:
            raise ValueError(f"must be one of {', '.join(options)}")
        return text

    return parse


@dataclass(frozen=True)
class Parameter:
    """One marcher setting the bench can vary."""

    name: str
    doc: str
    parse: Callable[[str], object]
    default: object
    strict: object  # the reference render's value
    sweep: tuple  # the default sweep's values


@dataclass(frozen=True)
class Setting:
    """Values of every parameter, in the order of the parameter table."""

    values: tuple[tuple[str, object], ...]

    def __getitem__(self, name: str):
        return dict(self.values)[name]

    def replace(self, **changes) -> "Setting":
        return Setting(tuple((name, changes.get(name, value)) for name, value in self.values))

    def label(self, against: Optional["Setting"] = None) -> str:
        """``name=value`` for the values that differ from ``against`` (all of them without it)."""
        parts = [f"{name}={_format_value(value)}" for name, value in self.values
                 if against is None or against[name] != value]
        return " ".join(parts) or "default"

    def as_json(self) -> dict:
        return dict(self.values)


def _format_value(value) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


# --- the shader under test --------------------------------------------------------------------


_SHADOW_KINDS = tuple(s for s in CONSTRUCTORS[POINT].option("shadow").symbols if s != "none")


def _option_parameter(option: Option) -> Parameter:
    """A marcher option as a bench parameter: the scene's value by default, its declared sweep and strict value."""
    return Parameter(option.name, option.doc, option.parse_text, None, option.strict, option.sweep)


class ShaderBackend:
    """Builds the shader of a scene for a setting and a view: the ``shadertoy`` target with the
    setting written into the checked scene's marcher and lights, and the debug views of
    :mod:`sdflang.views` where a view is asked for (the timed shader has none)."""

    @property
    def parameters(self) -> tuple[Parameter, ...]:
        """The marcher's and the look's options that declare sweep values (sdflang.options), then every light's shadow."""
        return (
            *(_option_parameter(option) for option in swept_options()),
            Parameter("shadows", "every light's shadow: as the scene states, off, hard or soft",
                      _choice("scene", "off", *_SHADOW_KINDS), "scene", "scene", ("scene", "off", *_SHADOW_KINDS)),
        )

    def __init__(self, params: Optional[dict] = None):
        self._scenes: dict = {}
        self.params = dict(params or {})  # values for the scene's params (--param NAME=VALUE)

    def scene(self, source):
        """The checked scene; :class:`CompileError` for bad input or a 2D scene (nothing to march)."""
        from .compiler import analyse, require_3d
        from .params import ParamMode

        key = (source.filename, source.text)
        if key not in self._scenes:
            scene = analyse(source, ParamMode(values=self.params))
            require_3d(scene, "bench measures the marcher: it needs a 3D scene")
            self._scenes[key] = scene
        return self._scenes[key]

    def default_setting(self, source) -> Setting:
        """What the scene states (the thesis's defaults where it states nothing)."""
        stated = swept_values(self.scene(source).settings)
        return Setting(tuple((p.name, stated.get(p.name, p.default)) for p in self.parameters))

    def strict_setting(self) -> Setting:
        return Setting(tuple((p.name, p.strict) for p in self.parameters))

    def parameter(self, name: str) -> Parameter:
        for parameter in self.parameters:
            if parameter.name == name:
                return parameter
        raise KeyError(name)

    def configured(self, source, setting: Setting):
        """The checked scene with ``setting`` in its marcher and lights."""
        scene = self.scene(source)
        settings = scene.settings
        settings = with_swept(settings, {option.name: setting[option.name] for option in swept_options()})
        lights = settings.lights
        if setting["shadows"] != "scene":
            shadow = "none" if setting["shadows"] == "off" else setting["shadows"]
            lights = tuple(dataclasses.replace(light, shadow=shadow) for light in lights)
        return dataclasses.replace(scene, settings=dataclasses.replace(settings, lights=lights))

    def build(self, source, setting: Setting, view: str, raw: bool) -> str:
        from .compiler import compile_scene

        scene = self.configured(source, setting)
        if view == "color" and not raw:
            return compile_scene(scene).glsl
        return ("#define SDF_RAW\n" if raw else "") + compile_scene(scene, view=view).glsl


def default_backend(params: Optional[dict] = None) -> ShaderBackend:
    return ShaderBackend(params)


# --- sweeps -------------------------------------------------------------------------------


def parse_sweep(specs: Sequence[str], backend: ShaderBackend) -> dict[str, tuple]:
    """``NAME=V1,V2,...`` strings -> {name: values}; raises ValueError with a readable message."""
    sweep: dict[str, tuple] = {}
    for spec in specs:
        name, equals, values = spec.partition("=")
        name = name.strip()
        names = [p.name for p in backend.parameters]
        if not equals or not values.strip():
            raise ValueError(f"--sweep {spec!r}: expected NAME=V1,V2,...")
        if name not in names:
            raise ValueError(f"--sweep {spec!r}: unknown setting {name!r}; settings: {', '.join(names)}")
        parameter = backend.parameter(name)
        parsed = []
        for text in values.split(","):
            try:
                parsed.append(parameter.parse(text.strip()))
            except ValueError as error:
                raise ValueError(f"--sweep {spec!r}: {name} value {text.strip()!r}: {error}") from None
        sweep[name] = tuple(dict.fromkeys(parsed))
    return sweep


def grid(base: Setting, sweep: dict[str, tuple]) -> list[Setting]:
    """Every combination of the swept values, the other parameters at ``base``."""
    names = list(sweep)
    return [base.replace(**dict(zip(names, combo))) for combo in itertools.product(*(sweep[n] for n in names))]


def default_sweep(backend: ShaderBackend, source) -> list[Setting]:
    """The grid of steps x epsilon x step factor, then each other parameter varied alone."""
    base = backend.default_setting(source)
    main = ("steps", "epsilon", "step_factor")
    settings = grid(base, {name: backend.parameter(name).sweep for name in main})
    for parameter in backend.parameters:
        if parameter.name not in main:
            settings += grid(base, {parameter.name: parameter.sweep})
    return list(dict.fromkeys(settings))


# --- measurement ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Timing:
    """Milliseconds per frame of N frames on one clock."""

    clock: str  # "gl-timer-query" or "wall"
    samples: tuple[float, ...]

    @property
    def median(self) -> float:
        return statistics.median(self.samples)

    def as_json(self) -> dict:
        values = np.array(self.samples)
        return {
            "clock": self.clock,
            "median": float(np.median(values)),
            "p25": float(np.percentile(values, 25)),
            "p75": float(np.percentile(values, 75)),
            "min": float(values.min()),
            "max": float(values.max()),
            "frames": len(self.samples),
        }


def is_cpu_renderer(name: str) -> bool:
    return any(word in name.lower() for word in CPU_RENDERERS)


def choose_clock(requested: str = "auto") -> str:
    """The clock whose figures measure shading on this device: timer queries on a GPU, the wall
    clock on a CPU rasterizer (llvmpipe's timer queries leave out the shading)."""
    if requested != "auto":
        return requested
    return "wall" if is_cpu_renderer(gl.renderer_name()) else "gl-timer-query"


def time_frames(renderer: gl.ShadertoyRenderer, frames: int, warmup: int) -> tuple[Timing, Timing]:
    """Draw ``warmup`` frames, then ``frames`` timed ones: each with a fresh timer query around
    the draw, and the wall clock around draw + ``ctx.finish()``. Returns (gpu, wall)."""
    ctx = renderer.ctx
    renderer.bind_inputs(gl.ShadertoyInputs())
    for _ in range(warmup):
        renderer.draw()
    ctx.finish()
    gpu, wall = [], []
    for _ in range(frames):
        query = ctx.query(time=True)
        start = time.perf_counter()
        with query:
            renderer.draw()
        ctx.finish()
        wall.append((time.perf_counter() - start) * 1e3)
        gpu.append(query.elapsed / 1e6)
    return Timing("gl-timer-query", tuple(gpu)), Timing("wall", tuple(wall))


def time_interleaved(renderers: Sequence[gl.ShadertoyRenderer], frames: int, warmup: int,
                     after_each: Callable[[], None] = lambda: None) -> list[tuple[Timing, Timing]]:
    """:func:`time_frames` for several shaders, one frame of each in turn, so that a change of
    the machine's load (other processes on a CPU renderer, clocks on a GPU) hits every
    setting alike instead of the few that were timed at that moment."""
    samples = [([], []) for _ in renderers]
    for renderer in renderers:
        renderer.bind_inputs(gl.ShadertoyInputs())
        for _ in range(warmup):
            renderer.draw()
        renderer.ctx.finish()
    for _ in range(frames):
        for renderer, (gpu, wall) in zip(renderers, samples):
            one_gpu, one_wall = time_frames(renderer, 1, 0)
            gpu.extend(one_gpu.samples)
            wall.extend(one_wall.samples)
    for _ in renderers:
        after_each()
    return [(Timing("gl-timer-query", tuple(gpu)), Timing("wall", tuple(wall))) for gpu, wall in samples]


@dataclass(frozen=True)
class Views:
    """The raw views of one setting's render."""

    steps: ViewPixels
    depth: ViewPixels
    normal: ViewPixels
    color: ViewPixels

    @property
    def hit(self) -> np.ndarray:
        return self.steps.hit


def render_views(backend: ShaderBackend, source, setting: Setting, size: tuple[int, int]) -> Views:
    out = {}
    for view in ("steps", "depth", "normal", "color"):
        renderer = gl.ShadertoyRenderer(backend.build(source, setting, view, raw=True), size, float_output=True)
        try:
            out[view] = ViewPixels(view, renderer.render())
        finally:
            renderer.release()
    return Views(**out)


@dataclass(frozen=True)
class Errors:
    """How far a render is from the reference render, pixel by pixel."""

    hit_miss_share: float  # share of pixels whose hit/miss differs
    depth_mean: float  # over pixels that both hit: |t - t_ref|
    depth_max: float
    normal_deg_mean: float  # over pixels that both hit: angle between the normals (NaN normals: 180)
    color_rmse: float  # over all pixels, colours in [0, 1]

    def as_json(self) -> dict:
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


def errors(render: Views, reference: Views) -> Errors:
    hit, ref_hit = render.hit, reference.hit
    both = hit & ref_hit
    depth_error = np.abs(render.depth.values[..., 0] - reference.depth.values[..., 0])[both].astype(np.float64)
    n = render.normal.values[..., :3][both].astype(np.float64)
    m = reference.normal.values[..., :3][both].astype(np.float64)
    # atan2(|n x m|, n.m): accurate for small angles, where arccos of a rounded dot product is not
    angle = np.degrees(np.arctan2(np.linalg.norm(np.cross(n, m), axis=-1), np.sum(n * m, axis=-1)))
    angle = np.nan_to_num(angle, nan=180.0)
    color = np.clip(np.nan_to_num(render.color.values[..., :3], nan=0.0), 0, 1).astype(np.float64)
    ref_color = np.clip(np.nan_to_num(reference.color.values[..., :3], nan=0.0), 0, 1).astype(np.float64)
    return Errors(
        hit_miss_share=float(np.mean(hit != ref_hit)),
        depth_mean=float(depth_error.mean()) if depth_error.size else 0.0,
        depth_max=float(depth_error.max()) if depth_error.size else 0.0,
        normal_deg_mean=float(angle.mean()) if angle.size else 0.0,
        color_rmse=float(np.sqrt(np.mean((color - ref_color) ** 2))),
    )


@dataclass(frozen=True)
class Row:
    setting: Setting
    label: str
    is_default: bool
    is_reference: bool
    time: Timing  # on the chosen clock
    gpu: Timing
    wall: Timing
    iterations_mean: float
    iterations_max: float
    capped_share: float  # rays stopped by the step limit
    hit_share: float
    errors: Errors

    def as_json(self) -> dict:
        return {
            "setting": self.setting.as_json(),
            "label": self.label,
            "is_default": self.is_default,
            "is_reference": self.is_reference,
            "time_ms": self.time.as_json(),
            "gpu_timer_ms": self.gpu.as_json(),
            "wall_ms": self.wall.as_json(),
            "iterations": {"mean": self.iterations_mean, "max": self.iterations_max},
            "capped_share": self.capped_share,
            "hit_share": self.hit_share,
            "error": self.errors.as_json(),
        }


# Error budget keys: their short names on the command line, and the Errors field each bounds.
BUDGET_KEYS = {"hit": "hit_miss_share", "depth": "depth_mean", "depth_max": "depth_max",
               "normal": "normal_deg_mean", "rmse": "color_rmse"}
DEFAULT_BUDGET = {"hit_miss_share": 0.01, "normal_deg_mean": 1.0, "color_rmse": 0.05}


def parse_budget(text: str) -> dict[str, float]:
    """``hit=0.001,rmse=0.01,...`` -> {Errors field: bound}."""
    budget = {}
    for part in text.split(","):
        key, equals, value = part.partition("=")
        key = key.strip()
        if not equals or key not in BUDGET_KEYS:
            raise ValueError(f"--budget {text!r}: expected KEY=VALUE,... with keys {', '.join(BUDGET_KEYS)}")
        try:
            budget[BUDGET_KEYS[key]] = float(value)
        except ValueError:
            raise ValueError(f"--budget {text!r}: {value!r} is not a number") from None
    return budget


def within(errors_: dict[str, float], budget: dict[str, float]) -> bool:
    """Whether errors (``Errors.as_json``) are within the budget."""
    return all(errors_[key] <= bound for key, bound in budget.items())


def recommend(rows: list[dict], budget: dict[str, float]) -> Optional[str]:
    """The label of the setting to recommend, from rows in their JSON form (``Row.as_json``), so that
    the report judges a stored run by today's rule: the cheapest setting within the budget. Settings
    whose frame times the run cannot tell apart from the cheapest's (the p25 of their frames is at or
    below its p75) count as cheap as it, so noise does not pick among them; of those, the default
    (no change for nothing), else the lowest colour error, then the fewest iterations."""
    candidates = [row for row in rows if not row["is_reference"] and within(row["error"], budget)]
    if not candidates:
        return None
    cheapest = min(candidates, key=lambda row: (row["time_ms"]["median"], row["iterations"]["mean"]))
    as_cheap = [row for row in candidates if row["time_ms"]["p25"] <= cheapest["time_ms"]["p75"]]
    return min(as_cheap, key=lambda row: (not row["is_default"], row["error"]["color_rmse"],
                                          row["iterations"]["mean"], row["time_ms"]["median"]))["label"]


@dataclass(frozen=True)
class BenchResult:
    scene: str
    device: str
    clock: str
    size: tuple[int, int]
    frames: int
    warmup: int
    reference: Setting
    default: Setting
    budget: dict
    rows: tuple[Row, ...]

    def recommended(self) -> Optional[Row]:
        """The setting ``recommend`` picks (times on the chosen clock)."""
        label = recommend([row.as_json() for row in self.rows], self.budget)
        return next((row for row in self.rows if row.label == label), None)

    def pareto(self) -> list[Row]:
        """Rows no other row beats in both time and colour error."""
        rows = sorted(self.rows, key=lambda r: (r.time.median, r.errors.color_rmse))
        front, best = [], math.inf
        for row in rows:
            if row.errors.color_rmse < best:
                front.append(row)
                best = row.errors.color_rmse
        return front

    def as_json(self) -> dict:
        recommended = self.recommended()
        return {
            "schema": SCHEMA,
            "scene": self.scene,
            "device": self.device,
            "clock": self.clock,
            "size": list(self.size),
            "frames": self.frames,
            "warmup": self.warmup,
            "reference": self.reference.as_json(),
            "default": self.default.as_json(),
            "budget": self.budget,
            "recommended": recommended.label if recommended else None,
            "pareto": [row.label for row in self.pareto()],
            "rows": [row.as_json() for row in self.rows],
        }


class _Progress:
    """A progress bar on standard error (tqdm when installed)."""

    def __init__(self, total: int, description: str, enabled: bool):
        self.bar = None
        if enabled:
            try:
                from tqdm import tqdm

                self.bar = tqdm(total=total, desc=description, file=sys.stderr, leave=False)
            except ImportError:
                self.bar = None

    def step(self, label: str) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(label[:40])
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_bench(source, settings: Sequence[Setting], size: tuple[int, int] = (320, 180), frames: int = 10,
              warmup: int = 3, backend: Optional[ShaderBackend] = None, budget: Optional[dict] = None,
              clock: str = "auto", reference: Optional[Setting] = None, progress: bool = False) -> BenchResult:
    """Render ``source`` (a :class:`SourceFile`) under each setting and measure it.

    The reference render (strict settings) comes first and is a row of its own.
    """
    backend = backend or default_backend()
    reference = reference or backend.strict_setting()
    default = backend.default_setting(source)
    chosen = choose_clock(clock)
    ordered = [reference] + [s for s in dict.fromkeys(settings) if s != reference]
    bar = _Progress(2 * len(ordered), "bench", progress)
    rows = []
    renderers = []
    try:
        # Rendered once more as its own row: its zero error shows the renders are deterministic.
        reference_views = render_views(backend, source, reference, size)
        measured = []
        for setting in ordered:
            views = render_views(backend, source, setting, size)
            measured.append((setting, views, errors(views, reference_views)))
            renderers.append(gl.ShadertoyRenderer(backend.build(source, setting, "color", raw=False), size))
            bar.step(setting.label(default))
        timings = time_interleaved(renderers, frames, warmup, lambda: bar.step("timing"))
        for (setting, views, error), (gpu, wall) in zip(measured, timings):
            steps = views.steps.values
            rows.append(Row(
                setting=setting,
                label=setting.label(default),
                is_default=setting == default,
                is_reference=setting == reference,
                time=gpu if chosen == "gl-timer-query" else wall,
                gpu=gpu,
                wall=wall,
                iterations_mean=float(steps[..., 0].mean()),
                iterations_max=float(steps[..., 0].max()),
                capped_share=float(np.mean(steps[..., 2] > 0.5)),
                hit_share=float(np.mean(views.hit)),
                errors=error,
            ))
    finally:
        for renderer in renderers:
            renderer.release()
        bar.close()
    return BenchResult(
        scene=output_name(source.filename), device=gl.renderer_name(), clock=chosen, size=size, frames=frames, warmup=warmup,
        reference=reference, default=default, budget=dict(DEFAULT_BUDGET if budget is None else budget),
        rows=tuple(rows))


# --- cost against scene size -----------------------------------------------------------------


def generated_scene(count: int) -> str:
    """A scene of ``count`` small primitives (spheres, boxes, tori in turn) on a grid facing the camera."""
    shapes = grid_primitives(count)
    body = ",\n".join(shapes)
    return f"// {count} primitives, generated by sdflang bench\nunion(\n{body}\n)\n" if count > 1 else shapes[0].strip() + "\n"


@dataclass(frozen=True)
class SizeRow:
    primitives: int
    compile_s: float  # sdflang: text -> GLSL
    glsl_bytes: int
    glsl_lines: int
    link_s: float  # the GL driver: compiling and linking the program
    first_frame_s: float  # the first frame (drivers that compile lazily do it here) + finish
    time: Timing

    def as_json(self) -> dict:
        return {"primitives": self.primitives, "compile_s": self.compile_s, "glsl_bytes": self.glsl_bytes,
                "glsl_lines": self.glsl_lines, "link_s": self.link_s, "first_frame_s": self.first_frame_s,
                "time_ms": self.time.as_json()}


def scene_size_bench(counts: Iterable[int], size: tuple[int, int] = (320, 180), frames: int = 5, warmup: int = 1,
                     backend: Optional[ShaderBackend] = None, setting: Optional[Setting] = None,
                     clock: str = "auto", progress: bool = False) -> list[SizeRow]:
    from .source import SourceFile

    backend = backend or default_backend()
    chosen = choose_clock(clock)
    counts = list(counts)
    bar = _Progress(len(counts), "scene size", progress)
    rows = []
    warm_up = SourceFile(generated_scene(1), "<warm-up>")
    backend.build(warm_up, setting or backend.default_setting(warm_up), "color", raw=False)  # imports, grammar
    try:
        for count in counts:
            source = SourceFile(generated_scene(count), f"<{count} primitives>")
            start = time.perf_counter()
            glsl = backend.build(source, setting or backend.default_setting(source), "color", raw=False)
            compile_s = time.perf_counter() - start
            start = time.perf_counter()
            renderer = gl.ShadertoyRenderer(glsl, size)
            link_s = time.perf_counter() - start
            try:
                renderer.bind_inputs(gl.ShadertoyInputs())
                start = time.perf_counter()
                renderer.draw()
                renderer.ctx.finish()
                first_frame_s = time.perf_counter() - start
                gpu, wall = time_frames(renderer, frames, warmup)
            finally:
                renderer.release()
            rows.append(SizeRow(count, compile_s, len(glsl.encode()), glsl.count("\n") + 1, link_s, first_frame_s,
                                gpu if chosen == "gl-timer-query" else wall))
            bar.step(f"{count} primitives")
    finally:
        bar.close()
    return rows


# --- output -----------------------------------------------------------------------------------


def format_table(result: BenchResult) -> str:
    clock = "GPU timer query" if result.clock == "gl-timer-query" else "wall clock (draw + finish)"
    recommended = result.recommended()
    pareto = {row.label for row in result.pareto()}
    lines = [
        f"scene {result.scene} at {result.size[0]}x{result.size[1]} on {result.device}",
        f"time: median of {result.frames} frames after {result.warmup} warm-up frames, {clock}",
        f"reference (strict): {result.reference.label()}",
        f"default: {result.default.label()}",
        "",
    ]
    header = ("setting", "ms", "spread", "iter", "max", "capped", "hit/miss", "depth", "depth max", "normal°",
              "rmse", "")
    table = []
    for row in result.rows:
        t = row.time.as_json()
        marks = ("R" if row.is_reference else "") + ("D" if row.is_default else "") + \
                ("*" if row.label in pareto else "") + ("<" if row is recommended else "")
        table.append((
            "reference" if row.is_reference else row.label, f"{t['median']:.3f}", f"{t['p25']:.3f}-{t['p75']:.3f}",
            f"{row.iterations_mean:.1f}", f"{row.iterations_max:.0f}", f"{row.capped_share:.2%}",
            f"{row.errors.hit_miss_share:.3%}", f"{row.errors.depth_mean:.2e}", f"{row.errors.depth_max:.2e}",
            f"{row.errors.normal_deg_mean:.3f}", f"{row.errors.color_rmse:.4f}", marks,
        ))
    widths = [max(len(header[i]), *(len(r[i]) for r in table)) for i in range(len(header))]
    lines.append("  ".join(h.ljust(w) for h, w in zip(header, widths)).rstrip())
    for r in table:
        lines.append("  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))).rstrip())
    lines.append("")
    lines.append("R reference, D default, * on the Pareto front (time vs colour RMSE), < recommended")
    budget = ", ".join(f"{k} <= {v:g}" for k, v in result.budget.items())
    if recommended:
        lines.append(f"recommended within the budget ({budget}): {recommended.label}")
    else:
        lines.append(f"no setting is within the budget ({budget})")
    return "\n".join(lines) + "\n"


def format_size_table(rows: Sequence[SizeRow], device: str) -> str:
    clock = rows[0].time.clock if rows else ""
    lines = [f"cost against scene size on {device} (frame time: {clock})",
             "primitives  compile s  GLSL bytes  lines  driver link s  first frame s  frame ms"]
    for row in rows:
        lines.append(f"{row.primitives:>10}  {row.compile_s:9.4f}  {row.glsl_bytes:10}  {row.glsl_lines:5}  "
                     f"{row.link_s:13.4f}  {row.first_frame_s:13.4f}  {row.time.median:8.3f}")
    return "\n".join(lines) + "\n"


def check_plotting() -> None:
    """Raise ImportError, saying what to install, if :func:`plot` cannot work here (check before benching)."""
    try:
        import matplotlib  # noqa: F401
    except ImportError as error:
        raise ImportError(f"--plot needs the Python package matplotlib ({error}); "
                          "install it with: pip install matplotlib") from None


def plot(result: BenchResult, path: str, error: str = "color_rmse") -> None:
    """Time against error, the Pareto front drawn, the default and the recommendation marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7, 4.5), dpi=110)
    rows = [row for row in result.rows if not row.is_reference]
    floor = _plot_floor([getattr(row.errors, error) for row in result.rows])
    xs = [row.time.median for row in rows]
    ys = [max(getattr(row.errors, error), floor) for row in rows]
    axes.scatter(xs, ys, s=18, color="0.55", label="settings", zorder=2)
    front = [row for row in result.pareto() if not row.is_reference]
    axes.plot([r.time.median for r in front], [max(getattr(r.errors, error), floor) for r in front],
              color="tab:blue", marker="o", markersize=4, label="Pareto front", zorder=3)
    for row in rows:
        if row.is_default:
            axes.scatter([row.time.median], [max(getattr(row.errors, error), floor)], s=90, marker="*",
                         color="tab:orange", label="default", zorder=4)
    recommended = result.recommended()
    if recommended:
        axes.scatter([recommended.time.median], [max(getattr(recommended.errors, error), floor)], s=80,
                     facecolors="none", edgecolors="tab:green", linewidths=2, label="recommended", zorder=5)
    for row in front:
        axes.annotate(row.label, (row.time.median, max(getattr(row.errors, error), floor)), fontsize=6,
                      xytext=(3, 3), textcoords="offset points")
    axes.set_yscale("log")
    clock = "GPU timer query" if result.clock == "gl-timer-query" else "wall clock"
    axes.set_xlabel(f"time per frame, ms ({clock}, median of {result.frames})")
    axes.set_ylabel(f"{error.replace('_', ' ')} against the reference (floor {floor:.0e})")
    axes.set_title(f"{result.scene} at {result.size[0]}x{result.size[1]}\n{result.device}", fontsize=9)
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=7)
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format=os.path.splitext(path)[1][1:].lower() or "png")
    plt.close(figure)
    write_file(path, buffer.getvalue())


def _plot_floor(values: Sequence[float]) -> float:
    """Zero errors drawn on a log scale: a tenth of the smallest non-zero error (or 1e-6)."""
    positive = [v for v in values if v > 0]
    return min(positive) / 10 if positive else 1e-6


def json_text(document: dict) -> str:
    return json.dumps(document, indent=2) + "\n"


def write_json(document: dict, path: str) -> None:
    """The results as JSON in ``path`` (by the rule of :mod:`sdflang.output_files`)."""
    write_file(path, json_text(document))
