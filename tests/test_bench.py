"""sdflang bench on real GL (llvmpipe here): sane, self-consistent numbers; no timing assertions."""

import dataclasses
import json
import math

import numpy as np
import pytest

from sdflang import bench, cli, gl, scene
from sdflang.compiler import analyse
from sdflang.source import SourceFile

from project_scripts import load_script

SIZE = (48, 32)
SPHERE = SourceFile("sphere(0.3)\n", "sphere.sdf")


@pytest.fixture(scope="module")
def backend():
    return bench.default_backend()


@pytest.fixture(scope="module")
def steps_result(backend):
    settings = bench.grid(backend.default_setting(SPHERE), {"steps": (2, 4, 8, 16, 64)})
    return bench.run_bench(SPHERE, settings, size=SIZE, frames=2, warmup=1, backend=backend)


def _sphere_mask(size, radius):
    """Pixels whose ray from the thesis's eye (0, 0, -1) through the screen at z = 0 meets the sphere."""
    width, height = size
    x = (np.arange(width) + 0.5 - 0.5 * width) / min(size)
    y = (np.arange(height) + 0.5 - 0.5 * height) / min(size)
    u, v = np.meshgrid(x, y[::-1])
    # distance from the origin to the ray: |o x d| with o = (0, 0, -1), d = (u, v, 1) / |(u, v, 1)|
    distance = np.sqrt(u * u + v * v) / np.sqrt(u * u + v * v + 1.0)
    return distance, radius


def test_reference_setting_has_zero_error(steps_result):
    reference = [row for row in steps_result.rows if row.is_reference]
    assert len(reference) == 1
    errors = reference[0].errors
    assert errors.hit_miss_share == 0.0
    assert errors.depth_mean == 0.0 and errors.depth_max == 0.0
    assert errors.normal_deg_mean == 0.0
    assert errors.color_rmse == 0.0


def test_reference_hits_the_analytic_silhouette(steps_result):
    distance, radius = _sphere_mask(SIZE, 0.3)
    reference = next(row for row in steps_result.rows if row.is_reference)
    views = bench.render_views(bench.default_backend(), SPHERE, reference.setting, SIZE)
    clear = np.abs(distance - radius) > 0.01  # away from the silhouette, where pixel centres decide
    assert np.array_equal(views.hit[clear], (distance < radius)[clear])
    assert reference.hit_share == pytest.approx(np.mean(views.hit))


def test_more_steps_never_increase_the_miss_count_on_an_exact_scene(steps_result):
    rows = sorted((row for row in steps_result.rows if not row.is_reference), key=lambda row: row.setting["steps"])
    misses = [round((1.0 - row.hit_share) * SIZE[0] * SIZE[1]) for row in rows]
    assert misses == sorted(misses, reverse=True)
    assert misses[0] > misses[-1]  # two steps are too few for the sphere: the limit is felt


def test_numbers_are_sane(steps_result):
    for row in steps_result.rows:
        steps = row.setting["steps"]
        assert 0.0 <= row.iterations_mean <= row.iterations_max <= steps  # a ray that misses the bounds takes none
        assert row.iterations_max >= 1.0
        assert 0.0 <= row.capped_share <= 1.0 and 0.0 <= row.hit_share <= 1.0
        for name, value in row.errors.as_json().items():
            assert math.isfinite(value) and value >= 0.0, name
        assert row.errors.depth_mean <= row.errors.depth_max
        assert row.errors.color_rmse <= 1.0 and row.errors.hit_miss_share <= 1.0
        assert len(row.time.samples) == 2 and all(sample >= 0.0 for sample in row.wall.samples)
    step_limited = next(row for row in steps_result.rows if row.setting["steps"] == 2)
    assert step_limited.iterations_max == 2
    assert step_limited.capped_share > 0.0


def test_clock_follows_the_renderer(steps_result):
    expected = "wall" if bench.is_cpu_renderer(gl.renderer_name()) else "gl-timer-query"
    assert steps_result.clock == expected
    assert steps_result.device == gl.renderer_name()
    assert all(row.time.clock == expected for row in steps_result.rows)


def _as_cheap(rows):
    """The rows whose frames the run cannot tell from the cheapest row's: p25 at or below its p75."""
    cheapest = min(rows, key=lambda row: row.time.median)
    p75 = float(np.percentile(cheapest.time.samples, 75))
    return [row for row in rows if float(np.percentile(row.time.samples, 25)) <= p75]


def test_recommendation_is_the_cheapest_within_the_budget(steps_result):
    recommended = steps_result.recommended()
    candidates = [row for row in steps_result.rows
                  if not row.is_reference and bench.within(row.errors.as_json(), steps_result.budget)]
    assert recommended in _as_cheap(candidates)
    loose = bench.BenchResult(**{**steps_result.__dict__, "budget": {"color_rmse": 1.0, "hit_miss_share": 1.0}})
    assert loose.recommended() in _as_cheap([row for row in steps_result.rows if not row.is_reference])
    impossible = bench.BenchResult(**{**steps_result.__dict__, "budget": {"color_rmse": -1.0}})
    assert impossible.recommended() is None


