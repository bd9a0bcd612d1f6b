"""scripts/analysis_buys.py's shadow counts of the twisted cube, hard and soft, on real GL (llvmpipe
here), and their tables in docs/accuracy.md's "What the analysis buys"."""

import json
from pathlib import Path

import numpy as np
import pytest

import sdflang
from sdflang import gl

from project_scripts import load_script

ROOT = Path(__file__).resolve().parent.parent
SIZE = (64, 36)


@pytest.fixture(scope="module")
def buys():
    return load_script("analysis_buys")


@pytest.mark.parametrize("shadow, march", [("hard", "shadowHard("), ("soft", "shadowSoft(")])
def test_each_light_casts_the_shadows_counted(buys, shadow, march):
    """The scenes counted for SHADOW light the twisted cube with that kind of shadow, every light."""
    lights = [buys._directional(e, shadow) for e in buys.SHADOW_ELEVATIONS] + [buys._point(shadow)]
    for light in lights:
        glsl = sdflang.compile(light + buys.TWIST_OVER_FLOOR, target="shadertoy").glsl
        assert march in glsl and ("shadowSoft(" in glsl) == (shadow == "soft")


def _colour(text: str) -> np.ndarray:
    return gl.render_shadertoy(sdflang.compile(text, target="shadertoy").glsl, SIZE, gl.ShadertoyInputs(),
                               float_output=True)[..., :3]


@pytest.mark.parametrize("shadow", ["hard", "soft"])
def test_shading_evaluations_count_the_shadow_marches_only(buys, shadow):
    """The counter across shade(): zero where the light casts no shadow and on misses; with shadows,
    whole evaluations, and at least one on every pixel the shadow darkens (read from the colours of
    the same scene with and without the shadow: a ray is blocked or dimmed only by what it evaluated)."""
    light = buys._directional(30, shadow)
    unshadowed = light.replace(f"shadow: {shadow}", "shadow: none") + buys.TWIST_OVER_FLOOR
    none = buys.shading_evaluations(unshadowed, SIZE)
    counted = buys.shading_evaluations(light + buys.TWIST_OVER_FLOOR, SIZE)
    hits = counted[..., 1] > 0.5
    assert np.array_equal(hits, none[..., 1] > 0.5) and 0.3 < hits.mean() < 0.8
    assert not none[..., 0].any()
    assert not counted[..., 0][~hits].any()
    assert np.array_equal(counted[..., 0], np.round(counted[..., 0]))
    darkened = (_colour(unshadowed) - _colour(light + buys.TWIST_OVER_FLOOR)).max(axis=-1) > 1e-3
    assert darkened.sum() > 20 and (counted[..., 0][darkened] >= 1).all()


def test_the_soft_shadows_cost_more_than_the_hard_ones(buys):
    """Soft shadows march wherever the ray meets the grown bounds and read the bound in every direction:
    more evaluations than the hard shadows' for every light, and the shares of hits are the same."""
    hard, soft = buys.twist_shadows(size=SIZE), buys.twist_shadows(size=SIZE, shadow="soft")
    assert hard.keys() == soft.keys() and len(hard) == len(buys.SHADOW_ELEVATIONS) + 1
    for light in hard:
        assert hard[light]["hit_share"] == soft[light]["hit_share"]
        assert soft[light]["shadow_evaluations_per_pixel"] > hard[light]["shadow_evaluations_per_pixel"] > 0


@pytest.mark.parametrize("shadow", ["hard", "soft"])
def test_another_copys_counts_come_from_that_copy(buys, shadow, tmp_path):
    """The 'before' column's subprocess (--shadows-before, --soft-shadows-before): run on this very tree
    it gives this tree's counts exactly."""
    here = buys.twist_shadows(shadow=shadow)
    assert buys._shadows_of_copy(str(ROOT), shadow, str(tmp_path / "out.json")) == json.loads(json.dumps(here))
    assert list(tmp_path.iterdir()) == []  # its temporary file is gone


def test_the_report_has_a_table_for_each_kind_of_shadow(tmp_path):
    """docs/accuracy.md's shadow tables from the measured analysis_buys.json: one for hard and one for soft
    shadows, each with its 'before' column, now and step factor 1, the JSON's figures by light."""
    measured = json.loads((ROOT / "docs/accuracy/cpu/analysis_buys.json").read_text())
    cpu = tmp_path / "cpu"
    cpu.mkdir()
    (cpu / "analysis_buys.json").write_text(json.dumps(measured))
    docs = tmp_path / "docs"
    assert load_script("accuracy_report").main(["report", "--cpu", str(cpu), "--gpu", str(tmp_path / "none"),
                                                "--docs", str(docs)]) == 0
    section = (docs / "accuracy.md").read_text().split("## What the analysis buys")[1].split("\n## ")[0]
    for key, opening in (("twist_shadows", "lit by one light that casts hard shadows"),
                         ("twist_soft_shadows", "lights casting soft shadows")):
        shadows = measured[key]
        table = section.split(opening)[1].split("\n\n")[1].splitlines()
        assert table[0] == f"| light | before ({shadows['before']['code']}) | now | step factor 1 (unsafe) |"
        rows = table[2:]
        assert [row.split(" | ")[0] for row in rows] == [f"| {light}" for light in shadows["default"]]
        for row, light in zip(rows, shadows["default"]):
            cells = [f"{shadows[column][light]['shadow_evaluations_per_pixel']:.2f}"
                     for column in ("before", "default", "step_factor: 1")]
            assert row == f"| {light} | " + " | ".join(cells) + " |"
