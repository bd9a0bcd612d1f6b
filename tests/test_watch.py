"""``sdflang watch``: the server, the file watching and the page, in real headless Chromium.

The page runs in Chromium's WebGL2 (SwiftShader) and is read through the DevTools protocol
(sdflang/watch/browser.py): what version it draws, the overlay's text, a digest of its
pixels, how many programs it compiled. Edits are made as editors make them: a new file
renamed over the old one, or the old one moved away first.
"""

from __future__ import annotations

import http.client
import json
import os
import socket
import subprocess
import sys
import time

import pytest

pytest.importorskip("watchfiles", reason="sdflang watch needs watchfiles (a dependency: pip install . brings it)")

from sdflang import library, webgl  # noqa: E402
from sdflang.watch import Watch  # noqa: E402
from sdflang.watch.browser import Page  # noqa: E402

needs_chromium = pytest.mark.skipif(webgl.chromium_path() is None,
                                    reason="chromium is not installed (Debian package chromium; .ci/run installs it)")

SCENE = """// A lit ball on a floor.
camera(eye: (0, 0.3, -1.2), target: (0, 0, 0))
union(sphere(0.2) @ id 1, plane((0, 1, 0), -0.25))
"""
MOVED = SCENE.replace("sphere(0.2)", "translate(sphere(0.2), (0.25, 0, 0))")
BROKEN = MOVED.replace("union(translate(sphere", "union(translate(spere")
WITH_PARAM = """param radius = 0.2 in [0.05, 0.35]
camera(eye: (0, 0.3, -1.2), target: (0, 0, 0))
union(sphere(radius) @ id 1, plane((0, 1, 0), -0.25))
look(style: thesis)
"""  # the thesis's black background: a larger ball lights more of the picture
SETTLE_S = 0.6  # longer than a batch of changes can take (QUIET_MS), to see that no other build follows


def save_by_rename(path, text: str) -> None:
    """A save as most editors make it: a new file, renamed over the old one."""
    temporary = f"{path}.tmp-save"
    with open(temporary, "w", encoding="utf-8") as handle:
        handle.write(text)
    os.replace(temporary, path)


def save_with_backup(path, text: str) -> None:
    """A save as Vim makes it by default: the old file moved to a backup, the new one written."""
    os.replace(path, f"{path}~")
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(text)


def started(tmp_path, text: str) -> Watch:
    path = tmp_path / "scene.sdf"
    path.write_text(text)
    return Watch(str(path))


def drawn(page: Page, version: int) -> dict:
    """The page's picture once it has drawn ``version`` (paused, so that frames are alike)."""
    page.wait_for(f"sdfWatch.drawn[{version}] !== undefined")
    return page.evaluate("sdfWatch.sample()")


def request(watch: Watch, path: str, host: str | None = None, method: str = "GET", body: bytes | None = None):
    address, port = watch.server.server_address[:2]
    connection = http.client.HTTPConnection(address, port, timeout=30)
    headers = {"Host": f"{address}:{port}" if host is None else host}
    if body is not None:
        headers["Content-Type"] = "application/json"
    connection.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
    for name, value in headers.items():
        if value:
            connection.putheader(name, value)
    if body is not None:
        connection.putheader("Content-Length", str(len(body)))
    connection.endheaders(body)
    response = connection.getresponse()
    data = response.read()
    connection.close()
    return response.status, data


