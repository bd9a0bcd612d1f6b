"""The warning where the camera's eye is inside the solid (sdflang.camera_warnings)."""

from __future__ import annotations

import numpy as np

import sdflang
from sdflang import render


def _warnings(text: str) -> list:
    return [d for d in sdflang.compile(text).diagnostics if "camera's eye" in d.message]


def test_a_floor_with_the_wrong_sign_holds_the_eye():
    # The classic: plane((0, 1, 0), 0.3) is the solid y <= 0.3, and the default eye is at y = 0.
    text = "union(sphere(0.3), plane((0, 1, 0), 0.3))"
    [found] = _warnings(text)
    assert found.severity == "warning"
    assert found.message.startswith("the default camera's eye (0, 0, -1) is inside the solid (distance -0.3 there)")
    assert found.message.endswith("for a floor under the eye write the offset -0.3")
    assert (found.span.line, found.span.column) == (1, 20)  # at the plane, where the fix is
    assert not _warnings("union(sphere(0.3), plane((0, 1, 0), -0.3))")


def test_the_warning_says_what_the_picture_shows():
    # Every pixel of the wrong-sign scene is background: the same picture as the sky alone.
    size = (48, 27)
    wrong = render.render_frames(sdflang.compile("union(sphere(0.3), plane((0, 1, 0), 0.3))"), size, [0.0])
    sky = render.render_frames(sdflang.compile("translate(sphere(0.1), (0, 100, 0))"), size, [0.0])
    right = render.render_frames(sdflang.compile("union(sphere(0.3), plane((0, 1, 0), -0.3))"), size, [0.0])
    wrong, sky, right = (next(iter(frames)).astype(int) for frames in (wrong, sky, right))
    assert np.array_equal(wrong, sky)
    assert np.abs(right - sky).max() > 50


def test_a_stated_camera_inside_a_part_of_a_union():
    [found] = _warnings("camera(eye: (0.6, 0, 0), target: (0, 0, 0))\nunion(sphere(0.2), translate(box(0.1), (0.6, 0, 0)))")
    assert found.message.startswith("the camera's eye (0.6, 0, 0) is inside the solid (distance -0.1 there)")
    assert "the eye is inside this part" in found.message and "plane" not in found.message
    assert (found.span.line, found.span.column) == (2, 20)


def test_no_warning_where_the_eye_is_outside_or_not_one_point():
    assert not _warnings("sphere(0.3)")
    assert not _warnings("camera(eye: (0, 0, 0), target: (0, 0, 1))\nsubtract(box(1), sphere(0.5))")  # in the hollow: empty
    moving = "camera(eye: (0, 0, 2 * cos(time)), target: (0, 0, -1))\nsphere(0.3)"
    assert not _warnings(moving)
    assert not _warnings("camera(eye: (0, 0, 0), target: (0, 0, 1), orbit: mouse)\nsphere(0.3)")
    assert not _warnings("circle(0.3)")


def test_a_moving_scene_is_judged_at_time_0():
    [found] = _warnings("translate(sphere(0.5), (0, 0, -1 + sin(time)))")
    assert "(distance -0.5 there at time 0)" in found.message
