"""``sdflang watch``: a live preview of a scene file in the browser (see :mod:`sdflang.watch.server`)."""

from __future__ import annotations

import os
import sys
import threading
import webbrowser

from .server import Watch, is_loopback

__all__ = ["Watch", "serve"]


def serve(path: str, host: str = "127.0.0.1", port: int = 8765, open_browser: bool = True) -> int:
    """Serve ``path`` until interrupted, printing each build's diagnostics; the CLI's exit status."""
    try:
        import watchfiles  # noqa: F401  (the watcher thread's; a missing one is a missing system piece)
    except ImportError:
        print("sdflang: error: sdflang watch needs the Python package watchfiles; install it with: "
              "pip install watchfiles", file=sys.stderr)
        return 2
    if not os.path.isfile(path):
        print(f"sdflang: error: cannot read {path}: no such file", file=sys.stderr)
        return 2
    if not is_loopback(host):
        print(f"sdflang watch: warning: --host {host} is not a loopback address: other machines can see "
              "the scene and its source", file=sys.stderr)
    try:
        watch = Watch(path, host, port)
    except OSError as error:
        print(f"sdflang: error: cannot listen on {host}:{port}: {error.strerror or error}", file=sys.stderr)
        return 2
    print(f"sdflang watch: serving {path} at {watch.url} (Ctrl-C stops)", flush=True)
    if open_browser:
        threading.Thread(target=webbrowser.open, args=(watch.url,), daemon=True).start()
    seen = 0
    try:
        while True:
            build = watch.state.wait_newer(seen, 1.0)
            if build is None:
                continue
            seen = build.version
            for text in build.formatted():
                print(text, file=sys.stderr)
            status = "ok" if build.ok else f"{len([d for d in build.diagnostics if d.severity == 'error'])} error(s)"
            print(f"sdflang watch: build {build.version}: {status} ({build.seconds * 1000:.0f} ms)", flush=True)
    except KeyboardInterrupt:
        return 0
    finally:
        watch.close()
