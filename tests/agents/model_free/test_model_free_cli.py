"""`clue-gym train` as a subprocess at a tiny budget, then `clue-gym evaluate` on its agent."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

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
        f"model={folder / 'agent.zip'}",
        "--out",
        str(tmp_path / "eval"),
    )
    assert run.returncode == 0, run.stderr
    assert "ppo" in run.stdout


def test_train_usage_errors(tmp_path: Path) -> None:
    run = clue_gym("train", "--env", "CLUE-5Zone-Paris-v0", "--out", str(tmp_path))
    assert run.returncode == 2 and "valid envs: CLUE-5Zone-Pittsburgh-v0" in run.stderr
    run = clue_gym("train", "--train-period", "feb", "--eval-period", "feb", "--out", str(tmp_path))
    assert run.returncode == 2 and "widen train_period" in run.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("default:\n  learning_rat: 0.1\n")
    run = clue_gym("train", "--hyperparams", str(bad), "--steps", "10", "--out", str(tmp_path))
    assert run.returncode == 2 and "unknown key 'learning_rat'" in run.stderr
