"""``.ci/run`` runs the README's two commands with lint and types between the test command's
install and its tests, and treats "no tests" as failure."""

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


def run_in(
    tmp_path: Path, text: str, *args: str, mypy_code: int = 0
) -> subprocess.CompletedProcess[str]:
    """Run a copy of .ci/run in a scratch repository holding README text ``text``.

    ``ruff`` and ``mypy`` are stand-ins on ``PATH`` that print their arguments; ``mypy`` exits
    with ``mypy_code``.
    """
    (tmp_path / ".ci").mkdir(exist_ok=True)
    shutil.copy(SCRIPT, tmp_path / ".ci" / "run")
    (tmp_path / "README.md").write_text(text)
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir(exist_ok=True)
    for tool, code in (("ruff", 0), ("mypy", mypy_code)):
        fake = bin_dir / tool
        fake.write_text(f'#!/usr/bin/env bash\necho "{tool} ran" "$@"\nexit {code}\n')
        fake.chmod(0o755)
    env = {k: v for k, v in os.environ.items() if k != "CI_VENV"}
    env["PATH"] = f"{bin_dir}{os.pathsep}{env['PATH']}"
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


def test_readme_has_the_two_ci_commands_and_lint_runs_third() -> None:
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
    install, test_install, lint, test = run.stdout.splitlines()
    assert "pip install" in install and "clue-gym" in install
    assert test_install == "pip install -e '.[test,energyplus]'" and test.startswith("pytest")
    assert lint == "ruff format --check . && ruff check . && mypy"


def test_print_extracts_the_commands_in_running_order(tmp_path: Path) -> None:
    run = run_in(tmp_path, readme("echo one", "echo two && echo three && echo four"), "--print")
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines() == [
        "echo one",
        "echo two",
        "ruff format --check . && ruff check . && mypy",
        "echo three && echo four",
    ]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("# no markers\n", "exactly one command line"),
        (
            "<!-- ci:install-and-run -->\n```bash\na\nb\n```\n<!-- ci:test -->\n```bash\nc\n```\n",
            "exactly one command line",
        ),
        (readme("echo one", "pytest -q"), "'<install> && <tests>'"),
    ],
)
def test_malformed_readme_fails(tmp_path: Path, text: str, message: str) -> None:
    run = run_in(tmp_path, text, "--print")
    assert run.returncode != 0 and message in run.stderr


@pytest.mark.parametrize(
    ("test_command", "code", "message"),
    [
        ("true", 0, "CI passed"),
        ("exit 5", 1, "no tests"),
        ("exit 3", 3, "failed with exit code 3"),
    ],
)
def test_exit_codes(tmp_path: Path, test_command: str, code: int, message: str) -> None:
    run = run_in(tmp_path, readme("echo installed", f"echo extra && {test_command}"), "--no-venv")
    assert run.returncode == code, run.stderr
    assert "installed" in run.stdout
    assert message in run.stdout + run.stderr


def test_lint_runs_after_the_test_install_and_before_the_tests(tmp_path: Path) -> None:
    run = run_in(tmp_path, readme("echo installed", "echo extra && echo tests"), "--no-venv")
    assert run.returncode == 0, run.stderr
    printed = [line for line in run.stdout.splitlines() if not line.startswith(":::")]
    assert printed == [
        "installed",
        "extra",
        "ruff ran format --check .",
        "ruff ran check .",
        "mypy ran",
        "tests",
    ]


def test_failing_lint_stops_before_tests(tmp_path: Path) -> None:
    run = run_in(
        tmp_path,
        readme("echo installed", "echo extra && echo should-not-run"),
        "--no-venv",
        mypy_code=1,
    )
    assert run.returncode == 1 and "should-not-run" not in run.stdout
    assert "lint or types failed" in run.stderr


def test_failing_install_stops_before_tests(tmp_path: Path) -> None:
    run = run_in(tmp_path, readme("false", "echo extra && echo should-not-run"), "--no-venv")
    assert run.returncode != 0 and "should-not-run" not in run.stdout
