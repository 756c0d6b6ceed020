"""Provenance helpers shared by data files and result files: the git revision, JSON-safe values.

They live in ``agents`` (the lowest package that writes provenance) so that ``clue_gym``
imports them rather than keeping a copy; ``envs`` writes none.
"""

from __future__ import annotations

import subprocess
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["git_revision", "jsonable"]


def git_revision() -> str:
    """``git rev-parse HEAD`` of the checkout holding this package, ``+dirty`` if modified,
    ``"unknown"`` outside a checkout."""
    root = Path(__file__).resolve().parent.parent

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], cwd=root, capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()

    try:
        head = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return f"{head}+dirty" if dirty else head


def jsonable(value: Any) -> Any:
    """``value`` with mappings, sequences and NumPy scalars turned into JSON types (others str)."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return str(value)
