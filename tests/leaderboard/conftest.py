"""Shared fixtures of the leaderboard tests: tiny suite files, the CLI as a subprocess (the
smoke tests) and through ``clue_gym.cli.main`` in this process (the rest: no interpreter start)."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DAY = "01-07:1"
TWO_JOBS = "  - agent: default-schedule\n  - agent: sinergym-rbc\n"


def _write_suite(folder: Path, name: str, entries: str, cities: str = "[Pittsburgh]") -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(
        f"name: {name}\n"
        f"defaults: {{cities: {cities}, periods: ['{DAY}'], seeds: [0]}}\n"
        f"entries:\n{entries}"
    )
    return path


def _clue_gym(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "MPLBACKEND": "Agg", "OMP_NUM_THREADS": "1"}
    return subprocess.run(
        [sys.executable, "-m", "clue_gym", *args],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


@pytest.fixture
def make_suite(tmp_path: Path) -> Callable[..., Path]:
    """``make_suite(name, entries_yaml, cities="[Pittsburgh]")``: a one-day suite file."""
    return lambda name, entries, cities="[Pittsburgh]": _write_suite(
        tmp_path, name, entries, cities
    )


@pytest.fixture(scope="session")
def clue_gym() -> Callable[..., subprocess.CompletedProcess[str]]:
    """``clue_gym(*args)``: ``python -m clue_gym ARGS`` from the repository root."""
    return _clue_gym


@pytest.fixture(scope="session")
def two_job_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, str]:
    """A two-job suite (the rule-based agents, one day) run once through the CLI with the
    local backend: ``(suite file, results root, stdout)``."""
    folder = tmp_path_factory.mktemp("two")
    suite = _write_suite(folder, "two", TWO_JOBS)
    run = _clue_gym(
        "leaderboard", "--suite", str(suite), "--jobs", "2", "--out", str(folder / "results")
    )
    assert run.returncode == 0, run.stderr
    return suite, folder / "results", run.stdout
