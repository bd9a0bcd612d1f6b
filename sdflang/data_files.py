"""Where the grammar and the templates are: in the installed package, or beside it in a checkout.

Installing maps the top-level ``grammar/`` and ``templates/`` folders to the packages
``sdflang.grammar`` and ``sdflang.templates`` (``package-dir`` in pyproject.toml). When
Python imports ``sdflang`` straight from a source checkout instead (``python -m sdflang``
run in the repository's root, which puts the root first on ``sys.path``), those packages
do not exist there; the folders beside ``sdflang/`` are the same files, so they are used.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def data_folder(name: str) -> Path:
    """The folder of ``sdflang.<name>`` (``grammar`` or ``templates``)."""
    try:
        return Path(str(resources.files(f"sdflang.{name}")))
    except ModuleNotFoundError:
        beside = Path(__file__).resolve().parent.parent / name
        if (beside / "__init__.py").is_file():
            return beside
        raise
