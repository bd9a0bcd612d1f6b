"""A small Language Server Protocol client for the tests: JSON-RPC over a real process's pipes.

It starts ``python -P -m sdflang lsp`` (the command an editor runs), frames messages with
``Content-Length`` headers as the protocol says, and reads the server's messages on a
thread: responses are matched to their requests by id, notifications are queued by method.
"""

from __future__ import annotations

import itertools
import json
import queue
import subprocess
import sys
import threading
from pathlib import Path

TIMEOUT = 60.0


class LspClient:
    def __init__(self, command=None):
        self.process = subprocess.Popen(command or [sys.executable, "-P", "-m", "sdflang", "lsp"],
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self._ids = itertools.count(1)
        self._responses: dict[int, queue.Queue] = {}
        self._notifications: dict[str, queue.Queue] = {}
        self._lock = threading.Lock()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    # --- the wire -----------------------------------------------------------------------------------

    def _send(self, message: dict) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode("utf-8")
        self.process.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.process.stdin.flush()

    def _read(self) -> None:
        stream = self.process.stdout
        while True:
            length = None
            while True:
                line = stream.readline()
                if not line:
                    return
                line = line.strip()
                if not line:
                    break
                name, _, value = line.decode("ascii").partition(":")
                if name.lower() == "content-length":
                    length = int(value)
            message = json.loads(stream.read(length).decode("utf-8"))
            if "id" in message and "method" not in message:
                self._queue(self._responses, message["id"]).put(message)
            elif "method" in message:
                if "id" in message:  # a request from the server (e.g. workspace/configuration): answer null
                    self._send({"id": message["id"], "result": None})
                self._queue(self._notifications, message["method"]).put(message.get("params"))

    def _queue(self, table: dict, key) -> queue.Queue:
        with self._lock:
            return table.setdefault(key, queue.Queue())

    # --- requests and notifications -------------------------------------------------------------------

    def request(self, method: str, params) -> object:
        number = next(self._ids)
        self._send({"id": number, "method": method, "params": params})
        response = self._queue(self._responses, number).get(timeout=TIMEOUT)
        assert "error" not in response, response["error"]
        return response["result"]

    def notify(self, method: str, params) -> None:
        self._send({"method": method, "params": params})

    def notification(self, method: str, timeout: float = TIMEOUT):
        return self._queue(self._notifications, method).get(timeout=timeout)

    def diagnostics_for(self, uri: str, version=None) -> list[dict]:
        """The next diagnostics published for ``uri`` (of ``version``, if given)."""
        while True:
            params = self.notification("textDocument/publishDiagnostics")
            if params["uri"] == uri and (version is None or params.get("version") == version):
                return params["diagnostics"]

    # --- a session --------------------------------------------------------------------------------------

    def initialize(self, root: Path) -> dict:
        result = self.request("initialize", {"processId": None, "rootUri": root.as_uri(), "capabilities": {}})
        self.notify("initialized", {})
        return result

    def open(self, path: Path, text: str, version: int = 1) -> str:
        uri = path.as_uri()
        self.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "sdflang",
                                                              "version": version, "text": text}})
        return uri

    def change(self, uri: str, text: str, version: int) -> None:
        self.notify("textDocument/didChange", {"textDocument": {"uri": uri, "version": version},
                                               "contentChanges": [{"text": text}]})

    def close(self) -> int:
        try:
            self.request("shutdown", None)
            self.notify("exit", None)
            return self.process.wait(timeout=TIMEOUT)
        finally:
            if self.process.poll() is None:
                self.process.kill()
                self.process.wait()
            self.process.stdin.close()
            self.process.stdout.close()
            self.process.stderr.close()