@needs_chromium
def test_page_draws_edits_errors_and_fixes(tmp_path):
    with started(tmp_path, SCENE) as watch, Page(watch.url) as page:
        path = watch.state.path
        first = drawn(page, 1)
        assert first["lit"] > 0.2, f"a black frame: {first}"
        page.evaluate("document.getElementById('pause').click()")

        # An edit: a new version, a new picture, exactly one build for the write-and-rename save.
        still = page.evaluate("sdfWatch.sample()")
        save_by_rename(path, MOVED)
        moved = drawn(page, 2)
        assert moved["digest"] != still["digest"] and moved["lit"] > 0.2
        time.sleep(SETTLE_S)
        assert watch.state.builds == 2
        assert page.evaluate("sdfWatch.overlay") == ""

        # A broken edit: the overlay at the right line, the last good picture still drawn.
        save_with_backup(path, BROKEN)
        page.wait_for("sdfWatch.latest === 3")
        overlay = page.evaluate("sdfWatch.overlay")
        line = BROKEN.splitlines()[2]
        column = line.index("spere") + 1
        assert overlay.startswith(f"{path}:3:{column}: error: unknown function 'spere'; did you mean 'sphere'?\n"), overlay
        assert f"\n    {line}\n" in overlay and "\n    " + " " * (column - 1) + "^~~~~" in overlay
        assert not page.evaluate("document.getElementById('overlay').hidden")
        time.sleep(SETTLE_S)
        assert watch.state.builds == 3, "a save with a backup must be one build"
        kept = page.evaluate("sdfWatch.sample()")
        assert kept["version"] == 2 and kept["digest"] == page.evaluate("sdfWatch.sample()")["digest"]
        assert kept["lit"] > 0.2

        # Fixing it clears the overlay and draws the fixed scene.
        save_by_rename(path, SCENE)
        fixed = drawn(page, 4)
        assert page.evaluate("sdfWatch.overlay") == ""
        assert page.evaluate("document.getElementById('overlay').hidden")
        assert fixed["digest"] != kept["digest"]


@needs_chromium
def test_a_slider_changes_the_picture_without_a_compile(tmp_path):
    with started(tmp_path, WITH_PARAM) as watch, Page(watch.url) as page:
        drawn(page, 1)
        page.evaluate("document.getElementById('pause').click()")
        slider = "document.querySelector('input[data-param=radius]')"
        assert page.evaluate(f"[{slider}.min, {slider}.max, {slider}.value]") == ["0.05", "0.35", "0.2"]
        before = page.evaluate("sdfWatch.sample()")
        compiles = page.evaluate("sdfWatch.compiles")
        page.evaluate(f"{slider}.value = 0.33; {slider}.dispatchEvent(new Event('input')); 0")
        page.wait_for(f"sdfWatch.sample().digest !== {before['digest']}")
        after = page.evaluate("sdfWatch.sample()")
        assert after["lit"] > before["lit"], "a larger ball covers more of the dark background"
        assert page.evaluate("sdfWatch.compiles") == compiles
        assert watch.state.builds == 1
        # A rebuild keeps the slider where it was.
        save_by_rename(watch.state.path, WITH_PARAM.replace("-0.25", "-0.3"))
        drawn(page, 2)
        assert page.evaluate(f"{slider}.value") == "0.33"


@needs_chromium
def test_a_still_picture_is_drawn_again_only_on_a_change(tmp_path):
    """A scene that does not read the time is not redrawn while nothing changes (the CPU
    renderer is left free for the next save); one that moves with time is redrawn."""
    with started(tmp_path, SCENE) as watch, Page(watch.url) as page:
        drawn(page, 1)
        assert page.evaluate("sdfWatch.moving") is False
        page.wait_for("sdfWatch.dirty === false")
        frames = page.evaluate("sdfWatch.frame")
        time.sleep(SETTLE_S)
        assert page.evaluate("sdfWatch.frame") == frames
        page.evaluate("document.getElementById('scale').value = '0.5'; "
                      "document.getElementById('scale').dispatchEvent(new Event('change')); 0")
        page.wait_for(f"sdfWatch.frame > {frames}")
        save_by_rename(watch.state.path, SCENE.replace("sphere(0.2)", "translate(sphere(0.2), (0.1 * sin(time), 0, 0))"))
        drawn(page, 2)
        assert page.evaluate("sdfWatch.moving") is True
        frames = page.evaluate("sdfWatch.frame")
        page.wait_for(f"sdfWatch.frame > {frames + 2}")


@needs_chromium
def test_the_view_menu_recompiles_in_the_browser_only(tmp_path):
    with started(tmp_path, SCENE) as watch, Page(watch.url) as page:
        color = drawn(page, 1)
        page.evaluate("document.getElementById('pause').click()")
        menu = "document.getElementById('view-menu')"
        assert page.evaluate(f"Array.from({menu}.options).map(o => o.value)") == list(library.VIEWS)
        page.evaluate(f"{menu}.value = 'normal'; {menu}.dispatchEvent(new Event('change')); 0")
        page.wait_for("sdfWatch.compiles === 2")
        normal = page.evaluate("sdfWatch.sample()")
        assert normal["digest"] != color["digest"] and normal["lit"] > 0.2
        assert watch.state.builds == 1


