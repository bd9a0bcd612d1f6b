"""A headless Chromium page driven over the DevTools protocol on a pipe: how the watch
tests and the latency benchmark look at what the page draws.

Chromium runs as :mod:`sdflang.webgl` runs it (WebGL2 on ANGLE's SwiftShader, nothing
that talks to the network) with ``--remote-debugging-pipe``: it reads protocol commands
from its file descriptor 3 and writes answers and events to 4, each a JSON text ended by a
NUL byte. No WebSocket and no port are involved; the browser ends with :meth:`Page.close`.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from typing import Any, Optional

from ..webgl import CHROMIUM_FLAGS, chromium_path


class BrowserError(RuntimeError):
    """Chromium is missing, did not answer in time, or a script in the page failed."""


class Page:
    """One headless Chromium with one page at ``url``; :meth:`evaluate` runs JavaScript in it."""

    def __init__(self, url: str, size: tuple[int, int] = (320, 240), timeout_s: float = 60.0):
        executable = chromium_path()
        if executable is None:
            raise BrowserError("chromium is not installed (Debian package chromium)")
        self.timeout_s = timeout_s
        self._folder = tempfile.mkdtemp(prefix="sdflang-watch-browser-")
        commands_read, self._commands = os.pipe()
        self._answers, answers_write = os.pipe()

        def as_fds_3_and_4() -> None:  # in the child, before exec: the pipe ends become fds 3 and 4
            high_read = fcntl.fcntl(commands_read, fcntl.F_DUPFD, 10)
            high_write = fcntl.fcntl(answers_write, fcntl.F_DUPFD, 10)
            os.dup2(high_read, 3)
            os.dup2(high_write, 4)

        flags = [*CHROMIUM_FLAGS, "--remote-debugging-pipe", f"--user-data-dir={self._folder}/profile",
                 f"--window-size={size[0]},{size[1]}", "about:blank"]
        self._process = subprocess.Popen([executable, *flags], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                         stderr=subprocess.DEVNULL, pass_fds=(3, 4), preexec_fn=as_fds_3_and_4,
                                         start_new_session=True)
        os.close(commands_read)
        os.close(answers_write)
        self._next_id = 0
        self._answered: dict[int, dict] = {}
        self._arrived = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        try:
            targets = self._call("Target.getTargets")["targetInfos"]
            page = next(t for t in targets if t["type"] == "page")
            self._session = self._call("Target.attachToTarget", {"targetId": page["targetId"], "flatten": True})["sessionId"]
            self._call("Emulation.setDeviceMetricsOverride", {"width": size[0], "height": size[1],
                                                               "deviceScaleFactor": 1, "mobile": False}, session=True)
            self._call("Page.enable", session=True)
            self._call("Page.navigate", {"url": url}, session=True)
            self.wait_for("location.href !== 'about:blank' && document.readyState === 'complete'")
        except Exception:
            self.close()
            raise

    def _read(self) -> None:
        buffer = b""
        while True:
            try:
                chunk = os.read(self._answers, 1 << 16)
            except OSError:
                chunk = b""
            if not chunk:
                with self._arrived:
                    self._answered[-1] = {}
                    self._arrived.notify_all()
                return
            buffer += chunk
            while b"\0" in buffer:
                text, buffer = buffer.split(b"\0", 1)
                message = json.loads(text)
                if "id" in message:
                    with self._arrived:
                        self._answered[message["id"]] = message
                        self._arrived.notify_all()

    def _call(self, method: str, params: Optional[dict] = None, session: bool = False) -> dict:
        self._next_id += 1
        number = self._next_id
        message: dict[str, Any] = {"id": number, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = self._session
        os.write(self._commands, json.dumps(message).encode("utf-8") + b"\0")
        with self._arrived:
            if not self._arrived.wait_for(lambda: number in self._answered or -1 in self._answered, self.timeout_s):
                raise BrowserError(f"chromium did not answer {method} within {self.timeout_s:g} s")
            if number not in self._answered:
                raise BrowserError(f"chromium ended while answering {method}")
            answer = self._answered.pop(number)
        if "error" in answer:
            raise BrowserError(f"{method}: {answer['error'].get('message')}")
        return answer.get("result", {})

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page (promises awaited)."""
        result = self._call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                 "awaitPromise": True}, session=True)
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            raise BrowserError(f"the page's script failed: {details.get('exception', {}).get('description') or details}")
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout_s: Optional[float] = None, poll_s: float = 0.02) -> Any:
        """Poll ``expression`` until it is truthy; its value. BrowserError after ``timeout_s``."""
        deadline = time.monotonic() + (timeout_s or self.timeout_s)
        while True:
            value = self.evaluate(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                raise BrowserError(f"timed out waiting for {expression}")
            time.sleep(poll_s)

    def close(self) -> None:
        if self._process.poll() is None:
            try:
                os.killpg(self._process.pid, signal.SIGTERM)
                self._process.wait(timeout=10)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                os.killpg(self._process.pid, signal.SIGKILL)
                self._process.wait()
        for fd in (self._commands, self._answers):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self._folder, ignore_errors=True)

    def __enter__(self) -> "Page":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
