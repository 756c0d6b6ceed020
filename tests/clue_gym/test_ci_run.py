"""``.ci/run`` runs exactly the README's two commands and treats "no tests" as failure."""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / ".ci" / "run"


def readme(install: str, test: str) -> str:
    return (
        f"# x\n\n<!-- ci:install-and-run -->\n```bash\n{install}\n```\n\ntext\n\n"
        f"<!-- ci:test -->\n```bash\n{test}\n```\n"
    )


def run_in(tmp_path: Path, text: str, *args: str) -> subprocess.CompletedProcess[str]:
    """Run a copy of .ci/run in a scratch repository holding README text ``text``."""
    (tmp_path / ".ci").mkdir(exist_ok=True)
    shutil.copy(SCRIPT, tmp_path / ".ci" / "run")
    (tmp_path / "README.md").write_text(text)
    env = {k: v for k, v in os.environ.items() if k != "CI_VENV"}
    return subprocess.run(
        ["bash", str(tmp_path / ".ci" / "run"), *args],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )


def test_script_is_executable_and_strict() -> None:
    assert SCRIPT.stat().st_mode & stat.S_IXUSR
    lines = SCRIPT.read_text().splitlines()
    assert lines[0] == "#!/usr/bin/env bash"
    assert "set -euo pipefail" in lines
    assert "python -m pip install torch==2.13.0" in SCRIPT.read_text()


def test_readme_has_the_two_ci_commands() -> None:
    if not (ROOT / "README.md").exists():
        pytest.fail(
            "README.md is missing; it must hold the <!-- ci:install-and-run --> and "
            "<!-- ci:test --> command blocks that .ci/run runs"
        )
    run = subprocess.run(
        ["bash", str(SCRIPT), "--print"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=30,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    install, test = run.stdout.splitlines()
    assert "pip install" in install and "clue-gym" in install
    assert "pip install -e '.[test,energyplus]'" in test and "pytest" in test


def test_print_extracts_both_commands(tmp_path: Path) -> None:
    run = run_in(tmp_path, readme("echo one", "echo two && echo three"), "--print")
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines() == ["echo one", "echo two && echo three"]


@pytest.mark.parametrize(
    "text",
    [
        "# no markers\n",
        "<!-- ci:install-and-run -->\n```bash\na\nb\n```\n<!-- ci:test -->\n```bash\nc\n```\n",
    ],
)
def test_malformed_readme_fails(tmp_path: Path, text: str) -> None:
    run = run_in(tmp_path, text, "--print")
    assert run.returncode != 0 and "exactly one command line" in run.stderr


@pytest.mark.parametrize(
    ("test_command", "code", "message"),
    [
        ("true", 0, "CI passed"),
        ("exit 5", 1, "no tests"),
        ("exit 3", 3, "failed with exit code 3"),
    ],
)
def test_exit_codes(tmp_path: Path, test_command: str, code: int, message: str) -> None:
    run = run_in(tmp_path, readme("echo installed", test_command), "--no-venv")
    assert run.returncode == code, run.stderr
    assert "installed" in run.stdout
    assert message in run.stdout + run.stderr


def test_failing_install_stops_before_tests(tmp_path: Path) -> None:
    run = run_in(tmp_path, readme("false", "echo should-not-run"), "--no-venv")
    assert run.returncode != 0 and "should-not-run" not in run.stdout
