"""The package version, read from the installed distribution's metadata.

``pyproject.toml``'s ``[project] version`` is the one place the version is written; installing
(``pip install -e .``) copies it into the metadata that :func:`importlib.metadata.version` reads.
A source tree on ``sys.path`` that was never installed reads ``pyproject.toml`` itself.
"""

from __future__ import annotations

import tomllib
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

DISTRIBUTION = "clue-gym"
PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"

__all__ = ["DISTRIBUTION", "__version__", "pyproject_version"]


def pyproject_version(path: Path = PYPROJECT) -> str:
    """``[project] version`` of ``path``.

    Raises:
        FileNotFoundError: no ``pyproject.toml`` at ``path`` (an installed wheel ships none).
    """
    with path.open("rb") as file:
        return str(tomllib.load(file)["project"]["version"])


def _version() -> str:
    try:
        return version(DISTRIBUTION)
    except PackageNotFoundError:
        if PYPROJECT.is_file():
            return pyproject_version()
        raise


__version__ = _version()