def test_noise_does_not_pick_among_settings_the_run_cannot_tell_apart(steps_result):
    """Of settings whose frame times overlap the cheapest one's, the default is recommended, else the
    lowest colour error: a few microseconds of noise do not move the recommendation."""
    def row(steps, samples, rmse, is_default=False):
        found = next(r for r in steps_result.rows if not r.is_reference and r.setting["steps"] == steps)
        timing = bench.Timing(found.time.clock, tuple(samples))
        return dataclasses.replace(found, time=timing, is_default=is_default,
                                   errors=dataclasses.replace(found.errors, color_rmse=rmse))

    def recommended(*rows):
        result = bench.BenchResult(**{**steps_result.__dict__, "budget": {"color_rmse": 0.5}, "rows": rows})
        return result.recommended().label

    faster = row(8, (1.00, 1.01, 1.02, 1.03), 0.03)
    default = row(16, (1.01, 1.02, 1.03, 1.04), 0.02, is_default=True)
    assert recommended(faster, default) == default.label
    slow_default = row(16, (1.20, 1.21, 1.22, 1.23), 0.02, is_default=True)
    assert recommended(faster, slow_default) == faster.label
    sharper = row(64, (1.02, 1.02, 1.03, 1.05), 0.01)
    assert recommended(faster, sharper, slow_default) == sharper.label
    out_of_budget = row(64, (1.02, 1.02, 1.03, 1.05), 0.9)
    assert recommended(faster, out_of_budget, slow_default) == faster.label


def test_pareto_front_is_not_dominated(steps_result):
    front = steps_result.pareto()
    for row in front:
        assert not any(other.time.median < row.time.median and other.errors.color_rmse < row.errors.color_rmse
                       for other in steps_result.rows)


def test_step_factor_below_one_takes_more_iterations(backend):
    settings = bench.grid(backend.default_setting(SPHERE), {"step_factor": (1.0, 0.5)})
    result = bench.run_bench(SPHERE, settings, size=SIZE, frames=1, warmup=0, backend=backend)
    by_factor = {row.setting["step_factor"]: row for row in result.rows if not row.is_reference}
    assert by_factor[0.5].iterations_mean > by_factor[1.0].iterations_mean


def test_sweep_parsing(backend):
    sweep = bench.parse_sweep(["steps=32,64", "step_factor=1,0.5", "epsilon=1e-3"], backend)
    assert sweep == {"steps": (32, 64), "step_factor": (1.0, 0.5), "epsilon": (1e-3,)}
    assert len(bench.grid(backend.default_setting(SPHERE), sweep)) == 4
    for bad in ("steps", "nope=1", "steps=0", "step_factor=3", "shadows=sideways", "steps="):
        with pytest.raises(ValueError):
            bench.parse_sweep([bad], backend)
    assert bench.parse_budget("hit=0.01,rmse=0.02") == {"hit_miss_share": 0.01, "color_rmse": 0.02}
    with pytest.raises(ValueError):
        bench.parse_budget("speed=1")


def test_default_sweep_covers_every_parameter(backend):
    settings = bench.default_sweep(backend, SPHERE)
    assert backend.default_setting(SPHERE) in settings
    for parameter in backend.parameters:
        assert set(parameter.sweep) <= {s[parameter.name] for s in settings}
    assert len(settings) == len(set(settings))


def test_generated_scenes_have_the_asked_number_of_primitives():
    for count in (1, 10, 100):
        tree = analyse(SourceFile(bench.generated_scene(count), "gen.sdf"))
        primitives = [n for n in scene.walk(tree.root) if isinstance(n, scene.ShapeNode) and n.entry.primitive]
        assert len(primitives) == count


