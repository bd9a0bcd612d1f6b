"""``sdflang watch SCENE``: a local web server that redraws the scene in the browser on every save.

* :class:`WatchState` holds the current build (:mod:`sdflang.watch.build`) and wakes the
  event streams when a new one is ready.
* A watcher thread (the ``watchfiles`` package) waits for changes to the scene's file and the
  files it imports (each build's ``files``, so the set follows the imports as they change): the
  folders are watched, not the file, so that an editor's save by write-and-rename (a new file
  under the old name) is seen, and the changes of one save (within ``QUIET_MS`` of each
  other) come as one batch: one rebuild per save.
* :class:`WatchServer` (the standard library's threading HTTP server) answers ``/`` (the
  page), ``/assets/NAME`` (the page's files, from the package only), ``/channels/N.png``
  (the default iChannel textures), ``/scene.json`` (the current build), ``/events``
  (server-sent events: one ``scene`` event per build) and ``POST /glsl-error`` (a browser's
  compile log, answered with the .sdf positions through the source map). Anything else
  is 404: no path reaches the file system. Requests whose ``Host`` is not the server's
  own address are refused (403), so that another site cannot read the scene through a
  name that resolves to 127.0.0.1.
"""

from __future__ import annotations

import io
import ipaddress
import json
import os
import threading
import time
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Callable, Optional
from urllib.parse import urlsplit

from .build import Build, build_scene, file_digest

QUIET_MS = 10  # a batch of changes ends after this long without another one (the watcher's poll step)
SETTLE_MS = 50  # how long a file that a save left missing must stay the same before it is read
MAX_BATCH_MS = 1600  # a batch never waits longer than this
KEEP_ALIVE_S = 15.0  # a comment line on idle event streams, so that dead ones are noticed
MAX_POST_BYTES = 1 << 20
READY_POLL_MS = 200  # the watcher's wait between checks of the stop event (its first one: ready)
REAPPEAR_S = 1.0  # how long a save may leave the scene file missing or changing before it is read

ASSET_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
               ".css": "text/css; charset=utf-8"}


def _assets() -> dict[str, tuple[bytes, str]]:
    """The page's files by name, read once from the package (``sdflang/watch/assets``)."""
    found = {}
    for entry in resources.files("sdflang.watch").joinpath("assets").iterdir():
        kind = ASSET_TYPES.get(os.path.splitext(entry.name)[1])
        if kind is not None and entry.is_file():
            found[entry.name] = (entry.read_bytes(), kind)
    return found


def _channel_png(channel: int) -> bytes:
    from PIL import Image

    from ..render import default_texture

    buffer = io.BytesIO()
    Image.fromarray(default_texture(channel)).save(buffer, format="PNG")
    return buffer.getvalue()


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class WatchState:
    """The current build, the last one without errors, and the condition streams wait on."""

    def __init__(self, path: str, compile_scene: Callable[..., Build] = build_scene):
        self.path = path
        self._compile = compile_scene
        self._changed = threading.Condition()
        self._building = threading.Lock()
        self.build: Optional[Build] = None
        self.last_good: Optional[Build] = None
        self.stopping = False

    @property
    def builds(self) -> int:
        return self.build.version if self.build else 0

    def rebuild(self) -> Build:
        with self._building:
            return self._rebuild()

    def refresh(self) -> Optional[Build]:
        """Rebuild if a file the current build read has changed since (checked and built under
        one lock, so that two threads noticing the same change make one build)."""
        with self._building:
            return self._rebuild() if self.changed() else None

    def _rebuild(self) -> Build:
        known = self.build.files[1:] if self.build else ()
        build = self._compile(self.path, self.builds + 1, known)
        with self._changed:
            self.build = build
            if build.ok:
                self.last_good = build
            self._changed.notify_all()
        return build

    def changed(self) -> bool:
        """Whether a file the current build read differs from what it read (byte for byte)."""
        return self.build is None or any(file_digest(path) != digest for path, digest in self.build.inputs)

    def watched_files(self) -> set[str]:
        files = self.build.files if self.build else (self.path,)
        return {os.path.realpath(f) for f in files}

    def wait_newer(self, version: int, timeout: float) -> Optional[Build]:
        """The current build once its version is above ``version``; None after ``timeout`` or at stop."""
        with self._changed:
            self._changed.wait_for(lambda: self.stopping or (self.build is not None and self.build.version > version),
                                   timeout)
            if self.stopping or self.build is None or self.build.version <= version:
                return None
            return self.build

    def stop(self) -> None:
        with self._changed:
            self.stopping = True
            self._changed.notify_all()

    def document(self) -> dict:
        """``/scene.json``: the current build; with errors, the last good build's shader as ``last_good``."""
        build = self.build
        document = build.as_json()
        if not build.ok and self.last_good is not None:
            good = self.last_good.as_json()
            document["last_good"] = {key: good[key] for key in ("version", "glsl", "program", "view_define", "params",
                                                                 "views", "dimension")}
        return document


