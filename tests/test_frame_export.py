"""render --duration S --fps F: animations as GIF, MP4 and numbered PNGs, through the command line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageSequence

MOVING = "camera(eye: (2 * sin(time), 1, -2 * cos(time)), target: (0, 0, 0))\nunion(plane((0, 1, 0), -0.3), box(0.2))\n"


def run(*args, stdin=None, prelude: str = ""):
    code = prelude + "import sys; from sdflang.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-P", "-c", code, *args], capture_output=True, text=True, input=stdin)


@pytest.fixture
def scene(tmp_path) -> Path:
    path = tmp_path / "orbit.sdf"
    path.write_text(MOVING)
    return path


def test_a_two_second_gif_at_10_fps_has_20_frames_that_move(scene, tmp_path):
    out = tmp_path / "orbit.gif"
    done = run("render", str(scene), "--duration", "2", "--fps", "10", "--size", "48x32", "-o", str(out))
    assert done.returncode == 0, done.stderr
    with Image.open(out) as gif:
        frames = [np.asarray(frame.convert("RGB")).astype(int) for frame in ImageSequence.Iterator(gif)]
        assert gif.info["duration"] == 100 and gif.info.get("loop") == 0
    assert len(frames) == 20 and frames[0].shape == (32, 48, 3)
    assert np.abs(frames[0] - frames[10]).max() > 40


def test_numbered_pngs_are_the_single_frames_at_their_times(scene, tmp_path):
    folder = tmp_path / "frames"
    folder.mkdir()
    done = run("render", str(scene), "--duration", "0.5", "--fps", "4", "--time", "1", "--size", "32x24",
               "-o", str(folder / "%04d.png"), "--quiet")
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in folder.iterdir()) == ["0000.png", "0001.png"]
    single = tmp_path / "single.png"
    assert run("render", str(scene), "--time", "1.25", "--size", "32x24", "-o", str(single)).returncode == 0
    assert np.array_equal(np.asarray(Image.open(folder / "0001.png")), np.asarray(Image.open(single)))


def test_mp4_through_imageio_ffmpeg(scene, tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "orbit.mp4"
    done = run("render", str(scene), "--duration", "1", "--fps", "8", "--size", "49x31", "-o", str(out), "--quiet")
    assert done.returncode == 0, done.stderr
    data = out.read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 1000
    # An odd side is padded, quietly: imageio-ffmpeg warned that it resized the frames (it did
    # not) and ffmpeg that of two -vf options it used only the last.
    assert done.stderr == ""


def test_a_missing_mp4_encoder_is_reported_before_rendering(scene, tmp_path):
    """imageio-ffmpeg made unimportable: exit 2 at once, naming the package, nothing written."""
    out = tmp_path / "orbit.mp4"
    done = run("render", str(scene), "--duration", "600", "--fps", "60", "-o", str(out),
               prelude="import sys; sys.modules['imageio_ffmpeg'] = None; ")
    assert done.returncode == 2
    assert "imageio-ffmpeg" in done.stderr and "frames" not in done.stderr  # no progress bar: nothing rendered
    assert not out.exists()


@pytest.mark.parametrize("arguments, message", [
    (["--duration", "2", "-o", "out.avi"], "an animation is written as out.gif, out.mp4 or frames/%04d.png"),
    (["--duration", "0", "-o", "out.gif"], "--duration must be a positive number of seconds"),
    (["--duration", "1", "--fps", "-3", "-o", "out.gif"], "--fps must be a positive number"),
    (["--duration", "0.01", "--fps", "10", "-o", "out.gif"], "less than one frame"),
    (["--duration", "1", "--raw", "x.npy", "-o", "out.gif"], "--raw writes one frame's values"),
    (["--duration", "1"], "render --duration needs -o"),
    (["--duration", "1", "-o", "frames/%04d.jpg"], "written as PNG files"),
])
def test_bad_animation_requests_are_bad_usage(scene, tmp_path, arguments, message):
    done = run("render", str(scene), *arguments)
    assert done.returncode == 2 and message in done.stderr, done.stderr


def test_a_scene_with_errors_exits_1_and_writes_no_animation(tmp_path):
    bad = tmp_path / "bad.sdf"
    bad.write_text("sphre(0.2)\n")
    out = tmp_path / "out.gif"
    done = run("render", str(bad), "--duration", "1", "--fps", "2", "-o", str(out))
    assert done.returncode == 1 and "bad.sdf:1:1: error" in done.stderr
    assert not out.exists()
