"""Imports: ``import "shapes.sdf"`` and ``import "shapes.sdf" as s``.

A path is relative to the folder of the importing file (the working folder for text
without a file, such as standard input); a path starting with ``std/`` names a file of
the standard library shipped inside the package (``sdflang/std/``). Each file is read,
parsed and checked once per compile, however many files import it; what it exports is
its own let bindings and functions (not what it imports itself). Its scene and settings
statements, if any, are not used: a library may carry a scene that previews it.

A cycle of imports is an error at the import that starts it, naming the chain; a missing
or unreadable file is an error at the path of the import. Errors inside an imported file
are located in that file (:attr:`sdflang.diagnostics.Diagnostic.source`).

The checker of a file is :mod:`sdflang.check`; this module calls it back through the
``check_library`` function it is given, so that the two do not import each other.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

from . import syntax as sx
from .diagnostics import ERROR, Diagnostic
from .source import SourceFile, Span

STD_PREFIX = "std/"
STD_FOLDER = Path(__file__).resolve().parent / "std"
NO_FILE = "<input>"


def decode(data: bytes, filename: str) -> tuple[SourceFile, Optional[Diagnostic]]:
    """A file's bytes as UTF-8 text (one byte order mark dropped), and the problem if they are
    not UTF-8: then the text is decoded loosely and the problem located at its line and column."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        column = error.start - (data.rfind(b"\n", 0, error.start) + 1) + 1
        message = f"the file is not valid UTF-8 text (byte 0x{data[error.start]:02x}); save it as UTF-8"
        loose = SourceFile(data.decode("utf-8", errors="replace"), filename)
        return loose, Diagnostic(ERROR, message, Span.point(line, column))
    return SourceFile(text, filename), None


def std_files() -> list[str]:
    """The standard library's files, as imports name them (``std/shapes.sdf``)."""
    return sorted(f"{STD_PREFIX}{path.name}" for path in STD_FOLDER.glob("*.sdf"))


def resolve_path(importer: SourceFile, path: str) -> str:
    """The file an import names, as a path to print (relative where the importer's was)."""
    if path.startswith(STD_PREFIX):
        return str(STD_FOLDER / path[len(STD_PREFIX):])
    if os.path.isabs(path):
        return path
    if importer.filename == NO_FILE or importer.filename.startswith("<"):
        return os.path.normpath(path)
    return os.path.normpath(os.path.join(os.path.dirname(importer.filename), path))


@dataclass(eq=False)
class Exports:
    """What an imported file binds: its let bindings' values and its functions, by name."""

    source: SourceFile
    values: dict = field(default_factory=dict)
    functions: dict = field(default_factory=dict)

    def names(self) -> list[str]:
        return [*self.values, *self.functions]


@dataclass
class _Open:
    """A file being checked, on the chain of imports that led to it."""

    real_path: str
    shown: str  # the path as the chain's message shows it
    statement: Optional[sx.Import] = None  # its import of the next file on the chain
    report: Optional[Callable[[str, Span], None]] = None


class Imports:
    """The files one compile reads: resolves, reads, parses and checks each once.

    ``check_library(module, imports)`` checks a parsed imported file and returns its
    :class:`Exports`. ``files`` lists every file imported, in the order first read (the
    scene's own file not included): what a watcher of the scene watches.
    """

    def __init__(self, root: SourceFile, check_library: Callable[..., Exports]):
        self.check_library = check_library
        self.files: list[str] = []
        self.missing: list[str] = []  # the files imports name that do not exist (real paths), for a watcher
        self._modules: dict[str, Optional[Exports]] = {}
        self._root_folder = self._folder(root.filename)
        self._chain: list[_Open] = []
        if root.filename != NO_FILE and os.path.isfile(root.filename):
            self._chain.append(_Open(os.path.realpath(root.filename), os.path.basename(root.filename)))

    @staticmethod
    def _folder(filename: str) -> str:
        if filename == NO_FILE or filename.startswith("<"):
            return os.getcwd()
        return os.path.dirname(os.path.abspath(filename))

    def resolve(self, importer: SourceFile, path: str) -> str:
        return resolve_path(importer, path)

    def _shown(self, resolved: str, path: str) -> str:
        if path.startswith(STD_PREFIX):
            return path
        return os.path.relpath(os.path.abspath(resolved), self._root_folder)

    def load(self, importer: SourceFile, statement: sx.Import, report, add) -> Optional[Exports]:
        """The exports of the file ``statement`` imports, or None after reporting why not.

        ``report(message, span)`` reports in the importing file; ``add(diagnostic)`` adds a
        diagnostic located in the imported file.
        """
        path = statement.path
        if not path:
            report('an import needs a file name: import "shapes.sdf"', statement.path_span)
            return None
        resolved = self.resolve(importer, path)
        real = os.path.realpath(resolved)
        shown = self._shown(resolved, path)
        for index, opened in enumerate(self._chain):
            if opened.real_path == real:
                self._report_cycle(index, shown, statement, report)
                return None
        if real in self._modules:
            return self._modules[real]
        try:
            with open(resolved, "rb") as handle:
                data = handle.read()
        except FileNotFoundError:
            if real not in self.missing:
                self.missing.append(real)
            report(self._missing(path, resolved), statement.path_span)
            return None
        except IsADirectoryError:
            report(f'cannot import "{path}": it is a folder, not a file', statement.path_span)
            return None
        except OSError as error:
            report(f'cannot import "{path}": {error.strerror or error}', statement.path_span)
            return None
        self.files.append(real)
        source, problem = decode(data, resolved)
        if problem is not None:
            add(Diagnostic(problem.severity, problem.message, problem.span, source))
            self._modules[real] = None
            return None
        if self._chain:
            self._chain[-1].statement = statement
            self._chain[-1].report = report
        self._chain.append(_Open(real, shown))
        try:
            exports = self.check_library(source, self)
        finally:
            self._chain.pop()
        self._modules[real] = exports
        return exports

    def _missing(self, path: str, resolved: str) -> str:
        if path.startswith(STD_PREFIX):
            files = ", ".join(std_files())
            return f'cannot import "{path}": the standard library has no such file (it has {files})'
        return f'cannot import "{path}": there is no file {self._shown(resolved, path)}'

    def _report_cycle(self, index: int, shown: str, statement: sx.Import, report) -> None:
        """A cycle: the chain from the file at ``index`` back to it, reported at the import
        in that file that starts it (the closing import itself when the file imports itself)."""
        links = self._chain[index:]
        names = [opened.shown for opened in links] + [links[0].shown]
        message = "import cycle: " + " -> ".join(names)
        first = links[0]
        if first.statement is not None and first.report is not None and len(links) > 1:
            first.report(message, first.statement.path_span)
        else:
            report(message, statement.path_span)
