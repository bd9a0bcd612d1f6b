"""The one writer of sdflang's output files (``compile -o``, ``render -o``/``--raw``,
``bench --json``/``--plot``).

The rule, for a path ``OUT``:

* A symbolic link is followed: the file it points to is written (created if it does not
  exist yet) and the link stays a link.
* A path that exists and is not a regular file (a FIFO, a character device, a socket) is
  opened and written in place, never renamed over: ``-o /dev/stdout`` or a named pipe
  gets the bytes, and a device stays a device.
* A regular file with one link is replaced atomically: the bytes go to a temporary file in
  the same folder, which is then renamed over it. Readers see the old file or the new
  one, never half of one, and an interrupted write leaves the old file. The new file
  keeps the old one's permission bits (and owner, where the process may set it).
* A regular file with several hard links is written in place (truncated, then written):
  a rename would give ``OUT`` a new inode and split it from its other names, which is
  not what anyone who made the links wants. Such a write is not atomic.
* A file that is not writable (no write permission bit at all, or one this process may
  not write) is refused with :class:`PermissionError`; its permissions are never changed
  behind the user's back. A directory is refused with :class:`IsADirectoryError`.
* A new file is created atomically, like a replaced one, with the permissions of a newly
  created file (0666 less the umask).

Every failure is an :class:`OSError` naming the path; the command line turns it into
``sdflang: error: cannot write OUT: REASON`` and exit status 2.
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from typing import Union


def write_file(path: str, data: Union[str, bytes]) -> None:
    """Write ``data`` (text is written as UTF-8) to ``path`` by the rule of this module."""
    payload = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    target = os.path.realpath(path)
    try:
        status = os.stat(target)
    except FileNotFoundError:
        _replace(target, payload, None)
        return
    if stat.S_ISDIR(status.st_mode):
        raise IsADirectoryError(errno.EISDIR, "it is a directory", path)
    if not _writable(target, status):
        raise PermissionError(errno.EACCES, "the file is read-only (sdflang does not change its permissions)", path)
    if not stat.S_ISREG(status.st_mode) or status.st_nlink > 1:
        _write_in_place(target, payload, truncate=stat.S_ISREG(status.st_mode))
        return
    _replace(target, payload, status)


def _writable(target: str, status: os.stat_result) -> bool:
    """Whether the file may be written: some write bit is set (root's access() ignores the
    bits) and this process may write it."""
    if stat.S_ISREG(status.st_mode) and not status.st_mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH):
        return False
    return os.access(target, os.W_OK)


def _write_in_place(target: str, payload: bytes, truncate: bool) -> None:
    flags = os.O_WRONLY | (os.O_TRUNC if truncate else 0)
    handle = os.open(target, flags)
    with os.fdopen(handle, "wb", buffering=0) as out:
        view = memoryview(payload)
        while view:
            written = out.write(view)
            view = view[written:]


def _replace(target: str, payload: bytes, status) -> None:
    """Write a temporary file beside ``target`` and rename it over ``target``."""
    folder = os.path.dirname(target)
    if status is not None:
        mode = status.st_mode & 0o7777
    else:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    handle, temporary = tempfile.mkstemp(prefix=".sdflang-", dir=folder)
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(payload)
            out.flush()
            if status is not None:
                _keep_owner(out.fileno(), status)  # before the mode: a chown clears set-id bits
            os.fchmod(out.fileno(), mode)
        os.replace(temporary, target)
    except BaseException:
        try:
            os.unlink(temporary)
        except FileNotFoundError:
            pass
        raise


def _keep_owner(handle: int, status: os.stat_result) -> None:
    if (status.st_uid, status.st_gid) == (os.geteuid(), os.getegid()):
        return
    try:
        os.fchown(handle, status.st_uid, status.st_gid)
    except PermissionError:
        pass  # only root may give a file away; the new file is then the writer's
