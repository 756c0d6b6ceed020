"""CLI tests: the real commands as subprocesses at one-day budgets (one smoke test per command),
and the usage errors, which only check messages, through ``main`` in this process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
DAY = "01-09:1"


def clue_gym(
    *args: str, timeout: float = 120, python_flags: tuple[str, ...] = ()
) -> subprocess.CompletedProcess[str]:
    """Run ``python [FLAGS] -m clue_gym.cli ARGS`` from the repository root."""
    env = {**os.environ, "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, *python_flags, "-m", "clue_gym.cli", *args],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


# What ``clue-gym --help`` must start without: the commands import them when they run.
HEAVY = ("clue_gym.harness", "matplotlib", "torch", "stable_baselines3", "leaderboard", "pvlib")


def test_help_lists_commands(clue_gym_main: Callable[..., tuple[int, str, str]]) -> None:
    run = clue_gym("--help", python_flags=("-X", "importtime"))
    assert run.returncode == 0, run.stderr
    for word in ("envs", "agents", "evaluate", "baselines", "examples:"):
        assert word in run.stdout
    imported = {line.rsplit("|", 1)[-1].strip() for line in run.stderr.splitlines()}
    assert {"clue_gym.config_args", "envs"} <= imported  # the listing is not empty
    assert not [m for m in imported if m.split(".")[0] in HEAVY or m in HEAVY]
    code, out, _ = clue_gym_main("evaluate", "--help")
    assert code == 0 and "--forecast-steps" in out and "(default: jan)" in out


def test_envs_and_agents() -> None:
    run = clue_gym("envs")
    assert run.returncode == 0, run.stderr
    for env_id in ("CLUE-5Zone-Pittsburgh-v0", "CLUE-5Zone-Tucson-v0", "CLUE-5Zone-NewYork-v0"):
        assert env_id in run.stdout
    assert "MM-DD:DAYS" in run.stdout
    run = clue_gym("agents")
    assert run.returncode == 0 and "default-schedule" in run.stdout and "sinergym-rbc" in run.stdout


def test_evaluate_writes_outputs(tmp_path: Path) -> None:
    run = clue_gym(
        "evaluate",
        "--agent",
        "sinergym-rbc",
        "--env",
        "CLUE-5Zone-Tucson-v0",
        "--period",
        DAY,
        "--seed",
        "3",
        "--out",
        str(tmp_path),
    )
    assert run.returncode == 0, run.stderr
    assert "sinergym-rbc" in run.stdout and "energy_ratio_vs_default" in run.stdout
    names = sorted(p.name for p in tmp_path.iterdir())
    stem = "CLUE-5Zone-Tucson-v0__sinergym-rbc__01-09+1d__3"
    assert names == [f"{stem}.csv", f"{stem}.json", f"{stem}.png"]
    payload = json.loads((tmp_path / f"{stem}.json").read_text())
    assert payload["config"]["seed"] == 3 and payload["git_revision"]
    assert payload["comparison"]["energy_ratio_vs_default"] > 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--agent", "nope"], "valid agents: default-schedule, sinergym-rbc"),
        (["--env", "CLUE-5Zone-Paris-v0"], "valid envs: CLUE-5Zone-Pittsburgh-v0"),
        (["--period", "feb30"], "MM-DD:DAYS"),
        (["-O", "horizon=3"], "no options"),
        (["--reward", "comfy"], "invalid choice"),
        (["--tolerance", "nan"], "--tolerance must be a finite number of kelvin >= 0"),
        (["--tolerance", "inf"], "--tolerance must be a finite number of kelvin >= 0"),
        (["--tolerance", "-1"], "--tolerance must be a finite number of kelvin >= 0"),
        (["--episodes", "0"], "--episodes must be >= 1"),
        (["--faults", "fire"], "unknown fault scenario 'fire'; known: temperature-stuck"),
        (["--agent", "ppo", "-O", "model=/nonexistent.npz"], "cannot build the agent: no policy"),
        (["--agent", "ppo", "-O", "model=pretrained:ppo-tucson"], "shipped: pretrained:ppo-"),
        (["--plot-day", "2020-13-01"], "--plot-day takes a date as YYYY-MM-DD"),
        (["--plot-day", "2021-03-01"], "is not a day of the period; pick one from 01-09"),
        (["--forecast-steps", "-3"], "cannot make the env: forecast_steps must be"),
        (["--agent", "clue", "-O", "device=tpu9"], "device 'tpu9' is not a torch device"),
        (["--agent", "clue", "-O", "samples=-5"], "samples and horizon must be >= 1"),
        (["--agent", "de-mbrl", "-O", "epochs=0"], "epochs and batch_size must be >= 1"),
    ],
)
def test_usage_errors_name_the_fix(
    args: list[str],
    message: str,
    tmp_path: Path,
    clue_gym_main: Callable[..., tuple[int, str, str]],
) -> None:
    code, _, err = clue_gym_main("evaluate", "--period", DAY, "--out", str(tmp_path), *args)
    assert code == 2
    assert message in err and "usage: clue-gym evaluate" in err
    assert not any(tmp_path.iterdir())


def test_an_unwritable_out_is_a_usage_error_before_the_run(
    tmp_path: Path, clue_gym_main: Callable[..., tuple[int, str, str]]
) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    code, _, err = clue_gym_main("evaluate", "--period", DAY, "--out", str(blocker / "sub"))
    assert code == 2 and "is not a writable folder" in err and "give another --out" in err


def test_a_bad_suite_file_is_a_usage_error(
    tmp_path: Path, clue_gym_main: Callable[..., tuple[int, str, str]]
) -> None:
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(bytes(range(256)))
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("name: bomb\nentries: &e [{agent: clue}]\nmore: *e\n")
    for path, message in ((binary, "not UTF-8 text"), (bomb, "aliases")):
        code, _, err = clue_gym_main("leaderboard", "--suite", str(path), "--out", str(tmp_path))
        assert code == 2 and message in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["binary.yaml", "bomb.yaml"]


def test_the_ray_backend_without_ray_is_a_usage_error_that_writes_nothing(
    tmp_path: Path, clue_gym_main: Callable[..., tuple[int, str, str]], monkeypatch
) -> None:
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "ray" else real(name, *a)
    )
    code, _, err = clue_gym_main("leaderboard", "--backend", "ray", "--out", str(tmp_path))
    assert code == 2 and "needs Ray" in err and "--backend local" in err
    assert list(tmp_path.iterdir()) == []


def test_baselines_one_day(tmp_path: Path) -> None:
    run = clue_gym("baselines", "--period", DAY, "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    summary = pd.read_csv(tmp_path / "summary.csv")
    assert len(summary) == 6
    assert set(summary["agent"]) == {"default-schedule", "sinergym-rbc"}
    assert set(summary["city"]) == {"Pittsburgh", "Tucson", "NewYork"}
    default = summary[summary["agent"] == "default-schedule"]
    assert (default["energy_ratio_vs_default"] == 1.0).all()
    assert len(list(tmp_path.glob("*.png"))) == 6
    for city in ("Pittsburgh", "Tucson", "NewYork"):
        assert city in run.stdout
