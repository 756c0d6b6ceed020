"""`clue-gym train` as a subprocess at a tiny budget, then `clue-gym evaluate` on its agent."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from clue_gym.cli import main

ROOT = Path(__file__).resolve().parents[3]


def clue_gym(*args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "MPLBACKEND": "Agg", "OMP_NUM_THREADS": "1"}
    return subprocess.run(
        [sys.executable, "-m", "clue_gym.cli", *args],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )


@pytest.mark.slow
def test_train_then_evaluate(tmp_path: Path) -> None:
    run = clue_gym(
        "train",
        "--algo",
        "ppo",
        "--steps",
        "400",
        "--seed",
        "1",
        "--episode-days",
        "1",
        "--eval-freq",
        "200",
        "--eval-period",
        "02-01:1",
        "--no-progress",
        "--out",
        str(tmp_path),
    )
    assert run.returncode == 0, run.stderr
    assert "steps/s" in run.stdout and "last held-out evaluation (02-01:1)" in run.stdout
    folder = tmp_path / "CLUE-5Zone-Pittsburgh-v0__ppo__1"
    for name in (
        "agent.zip",
        "policy.npz",
        "best_agent.zip",
        "learning_curve.csv",
        "learning_curve.png",
        "train.json",
    ):
        assert (folder / name).is_file(), name
    assert json.loads((folder / "train.json").read_text())["config"]["seed"] == 1
    run = clue_gym(
        "evaluate",
        "--agent",
        "ppo",
        "--period",
        "01-09:1",
        "--no-baseline",
        "-O",
        f"model={folder / 'policy.npz'}",
        "--out",
        str(tmp_path / "eval"),
    )
    assert run.returncode == 0, run.stderr
    assert "ppo" in run.stdout


def test_train_usage_error_from_the_console(tmp_path: Path) -> None:
    run = clue_gym("train", "--env", "CLUE-5Zone-Paris-v0", "--out", str(tmp_path))
    assert run.returncode == 2 and "valid envs: CLUE-5Zone-Pittsburgh-v0" in run.stderr
    assert "usage: clue-gym train" in run.stderr and not any(tmp_path.iterdir())


def _train_error(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    """``clue-gym train ARGS`` through :func:`main` in this process: exit code 2, its stderr."""
    with pytest.raises(SystemExit) as exit_:
        main(["train", *args])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "usage: clue-gym train" in err
    return err


def test_train_usage_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = ("--out", str(tmp_path))
    assert "valid envs: CLUE-5Zone-Pittsburgh-v0" in _train_error(
        capsys, "--env", "CLUE-5Zone-Paris-v0", *out
    )
    err = _train_error(capsys, "--train-period", "feb", "--eval-period", "feb", *out)
    assert "widen train_period" in err
    bad = tmp_path / "bad.yaml"
    bad.write_text("default:\n  learning_rat: 0.1\n")
    err = _train_error(capsys, "--hyperparams", str(bad), "--steps", "10", *out)
    assert "unknown key 'learning_rat'" in err
    assert [p.name for p in tmp_path.iterdir()] == ["bad.yaml"]