IMPORTING = """import "parts.sdf" as parts
camera(eye: (0, 0.3, -1.2), target: (0, 0, 0))
union(parts.ball() @ id 1, plane((0, 1, 0), -0.25))
"""
PARTS = """// a library of one part
def ball(r = 0.2) = sphere(r)
"""
PARTS_MOVED = PARTS.replace("sphere(r)", "translate(sphere(r), (0.25, 0, 0))")
PARTS_BROKEN = PARTS_MOVED.replace("translate(sphere(r)", "translate(spere(r)")


@needs_chromium
def test_an_imported_file_is_watched_too(tmp_path):
    """Saving the file a scene imports rebuilds it: a new version and picture; an error in the
    imported file is shown at its FILE:LINE:COL while the last good picture stays; fixing it clears it."""
    parts = tmp_path / "parts.sdf"
    parts.write_text(PARTS)
    with started(tmp_path, IMPORTING) as watch, Page(watch.url) as page:
        assert watch.state.build.ok and os.path.realpath(parts) in watch.state.watched_files()
        first = drawn(page, 1)
        assert first["lit"] > 0.2, f"a black frame: {first}"
        page.evaluate("document.getElementById('pause').click()")
        still = page.evaluate("sdfWatch.sample()")

        save_by_rename(parts, PARTS_MOVED)
        moved = drawn(page, 2)
        assert moved["digest"] != still["digest"] and moved["lit"] > 0.2
        time.sleep(SETTLE_S)
        assert watch.state.builds == 2, "a write-and-rename save of an imported file must be one build"

        save_with_backup(parts, PARTS_BROKEN)
        page.wait_for("sdfWatch.latest === 3")
        overlay = page.evaluate("sdfWatch.overlay")
        line = PARTS_BROKEN.splitlines()[1]
        column = line.index("spere") + 1
        assert overlay.startswith(f"{parts}:2:{column}: error: unknown function 'spere'"), overlay
        assert f"\n    {line}\n" in overlay
        time.sleep(SETTLE_S)
        assert watch.state.builds == 3
        kept = page.evaluate("sdfWatch.sample()")
        assert kept["version"] == 2 and kept["digest"] == moved["digest"]

        save_by_rename(parts, PARTS)
        fixed = drawn(page, 4)
        assert page.evaluate("sdfWatch.overlay") == ""
        assert fixed["digest"] != kept["digest"]


def test_the_watched_files_follow_the_imports(tmp_path):
    """An import added (of a file in another folder) is watched from the build that reads it;
    one removed is not watched any more: its saves build nothing."""
    shared = tmp_path / "shared"
    shared.mkdir()
    parts = shared / "parts.sdf"
    parts.write_text(PARTS)
    with started(tmp_path, SCENE) as watch:
        path = watch.state.path
        assert watch.state.watched_files() == {os.path.realpath(path)}
        save_by_rename(path, IMPORTING.replace('"parts.sdf"', '"shared/parts.sdf"'))
        _wait_builds(watch, 2)
        assert watch.state.build.ok and os.path.realpath(parts) in watch.state.watched_files()
        imported = watch.state.build.glsl
        time.sleep(SETTLE_S)
        save_by_rename(parts, PARTS_MOVED)
        _wait_builds(watch, 3)
        assert watch.state.build.ok and watch.state.build.glsl != imported
        save_by_rename(path, SCENE)
        _wait_builds(watch, 4)
        assert watch.state.watched_files() == {os.path.realpath(path)}
        time.sleep(SETTLE_S)
        save_by_rename(parts, PARTS)
        time.sleep(SETTLE_S + 0.5)
        assert watch.state.builds == 4, "a file no longer imported must not be watched"