def watch_changes(state: WatchState, stop: threading.Event, ready: threading.Event) -> None:
    """Rebuild once per batch of changes to the watched files (the scene and the files it
    imports), until ``stop`` is set; ``ready`` is set once the watcher sees changes (its first
    wait has begun). When a build imports files in other folders than the build before (an
    import added or removed), the watcher starts again on the new folders, and rebuilds if a
    file changed while it was starting."""
    import watchfiles

    while not stop.is_set():
        folders = watched_folders(state)

        def relevant(change, path: str) -> bool:
            return os.path.realpath(path) in state.watched_files()

        first = True
        for changes in watchfiles.watch(*folders, watch_filter=relevant, debounce=MAX_BATCH_MS, step=QUIET_MS,
                                        stop_event=stop, recursive=False, raise_interrupt=False,
                                        rust_timeout=READY_POLL_MS, yield_on_timeout=True):
            ready.set()
            if changes or first:
                for path in sorted({os.path.realpath(path) for _, path in changes} | {state.path}):
                    settle(path)
                state.refresh()  # the second batch of a save split in two reads what the first one built
            first = False
            if watched_folders(state) != folders:
                break  # the build reads files in other folders now: watch those


def watched_folders(state: WatchState) -> list[str]:
    """The folders of the files the current build read (watched, not the files: see the module);
    a missing file's folder that does not exist either is left out."""
    return sorted({os.path.dirname(f) or "." for f in state.watched_files() if os.path.isdir(os.path.dirname(f) or ".")})


def settle(path: str, limit_s: float = REAPPEAR_S) -> None:
    """Wait (up to ``limit_s``) for a scene file that a save left missing or empty: a save that
    moves the old file away first (Vim's backup), or that creates the file before it writes
    it, is read once the file is there and has stayed the same for ``SETTLE_MS``, instead of
    as a missing or half-written file. A file with bytes in it is read at once: the batch of
    changes came after ``QUIET_MS`` without another one."""
    try:
        if os.stat(path).st_size > 0:
            return
    except OSError:
        pass
    deadline = time.monotonic() + limit_s
    last = None
    while time.monotonic() < deadline:
        try:
            status = os.stat(path)
            now = (status.st_ino, status.st_size, status.st_mtime_ns)
        except OSError:
            now = None
        if now is not None and now == last:
            return
        last = now
        time.sleep(SETTLE_MS / 1000.0 if now is not None else 0.01)


class WatchServer(ThreadingHTTPServer):
    """The HTTP server of one watched scene."""

    daemon_threads = True

    def __init__(self, state: WatchState, host: str = "127.0.0.1", port: int = 0):
        self.state = state
        self.assets = _assets()
        self.channels: dict[int, bytes] = {}
        super().__init__((host, port), _Handler)

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        shown = f"[{host}]" if ":" in host else host
        return f"http://{shown}:{port}/"

    def allowed_hosts(self) -> set[str]:
        host, port = self.server_address[:2]
        names = {host, f"[{host}]"}
        if is_loopback(host):
            names |= {"localhost", "127.0.0.1", "[::1]"}
        return {f"{name}:{port}" for name in names}

    def channel(self, number: int) -> bytes:
        if number not in self.channels:
            self.channels[number] = _channel_png(number)
        return self.channels[number]


