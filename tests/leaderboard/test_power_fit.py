"""leaderboard.power_fit: the planner's effort power model on the history against the episodes."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from agents.planning.reward import EffortPowerModel
from leaderboard.power_fit import episode_transitions, fit_table

HEATING = np.array([900.0, 600, 1200, 700, 1600])
COOLING = np.array([300.0, 150, 60, 200, 1200])


def _power(temps, action, outdoor, heating=HEATING, cooling=COOLING) -> np.ndarray:
    coef = np.concatenate([heating, cooling, [500.0, 40.0, 80.0]])
    return EffortPowerModel.design(temps, action, outdoor) @ coef


def _history(rng: np.random.Generator, n: int, heating=HEATING, cooling=COOLING) -> tuple:
    temps = rng.uniform(18, 28, (n, 5))
    action = np.hstack([rng.uniform(15, 24, (n, 5)), rng.uniform(22, 30, (n, 5))])
    outdoor = rng.uniform(-5, 35, n)
    power = _power(temps, action, outdoor, heating, cooling)
    return temps, temps + 0.1, action, outdoor, np.ones((n, 5)), power


def _log(rng: np.random.Generator, n: int = 300) -> pd.DataFrame:
    """A per-step log whose power follows the model from each step's start temperature."""
    temps = rng.uniform(18, 28, (n + 1, 5))  # row t ends at temps[t + 1], starts at temps[t]
    action = np.hstack([rng.uniform(15, 24, (n, 5)), rng.uniform(22, 30, (n, 5))])
    outdoor = rng.uniform(-5, 35, n)
    frame: dict = {"timestamp": pd.date_range("1991-01-01", periods=n, freq="15min")}
    frame |= {f"zone_temperature_{z}": temps[1:, z - 1] for z in range(1, 6)}
    frame |= {f"heating_setpoint_{z}": action[:, z - 1] for z in range(1, 6)}
    frame |= {f"cooling_setpoint_{z}": action[:, z + 4] for z in range(1, 6)}
    frame |= {f"occupied_{z}": rng.random(n) < 0.5 for z in range(1, 6)}
    frame["outdoor_temperature"] = outdoor
    frame["power_w"] = _power(temps[:-1], action, outdoor)
    return pd.DataFrame(frame)


def test_each_step_starts_from_the_previous_rows_temperature() -> None:
    log = _log(np.random.default_rng(0), 5)
    temps, following, action, outdoor, occupied, power = episode_transitions(log)
    assert temps.shape == following.shape == occupied.shape == (4, 5) and action.shape == (4, 10)
    assert outdoor.shape == power.shape == (4,)
    names = [f"zone_temperature_{z}" for z in range(1, 6)]
    assert np.array_equal(temps[0], log.loc[0, names])
    assert np.array_equal(following[0], log.loc[1, names])
    assert power[0] == log.loc[1, "power_w"]


def test_the_episodes_fit_recovers_their_prices_and_the_history_is_scored_on_them() -> None:
    rng = np.random.default_rng(1)
    logs = {"clue": [_log(rng), _log(rng)]}
    history = _history(rng, 500, 3 * HEATING, COOLING / 10)  # heating dear, cooling cheap
    table = fit_table(history, logs, "clue")
    assert list(table.index) == ["history", "clue"]
    clue = table.loc["clue"]
    assert np.allclose(clue[[f"heat_{z}" for z in range(1, 6)]].to_numpy(float), HEATING)
    assert np.allclose(clue[[f"cool_{z}" for z in range(1, 6)]].to_numpy(float), COOLING)
    assert clue["r2_episode"] == pytest.approx(1.0)
    assert table.loc["history", "heat_1"] == pytest.approx(3 * HEATING[0])
    assert table.loc["history", "r2_episode"] < 0.9
    assert 0 < clue["heat_seen"] <= 100 and 0 < clue["cool_seen"] <= 100
    with pytest.raises(ValueError, match="no logs of 'oracle'"):
        fit_table(history, logs, "oracle")
    deadband = fit_table(history, logs, "clue", "deadband")  # its effort prices come first
    assert deadband.loc["clue", "r2_episode"] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="kind must be one of"):
        fit_table(history, logs, "clue", "watts")


def test_the_command_reads_a_jobs_log_beside_its_history(tmp_path, capsys) -> None:
    import json
    from pathlib import Path

    from leaderboard.power_fit import main

    paper = Path(__file__).resolve().parents[2] / "leaderboard" / "results" / "paper"
    record = sorted(paper.glob("clue__Tucson__jan__s0__*.json"))[0]
    folder = tmp_path / "paper"
    folder.mkdir()
    (folder / record.name).write_text(
        json.dumps({**json.loads(record.read_text()), "label": "clue"})
    )
    with pytest.raises(SystemExit):  # no log yet: the error says to rerun the jobs
        main(["--city", "Tucson", "--period", "jan", "--out", str(tmp_path)])
    assert "rerun the jobs first" in capsys.readouterr().err
    _log(np.random.default_rng(2)).to_csv(
        folder / record.name.replace(".json", ".log.csv.gz"), index=False
    )
    main(["--city", "Tucson", "--period", "jan", "--out", str(tmp_path), "--labels", "clue"])
    out = capsys.readouterr().out
    assert "7-day history before it (seed 0)" in out and "clue (1)" in out
    assert out.splitlines()[-2].startswith("history") and out.splitlines()[-1].startswith("clue")