def test_cli_json_schema_table_and_plot(tmp_path, capsys):
    path = tmp_path / "scene.sdf"
    path.write_text("union(sphere(0.2), translate(box(0.1), (0.3, 0, 0)))\n")
    out, picture = tmp_path / "bench.json", tmp_path / "plot.png"
    status = cli.main(["bench", str(path), "--size", "40x30", "--frames", "2", "--warmup", "1", "--quiet",
                       "--sweep", "steps=16,64", "--sweep", "shadows=scene,off", "--json", str(out),
                       "--plot", str(picture), "--scene-size", "1,3"])
    assert status == 0
    printed = capsys.readouterr().out
    assert gl.renderer_name() in printed
    assert "recommended within the budget" in printed or "no setting is within the budget" in printed
    document = json.loads(out.read_text())
    assert document["schema"] == bench.SCHEMA
    assert document["device"] == gl.renderer_name()
    assert document["clock"] in ("wall", "gl-timer-query")
    assert document["size"] == [40, 30] and document["frames"] == 2
    assert len(document["rows"]) == 5  # the reference and a 2x2 grid
    for row in document["rows"]:
        assert set(row) >= {"setting", "label", "is_default", "is_reference", "time_ms", "gpu_timer_ms", "wall_ms",
                            "iterations", "capped_share", "hit_share", "error"}
        assert set(row["time_ms"]) == {"clock", "median", "p25", "p75", "min", "max", "frames"}
        assert row["time_ms"]["min"] <= row["time_ms"]["median"] <= row["time_ms"]["max"]
        assert set(row["error"]) == {"hit_miss_share", "depth_mean", "depth_max", "normal_deg_mean", "color_rmse"}
        assert set(row["setting"]) == {p.name for p in bench.default_backend().parameters}
    assert sum(row["is_reference"] for row in document["rows"]) == 1
    assert document["recommended"] in [row["label"] for row in document["rows"]] + [None]
    assert [r["primitives"] for r in document["scene_size"]] == [1, 3]
    assert document["scene_size"][1]["glsl_bytes"] > document["scene_size"][0]["glsl_bytes"]
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_bad_input(tmp_path, capsys):
    path = tmp_path / "bad.sdf"
    path.write_text("sphere(0.2\n")
    out = tmp_path / "bench.json"
    assert cli.main(["bench", str(path), "--size", "8x8", "--quiet", "--json", str(out)]) == 1
    error = capsys.readouterr().err
    assert f"{path}:" in error and "error" in error and "Traceback" not in error
    assert not out.exists()
    good = tmp_path / "good.sdf"
    good.write_text("sphere(0.2)\n")
    assert cli.main(["bench", str(good), "--sweep", "steps=zero", "--quiet"]) == 2
    assert "steps" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:
        cli.main(["bench", str(good), "--size", "big"])
    assert exit_.value.code == 2


def test_accuracy_report_from_real_bench_json(tmp_path):
    """scripts/accuracy_report.py turns bench JSON into the report; a missing GPU run is said, not filled in."""
    from pathlib import Path

    root = Path(__file__).parent.parent
    report = load_script("accuracy_report")
    cpu = tmp_path / "cpu"
    cpu.mkdir()
    case = next(c for c in report.CASES if c.name == "fig6_3_step_factors")
    assert cli.main(["bench", str(root / case.scene), "--size", "32x24", "--frames", "2", "--warmup", "1", "--quiet",
                     "--sweep", "step_factor=auto,1,0.5", "--sweep", "steps=32,128",
                     "--json", str(cpu / f"{case.name}.json")]) == 0
    docs = tmp_path / "docs"
    assert report.main(["report", "--cpu", str(cpu), "--gpu", str(tmp_path / "none"), "--docs", str(docs)]) == 0
    text = (docs / "accuracy.md").read_text()
    run = json.loads((cpu / f"{case.name}.json").read_text())
    assert run["device"] in text
    assert "**GPU**: **figures missing**" in text
    assert "Where the step-factor policies differ" in text
    assert text.count("| steps=32") >= 2  # the table rows of the swept settings
    assert (docs / "accuracy" / f"{case.name}_color_rmse.png").read_bytes()[:4] == b"\x89PNG"


def test_sweep_of_normal_schemes_gives_one_row_each(tmp_path):
    path = tmp_path / "sphere.sdf"
    path.write_text("sphere(0.3)\n")
    out = tmp_path / "bench.json"
    status = cli.main(["bench", str(path), "--size", "40x30", "--frames", "1", "--warmup", "1", "--quiet",
                       "--sweep", "normals=tetrahedron,central,forward", "--json", str(out)])
    assert status == 0
    rows = json.loads(out.read_text())["rows"]
    reference = [row for row in rows if row["is_reference"]]
    swept = [row for row in rows if not row["is_reference"]]
    assert len(reference) == 1 and all(value == 0.0 for value in reference[0]["error"].values())
    assert sorted(row["setting"]["normals"] for row in swept) == ["central", "forward", "tetrahedron"]
    for row in swept:
        assert row["error"]["normal_deg_mean"] < 1.0


def test_normal_error_measures_only_the_normal_scheme(backend):
    # The same march with another scheme: hits and depths equal the reference's, the normals differ
    reference = backend.strict_setting()
    forward = reference.replace(normals="forward")
    result = bench.run_bench(SPHERE, [forward], size=SIZE, frames=1, warmup=0, backend=backend, reference=reference)
    row = next(row for row in result.rows if not row.is_reference)
    assert row.errors.hit_miss_share == 0.0 and row.errors.depth_max == 0.0
    assert 0.0 < row.errors.normal_deg_mean < 1.0
    assert bench.parse_sweep(["normals=forward,central"], backend) == {"normals": ("forward", "central")}
    with pytest.raises(ValueError, match="normals"):
        bench.parse_sweep(["normals=sobel"], backend)