def test_an_imported_file_that_does_not_exist_yet_is_watched_for(tmp_path):
    with started(tmp_path, IMPORTING) as watch:
        parts = tmp_path / "parts.sdf"
        assert not watch.state.build.ok and "cannot import \"parts.sdf\"" in watch.state.build.formatted()[0]
        assert os.path.realpath(parts) in watch.state.watched_files()
        save_by_rename(parts, PARTS)
        _wait_builds(watch, 2)
        assert watch.state.build.ok


def test_scene_json_is_the_build_with_check_json_diagnostics(tmp_path):
    with started(tmp_path, BROKEN) as watch:
        status, data = request(watch, "/scene.json")
        document = json.loads(data)
        assert status == 200
        assert {"version": 1, "ok": False, "glsl": None}.items() <= document.items()
        expected = library.check_file(watch.state.path).to_json()["diagnostics"]
        assert document["diagnostics"] == expected
        save_by_rename(watch.state.path, WITH_PARAM)
        deadline = time.monotonic() + 30
        while watch.state.builds < 2 and time.monotonic() < deadline:
            time.sleep(0.02)
        document = json.loads(request(watch, "/scene.json")[1])
        assert document["version"] == 2 and document["ok"] and document["diagnostics"] == []
        assert "uniform float sdfParam0;" in document["glsl"]
        assert document["params"][0]["name"] == "radius" and document["params"][0]["uniform"] == "sdfParam0"


def test_events_push_each_build(tmp_path):
    with started(tmp_path, SCENE) as watch:
        address, port = watch.server.server_address[:2]
        stream = socket.create_connection((address, port), timeout=30)
        stream.sendall(f"GET /events HTTP/1.1\r\nHost: {address}:{port}\r\n\r\n".encode())
        reader = stream.makefile("rb")

        def next_event() -> dict:
            data = None
            for raw in reader:
                line = raw.decode().rstrip("\r\n")
                if line.startswith("data: "):
                    data = json.loads(line[len("data: "):])
                elif line == "" and data is not None:
                    return data
            raise AssertionError("the stream ended")

        assert reader.readline().startswith(b"HTTP/1.1 200")
        assert next_event()["version"] == 1
        save_by_rename(watch.state.path, BROKEN)
        second = next_event()
        assert second["version"] == 2 and not second["ok"] and second["last_good"]["version"] == 1
        stream.close()


@needs_chromium
def test_a_browser_compile_error_is_shown_at_the_sdf_line(tmp_path):
    """A real Chromium log of a shader that fails at a scene line, mapped back by /glsl-error."""
    with started(tmp_path, SCENE) as watch:
        build = watch.state.build
        lines = build.glsl.splitlines()
        number = next(i for i, text in enumerate(lines, start=1) if "sdSphere(p" in text)  # the scene's line
        lines[number - 1] = lines[number - 1].replace("sdSphere(", "sdSphereMissing(")
        with pytest.raises(webgl.WebGLError) as failure:
            webgl.render_webgl("\n".join(lines) + "\n", size=(8, 8))
        body = json.dumps({"version": 1, "log": failure.value.log, "view": "color"}).encode()
        status, data = request(watch, "/glsl-error", method="POST", body=body)
        assert status == 200
        formatted = json.loads(data)["formatted"]
        span = build.source_map.locate(number)
        assert formatted and formatted[0].startswith(f"{watch.state.path}:{span.line}:{span.column}: error: "
                                                     "internal compiler error"), formatted
        assert "sdSphereMissing" in formatted[0]
        assert request(watch, "/glsl-error", method="POST", body=b"{}")[0] == 400
        assert request(watch, "/glsl-error", method="POST",
                       body=json.dumps({"version": 9, "log": "x"}).encode())[0] == 409


@pytest.mark.parametrize("path", [
    "/etc/passwd", "/assets/../server.py", "/assets/..%2fserver.py", "/assets/%2e%2e/__init__.py",
    "/assets/", "/assets/missing.js", "/../../../etc/passwd", "//etc/passwd", "/assets//etc/passwd",
    "/scene.sdf", "/channels/4.png", "/channels/../server.py", "/index.html/..",
])
def test_the_server_answers_nothing_outside_its_assets(tmp_path, path):
    with started(tmp_path, SCENE) as watch:
        status, data = request(watch, path)
        assert status == 404, (path, data[:100])


