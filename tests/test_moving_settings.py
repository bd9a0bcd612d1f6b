"""Settings that depend on time: the camera, lights, materials and the look's fog move through iTime."""

from __future__ import annotations

import numpy as np
import pytest

import sdflang
from sdflang import validate
from sdflang.render import render_result

ORBIT = "camera(eye: (2 * sin(time), 1, -2 * cos(time)), target: (0, 0, 0))\n"
SCENE = "union(plane((0, 1, 0), -0.3), translate(box(0.2), (0.3, 0, 0)), sphere(0.15) @ id 1)\n"


def _frame(text: str, time: float) -> np.ndarray:
    return render_result(sdflang.compile(text), size=(64, 48), time=time).astype(int)


def test_a_moving_camera_renders_different_frames_at_time_0_and_1():
    text = ORBIT + SCENE
    result = sdflang.compile(text)
    assert "vec3 ro = vec3(2.0 * sin(" in result.glsl and "The scene is animated through iTime." in result.glsl
    first, second = _frame(text, 0.0), _frame(text, 1.0)
    assert (np.abs(first - second).max(axis=-1) > 10).mean() > 0.03  # the objects moved across the frame
    # At time 0 the moving camera is the fixed camera at its time-0 eye.
    fixed = _frame("camera(eye: (0, 1, -2), target: (0, 0, 0))\n" + SCENE, 0.0)
    assert np.abs(first - fixed).max() <= 2


def _mouse_frame(text: str, time: float, mouse=(0.0, 0.0, 0.0, 0.0)) -> np.ndarray:
    return render_result(sdflang.compile(text), size=(64, 48), time=time, mouse=mouse).astype(int)


def test_an_orbit_camera_that_moves_with_time_turns_with_the_mouse_at_every_time():
    """camera(orbit: mouse) whose eye moves: before any click each frame is the moving camera's frame
    of that time (rendered without orbit); a drag turns it, differently at times 0 and 1."""
    moving = "camera(eye: (2 * sin(time), 1 + 0.5 * sin(time), -2 * cos(time)), target: (0, 0.1 * sin(time), 0)"
    orbit = moving + ", orbit: mouse)\n" + SCENE
    plain = moving + ")\n" + SCENE
    result = sdflang.compile(orbit)
    assert not result.diagnostics and "iMouse" in result.glsl and "iTime" in result.glsl
    if validate.glslang_available():
        validation = validate.validate_result(result)
        assert validation.ok, validation.log
    drag = (16.0, 30.0, 16.0, 30.0)  # a quarter of the width left of the middle, a little above it
    for time in (0.0, 1.0):
        still = _mouse_frame(orbit, time)
        assert np.abs(still - _mouse_frame(plain, time)).max() <= 2, time
        turned = _mouse_frame(orbit, time, drag)
        assert (np.abs(turned - still).max(axis=-1) > 10).mean() > 0.05, time
    first, second = _mouse_frame(orbit, 0.0, drag), _mouse_frame(orbit, 1.0, drag)
    assert (np.abs(first - second).max(axis=-1) > 10).mean() > 0.03


def test_moving_lights_materials_and_fog_change_the_picture_and_pass_glslang():
    text = ("light point(position: (2 * cos(time), 2, -1), color: (1, 0.5 + 0.5 * sin(time), 1), shadow: soft)\n"
            "material 1 = material(color: (0.5 + 0.5 * sin(time), 0.2, 0.2))\n"
            "look(fog: 0.1 + 0.1 * sin(time))\n" + SCENE)
    result = sdflang.compile(text)
    assert not [d for d in result.diagnostics if d.severity == "warning"]
    if validate.glslang_available():
        validation = validate.validate_result(result)
        assert validation.ok, validation.log
    assert (np.abs(_frame(text, 0.0) - _frame(text, 1.5)).max(axis=-1) > 10).mean() > 0.3


@pytest.mark.parametrize("text, message", [
    ("light point(position: (1, 1, -1), intensity: sin(time))",
     "option 'intensity' of point() must be >= 0 at every time; over all time it ranges over [-1, 1]"),
    ("marcher(steps: 100 + 10 * sin(time))",
     "option 'steps' of marcher() must be a constant: this setting cannot depend on time"),
])
def test_what_cannot_move_or_leaves_its_range_over_time_is_an_error(text, message):
    with pytest.raises(sdflang.CompileError) as raised:
        sdflang.compile(text + "\nsphere(0.2)\n")
    assert message in raised.value.diagnostics[0].message


def test_constant_settings_write_no_itime():
    assert "iTime" not in sdflang.compile("camera(eye: (0, 1, -2))\nlight point(position: (1, 1, -1))\n"
                                          "sphere(0.2)").glsl
