"""The version is written once, in ``pyproject.toml``; everything that prints one reads it."""

from __future__ import annotations

import re
from pathlib import Path

import clue_gym
from clue_gym._version import PYPROJECT, pyproject_version
from clue_gym.results import package_version

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("envs", "agents", "clue_gym", "leaderboard")


def test_package_version_is_pyprojects() -> None:
    assert PYPROJECT == ROOT / "pyproject.toml"
    expected = pyproject_version()
    assert re.fullmatch(r"\d+\.\d+\.\d+\S*", expected), expected
    assert clue_gym.__version__ == expected, (
        f"clue_gym.__version__ is {clue_gym.__version__} but pyproject.toml says {expected}: "
        f"the installed metadata is stale; reinstall with pip install -e ."
    )
    assert package_version() == expected  # what result and job files record


def test_no_package_writes_a_version_of_its_own() -> None:
    assignment = re.compile(r"""^\s*__version__\s*=\s*["']""", re.MULTILINE)
    written = [
        str(path.relative_to(ROOT))
        for package in PACKAGES
        for path in (ROOT / package).rglob("*.py")
        if assignment.search(path.read_text(encoding="utf-8"))
    ]
    assert not written, f"a version literal in {written}; read clue_gym.__version__ instead"
