"""`sdflang render`: PNGs of the right size, diagnostics for bad input, output untouched on errors."""

import dataclasses
import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import sdflang
from sdflang import cli, gl
from sdflang.render import InternalCompilerError, default_texture, locate_gl_error, render_result
from sdflang.source import SourceFile

EXAMPLES = Path(__file__).parent.parent / "examples"


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-P", "-m", "sdflang", *args], capture_output=True, text=True, cwd=cwd)


def test_render_writes_a_png_of_the_asked_size(tmp_path):
    out = tmp_path / "card.png"
    done = run("render", str(EXAMPLES / "design_card.sdf"), "-o", str(out), "--size", "96x64")
    assert done.returncode == 0, done.stderr
    with Image.open(out) as image:
        assert image.size == (96, 64)
        pixels = np.asarray(image)
    assert pixels[..., 3].min() == 255 and pixels[32, 48, :3].max() > 0


def test_bad_input_gives_diagnostics_and_leaves_the_output_untouched(tmp_path):
    scene = tmp_path / "bad.sdf"
    scene.write_text("light point(position: (1, 2, 3), shadow: hrad)\nsphere(0.2)\n")
    out = tmp_path / "out.png"
    out.write_bytes(b"keep me")
    done = run("render", str(scene), "-o", str(out))
    assert done.returncode == 1
    assert f"{scene}:1:42: error:" in done.stderr and "did you mean 'hard'?" in done.stderr
    assert "Traceback" not in done.stderr
    assert out.read_bytes() == b"keep me"


def test_bad_size_is_a_usage_error(tmp_path):
    done = run("render", str(EXAMPLES / "design_card.sdf"), "-o", str(tmp_path / "x.png"), "--size", "big")
    assert done.returncode == 2 and "WxH" in done.stderr
    assert not (tmp_path / "x.png").exists()


def test_channel_image_is_used(tmp_path):
    red = tmp_path / "red.png"
    Image.fromarray(np.full((8, 8, 3), (255, 0, 0), dtype=np.uint8)).save(red)
    scene = tmp_path / "wall.sdf"
    scene.write_text("material wall = material(texture: iChannel0, projection: planar)\n"
                     "light directional(direction: (0, 0, -1))\nplane((0, 0, -1)) @ wall\n"
                     "look(style: thesis)\n")  # display values: the texture's red comes out as it went in
    out = tmp_path / "wall.png"
    assert run("render", str(scene), "-o", str(out), "--size", "32x24", "--channel0", str(red)).returncode == 0
    pixels = np.asarray(Image.open(out))
    assert np.all(pixels[..., 0] >= 250) and np.all(pixels[..., 1:3] <= 3)


def test_default_textures_are_deterministic_and_distinct():
    images = [default_texture(c) for c in range(4)]
    assert all(image.shape == (256, 256, 3) and image.dtype == np.uint8 for image in images)
    assert np.array_equal(images[0], default_texture(0))
    assert len({image.tobytes() for image in images}) == 4


def test_gl_errors_map_to_the_statement_and_say_it_is_a_bug():
    text = "material m = material(color: (1, 0, 0))\nlight point(position: (1, 2, -3), shadow: hard)\nsphere(0.2) @ m\n"
    result = sdflang.compile(text, filename="scene.sdf")
    broken_line = next(i for i, line in enumerate(result.glsl.splitlines()) if "shadowHard(origin" in line)
    lines = result.glsl.splitlines()
    lines[broken_line] = lines[broken_line].replace("shadowHard(", "shadowHard(undeclared, ")
    broken = dataclasses.replace(result, glsl="\n".join(lines) + "\n")
    with pytest.raises(InternalCompilerError) as caught:
        render_result(broken, size=(16, 16))
    diagnostic = caught.value.diagnostics[0]
    assert diagnostic.span.line == 2  # the light statement that asked for the shadow
    assert "this is a bug in sdflang" in diagnostic.message
    assert "internal compiler error" in diagnostic.message


def test_the_cli_says_a_rejected_shader_at_the_scene_line_and_exits_3(capsys):
    """``render`` and ``render --duration`` share one handler of the driver's failures."""
    text = "material m = material(color: (1, 0, 0))\nlight point(position: (1, 2, -3), shadow: hard)\nsphere(0.2) @ m\n"
    result = sdflang.compile(text, filename="scene.sdf")
    broken = dataclasses.replace(result, glsl=result.glsl.replace("shadowHard(origin", "shadowHard(undeclared, origin"))
    assert broken.glsl != result.glsl
    with pytest.raises(cli._Reported) as reported:
        with cli._driver_failures(SourceFile(text, "scene.sdf")):
            render_result(broken, size=(16, 16))
    assert reported.value.status == 3
    err = capsys.readouterr().err
    assert "scene.sdf:2:" in err and "light point(position" in err and "bug in sdflang" in err


