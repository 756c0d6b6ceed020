"""Every command CONTRIBUTING.md names exists: its modules, console subcommands and files."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TEXT = (ROOT / "CONTRIBUTING.md").read_text(encoding="utf-8")
MODULES = sorted(set(re.findall(r"python -m ([a-z_][a-z0-9_.]*)", TEXT)))
SUBCOMMANDS = sorted(set(re.findall(r"clue-gym ([a-z]+)", TEXT)))
#: Paths another branch of issue #14 adds; drop an entry once it is merged.
PENDING: set[str] = set()
PATHS = sorted(
    set(re.findall(r"`((?:envs|agents|clue_gym|leaderboard|tests)/[A-Za-z0-9_./-]+)`", TEXT))
)


@pytest.mark.parametrize("module", MODULES)
def test_module_exists(module: str) -> None:
    assert importlib.util.find_spec(module) is not None, f"CONTRIBUTING.md names {module}"


def test_subcommands_exist() -> None:
    from clue_gym.cli import build_parser

    parser = build_parser()
    (actions,) = [a for a in parser._actions if a.choices and isinstance(a.choices, dict)]
    assert set(SUBCOMMANDS) <= set(actions.choices), SUBCOMMANDS


@pytest.mark.parametrize("path", PATHS)
def test_path_exists(path: str) -> None:
    if "<" in path or "*" in path:
        pytest.skip("a pattern (<key>, *.npz), not a path")
    if path in PENDING and not (ROOT / path).exists():
        pytest.skip(f"{path} comes with another branch of issue #14")
    assert (ROOT / path).exists(), f"CONTRIBUTING.md names {path}, which is not in the tree"