class _Handler(BaseHTTPRequestHandler):
    server: WatchServer
    server_version = "sdflang-watch"
    protocol_version = "HTTP/1.1"

    def log_message(self, format, *args) -> None:  # quiet: the terminal shows builds, not requests
        return

    def _host_ok(self) -> bool:
        return self.headers.get("Host", "") in self.server.allowed_hosts()

    def _send(self, status: int, body: bytes, kind: str = "text/plain; charset=utf-8") -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, document: dict) -> None:
        self._send(HTTPStatus.OK, json.dumps(document).encode("utf-8"), "application/json")

    def do_HEAD(self) -> None:
        self.do_GET()

    def do_GET(self) -> None:
        if not self._host_ok():
            return self._send(HTTPStatus.FORBIDDEN, b"this server answers only to its own address\n")
        path = urlsplit(self.path).path
        if path == "/":
            body, kind = self.server.assets["index.html"]
            return self._send(HTTPStatus.OK, body, kind)
        if path == "/scene.json":
            return self._json(self.server.state.document())
        if path == "/events":
            return self._events()
        if path.startswith("/assets/") and path[len("/assets/"):] in self.server.assets:
            body, kind = self.server.assets[path[len("/assets/"):]]
            return self._send(HTTPStatus.OK, body, kind)
        if path in {f"/channels/{n}.png" for n in range(4)}:
            return self._send(HTTPStatus.OK, self.server.channel(int(path[len("/channels/")])), "image/png")
        self._send(HTTPStatus.NOT_FOUND, b"not found\n")

    def do_POST(self) -> None:
        if not self._host_ok():
            return self._send(HTTPStatus.FORBIDDEN, b"this server answers only to its own address\n")
        if urlsplit(self.path).path != "/glsl-error":
            return self._send(HTTPStatus.NOT_FOUND, b"not found\n")
        try:
            length = int(self.headers.get("Content-Length", "0"))
            if not 0 < length <= MAX_POST_BYTES:
                raise ValueError("bad length")
            report = json.loads(self.rfile.read(length))
            version, log, view = int(report["version"]), str(report["log"]), str(report.get("view", "color"))
        except (ValueError, KeyError, TypeError):
            return self._send(HTTPStatus.BAD_REQUEST, b"expected {version, log, view}\n")
        state = self.server.state
        build = next((b for b in (state.build, state.last_good) if b is not None and b.version == version), None)
        if build is None:
            return self._send(HTTPStatus.CONFLICT, b"that version is gone\n")
        self._json({"version": version, "formatted": build.glsl_errors(log, view)})

    def _events(self) -> None:
        """Server-sent events: the current build at once, then each new one as it is made."""
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True
        state = self.server.state
        version = 0
        try:
            while True:
                build = state.wait_newer(version, KEEP_ALIVE_S)
                if state.stopping:
                    return
                if build is None:
                    self.wfile.write(b": keep-alive\n\n")
                else:
                    data = json.dumps(state.document())
                    self.wfile.write(f"event: scene\nid: {build.version}\ndata: {data}\n\n".encode("utf-8"))
                    version = build.version
                self.wfile.flush()
        except (BrokenPipeError, ConnectionResetError, TimeoutError):
            return


class Watch:
    """A running watch: the server and the watcher threads; :meth:`close` stops both."""

    def __init__(self, path: str, host: str = "127.0.0.1", port: int = 0):
        self.state = WatchState(path)
        self.state.rebuild()
        self.server = WatchServer(self.state, host, port)
        self._stop = threading.Event()
        watching = threading.Event()
        self._threads = [threading.Thread(target=self.server.serve_forever, name="sdflang-watch-http", daemon=True),
                         threading.Thread(target=watch_changes, args=(self.state, self._stop, watching),
                                          name="sdflang-watch-files", daemon=True)]
        for thread in self._threads:
            thread.start()
        watching.wait(timeout=10)
        self.state.refresh()  # saved while the watcher was starting

    @property
    def url(self) -> str:
        return self.server.url

    def close(self) -> None:
        self._stop.set()
        self.state.stop()
        self.server.shutdown()
        self.server.server_close()
        for thread in self._threads:
            thread.join(timeout=5)

    def __enter__(self) -> "Watch":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