def test_the_server_serves_its_assets_and_refuses_other_hosts(tmp_path):
    with started(tmp_path, SCENE) as watch:
        for path, kind in (("/", b"<!doctype html>"), ("/assets/watch.js", b"\"use strict\""),
                           ("/assets/watch.css", b"#view"), ("/channels/0.png", b"\x89PNG")):
            status, data = request(watch, path)
            assert status == 200 and kind in data[:400], path
        port = watch.server.server_address[1]
        assert request(watch, "/", host=f"localhost:{port}")[0] == 200
        for host in ("evil.example", f"evil.example:{port}", f"127.0.0.1:{port + 1}", ""):
            assert request(watch, "/scene.json", host=host)[0] == 403, host


def _other_address() -> str | None:
    """An address of this machine that is not loopback, if it has one."""
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        probe.connect(("192.0.2.1", 9))  # no packet is sent: this only picks the outgoing interface
        address = probe.getsockname()[0]
    except OSError:
        return None
    finally:
        probe.close()
    return None if address.startswith("127.") or address == "0.0.0.0" else address


def test_the_server_binds_only_where_told(tmp_path):
    with started(tmp_path, SCENE) as watch:
        host, port = watch.server.server_address[:2]
        assert host == "127.0.0.1"
        other = _other_address()
        if other is not None:
            with pytest.raises(OSError):
                socket.create_connection((other, port), timeout=5).close()


def _watch_command(*args: str, cwd) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "sdflang", "watch", *args], cwd=cwd, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def test_the_command_line(tmp_path):
    missing = subprocess.run([sys.executable, "-m", "sdflang", "watch", "missing.sdf", "--no-open"], cwd=tmp_path,
                             capture_output=True, text=True, timeout=60)
    assert missing.returncode == 2 and "cannot read missing.sdf" in missing.stderr
    bad_port = subprocess.run([sys.executable, "-m", "sdflang", "watch", "s.sdf", "--port", "70000"], cwd=tmp_path,
                              capture_output=True, text=True, timeout=60)
    assert bad_port.returncode == 2 and "a port is a number from 0 to 65535" in bad_port.stderr
    (tmp_path / "scene.sdf").write_text(SCENE)
    for host, warned in (("127.0.0.1", False), ("0.0.0.0", True)):
        process = _watch_command("scene.sdf", "--port", "0", "--host", host, "--no-open", cwd=tmp_path)
        try:
            serving = process.stdout.readline()
            assert serving.startswith(f"sdflang watch: serving scene.sdf at http://{host}:"), serving
            assert process.stdout.readline().startswith("sdflang watch: build 1: ok")
        finally:
            process.terminate()
            _, errors = process.communicate(timeout=30)
        assert ("is not a loopback address" in errors) == warned, errors


def _wait_builds(watch: Watch, count: int, timeout_s: float = 30.0) -> None:
    deadline = time.monotonic() + timeout_s
    while watch.state.builds < count:
        assert time.monotonic() < deadline, f"{watch.state.builds} builds, not {count}"
        time.sleep(0.02)


def test_a_save_split_over_two_batches_is_one_build(tmp_path):
    """The old file moved away, then (after a pause longer than a batch) the new one written:
    the build waits for the new file and reads it once; a save of the same bytes builds nothing."""
    with started(tmp_path, SCENE) as watch:
        path = watch.state.path
        os.replace(path, f"{path}~")
        time.sleep(0.3)
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(MOVED)
        _wait_builds(watch, 2)
        time.sleep(SETTLE_S)
        assert watch.state.builds == 2 and watch.state.build.ok
        save_by_rename(path, MOVED)
        time.sleep(SETTLE_S + 0.5)
        assert watch.state.builds == 2


def test_a_deleted_scene_is_an_error_build(tmp_path):
    with started(tmp_path, SCENE) as watch:
        os.remove(watch.state.path)
        _wait_builds(watch, 2)
        build = watch.state.build
        assert not build.ok and build.formatted()[0].startswith(f"{watch.state.path}:1:1: error: cannot read")
        assert watch.state.last_good.version == 1