def test_every_template_line_maps_to_a_statement():
    text = ("material a = material(color: (1, 0, 0), specular: 1, texture: iChannel1, projection: triplanar)\n"
            "material b = material(color: (0, 0, 1))\n"
            "light point(position: (1, 2, -3), shadow: soft)\nlight directional(direction: (0, 1, 0), shadow: hard)\n"
            "camera(eye: (1, 1, -2), orbit: mouse)\nmarcher(steps: 90)\n"
            "union(sphere(0.2) @ a, box(0.1) @ b)\n")
    result = sdflang.compile(text)
    lines = result.glsl.splitlines()
    code = [n for n, line in enumerate(lines, start=1) if line.strip() and not line.lstrip().startswith("//")]
    unmapped = [lines[n - 1] for n in code if result.source_map.locate(n) is None]
    assert unmapped == []
    light_line = next(n for n, line in enumerate(lines, start=1) if "shadowSoft(origin" in line)
    assert result.source_map.locate(light_line).line == 3
    march_line = next(n for n, line in enumerate(lines, start=1) if "float march(" in line)
    assert result.source_map.locate(march_line).line == 6
    mouse_line = next(n for n, line in enumerate(lines, start=1) if "iMouse" in line and "drag" in line)
    assert result.source_map.locate(mouse_line).line == 5


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.sdf")), ids=lambda p: p.name)
def test_every_example_renders(path):
    pixels = render_result(sdflang.compile(path.read_text(), filename=path.name), size=(48, 32), time=0.5)
    assert pixels.shape == (32, 48, 4) and pixels[..., 3].min() == 255
    assert pixels[..., :3].max() > 0


def test_readme_rendering_section_shows_the_example_and_its_picture():
    root = Path(__file__).parent.parent
    readme = (root / "README.md").read_text()
    section = readme[readme.index("## Rendering"):]
    scene = (EXAMPLES / "soft_shadows.sdf").read_text()
    assert "```\n" + scene + "```" in section
    assert "docs/images/soft_shadows.png" in section
    with Image.open(root / "docs" / "images" / "soft_shadows.png") as image:
        shown = np.asarray(image.convert("RGBA")).astype(int)
    drawn = render_result(sdflang.compile(scene, filename="examples/soft_shadows.sdf"), size=(320, 180)).astype(int)
    assert shown.shape == drawn.shape
    assert np.mean(np.abs(shown - drawn)) < 1.0  # the picture is this scene's render (GPU rounding aside)


def test_png_is_readable_by_others(tmp_path):
    import os
    import stat

    out = tmp_path / "x.png"
    assert run("render", str(EXAMPLES / "design_card.sdf"), "-o", str(out), "--size", "16x16").returncode == 0
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask


def test_readme_synopsis_of_render_names_every_option():
    """The README's `sdflang render` synopsis lists each of the command's options (--channelN for the four)."""
    from sdflang.cli import _build_parser

    readme = (EXAMPLES.parent / "README.md").read_text(encoding="utf-8")
    block = readme[readme.index("## Command line"):]
    lines = block[:block.index("\n\n", block.index("sdflang render"))].splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().startswith("sdflang render"))
    synopsis = lines[start]
    for line in lines[start + 1:]:
        if line.strip().startswith("sdflang "):
            break
        synopsis += line
    render = _build_parser()._subparsers._group_actions[0].choices["render"]
    words = set(synopsis.replace("[", " ").replace("]", " ").split())
    missing = []
    for action in render._actions:
        names = {"--channelN" if name.startswith("--channel") else name for name in action.option_strings}
        if names and "--help" not in names and not names & words:
            missing.append(sorted(names))
    assert missing == []


@pytest.mark.parametrize("output, says", [
    ("shot.jpg", "-o shot.jpg: render writes one frame as a PNG image; name it .png"),
    ("anim.gif", "-o anim.gif is an animation's name: add --duration S"),
    ("clip.mp4", "-o clip.mp4 is an animation's name: add --duration S"),
    ("frames/%04d.png", "-o frames/%04d.png is an animation's name: add --duration S"),
])
def test_a_frame_named_as_another_kind_of_file_is_bad_usage(tmp_path, output, says):
    # It was written as a PNG under the name it was given (a .gif holding a PNG, a file named %04d.png).
    (tmp_path / "frames").mkdir()
    done = run("render", str(EXAMPLES / "design_card.sdf"), "-o", output, "--size", "8x8", cwd=tmp_path)
    assert done.returncode == 2 and f"sdflang: error: {says}" in done.stderr
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["frames"]
    raw = run("render", str(EXAMPLES / "design_card.sdf"), "--raw", "values.png", "--size", "8x8", cwd=tmp_path)
    assert raw.returncode == 2 and "--raw values.png: the raw values are written as a NumPy array" in raw.stderr
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["frames"]


def test_dash_writes_the_frame_or_its_values_to_standard_output(tmp_path):
    # '-o -' wrote a file named '-' in the working folder.
    scene = str(EXAMPLES / "design_card.sdf")
    png = subprocess.run([sys.executable, "-P", "-m", "sdflang", "render", scene, "-o", "-", "--size", "12x8"],
                         capture_output=True, cwd=tmp_path)
    assert png.returncode == 0, png.stderr
    assert png.stdout[:8] == b"\x89PNG\r\n\x1a\n"
    raw = subprocess.run([sys.executable, "-P", "-m", "sdflang", "render", scene, "--raw", "-", "--size", "12x8"],
                         capture_output=True, cwd=tmp_path)
    assert raw.returncode == 0, raw.stderr
    assert np.load(io.BytesIO(raw.stdout)).shape == (8, 12, 4)
    both = run("render", scene, "-o", "-", "--raw", "-", cwd=tmp_path)
    assert both.returncode == 2 and "would both write to standard output" in both.stderr
    assert list(tmp_path.iterdir()) == []
