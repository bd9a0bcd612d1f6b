"""Debug views: the define contract, the heat map in GLSL and numpy, the steps legend."""

import numpy as np
import pytest

from sdflang import gl, views


def test_view_defines_select_each_view():
    for index, name in enumerate(views.VIEWS):
        assert views.view_defines(name) == f"#define SDF_VIEW {index}\n"
    assert views.view_defines("depth", raw=True) == "#define SDF_VIEW 2\n#define SDF_RAW\n"
    with pytest.raises(ValueError):
        views.view_defines("sideways")


def test_heat_map_is_the_same_on_gl_and_in_numpy():
    x = np.linspace(-0.2, 1.2, 57)
    points = np.stack([x, np.zeros_like(x)], axis=1)
    expected = views.heat(x)
    for channel, swizzle in enumerate("rgb"):
        on_gl = gl.evaluate_points(views.heat_glsl(), f"sdfHeat(q.x).{swizzle}", points)
        assert np.max(np.abs(on_gl - expected[:, channel])) < 1e-6
    assert np.allclose(expected[0], views.HEAT_STOPS[0]) and np.allclose(expected[-1], views.HEAT_STOPS[-1])


def test_steps_legend_runs_from_zero_to_the_limit():
    image = np.zeros((30, 200, 4), dtype=np.uint8)
    out = views.add_steps_legend(image, 128)
    assert out.shape[1] == 200 and out.shape[0] > 30 and out.shape[2] == 3
    legend = out[30:].astype(int)
    row = legend[3]  # a row through the colour bar
    bar = [tuple(pixel) for pixel in row if tuple(pixel) != (255, 255, 255) and sum(pixel) > 0]
    low, high = np.array(views.HEAT_STOPS[0]) * 255, np.array(views.HEAT_STOPS[-1]) * 255
    assert np.abs(np.array(bar[0]) - low).max() <= 8
    assert np.abs(np.array(bar[-1]) - high).max() <= 8
