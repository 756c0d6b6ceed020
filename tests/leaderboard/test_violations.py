"""leaderboard.violations: occupied comfort violations by hour of the day and direction."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from leaderboard.violations import hourly_violations, main, violations_by, weekly_context


def _log() -> pd.DataFrame:
    stamps = pd.date_range("1991-07-01 07:00", periods=8, freq="15min")
    frame = {"timestamp": stamps.astype(str), "comfort_low": 23.0, "comfort_high": 26.0}
    for z in range(1, 6):
        frame[f"zone_temperature_{z}"] = np.full(8, 24.0)
        frame[f"occupied_{z}"] = [False] * 4 + [True] * 4  # occupied from 08:00
    log = pd.DataFrame(frame)
    log.loc[0, "zone_temperature_1"] = 20.0  # unoccupied: not counted
    log.loc[4, "zone_temperature_1"] = 22.5  # 08:00, cold
    log.loc[5, "zone_temperature_2"] = 26.5  # 08:15, warm
    log.loc[6, "zone_temperature_3"] = 26.005  # within the tolerance
    return log


def test_counts_per_hour_and_direction() -> None:
    table = hourly_violations(_log())
    assert list(table.index) == [8]  # hours with occupied zone-steps only
    assert table.loc[8].to_dict() == {"occupied": 20, "cold": 1, "warm": 1}


def test_a_finished_job_with_its_log_is_read(tmp_path, capsys) -> None:
    import json
    from pathlib import Path

    paper = Path(__file__).resolve().parents[2] / "leaderboard" / "results" / "paper"
    # a committed CLUE record of any entry, read as the main row's
    records = sorted(paper.glob("clue__Tucson__jan__s0__*.json"))
    folder = tmp_path / "paper"
    folder.mkdir()
    record = json.loads(records[0].read_text())
    (folder / records[0].name).write_text(json.dumps({**record, "label": "clue"}))
    main(["--city", "Tucson", "--period", "jan", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert "default-schedule (1) cold" in out and "no per-step logs for: clue" in out
    log = _log().assign(comfort_low=20.0, comfort_high=23.5)
    log.to_csv(folder / records[0].name.replace(".json", ".log.csv.gz"), index=False)
    main(["--city", "Tucson", "--period", "jan", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert "clue (1) warm" in out and "no per-step logs" not in out


def test_counts_per_week_of_the_period_and_the_weekly_context() -> None:
    stamps = pd.date_range("1991-07-01 05:00", "1991-07-09 09:00", freq="15min")
    frame = {"timestamp": stamps.astype(str), "comfort_low": 23.0, "comfort_high": 26.0}
    for z in range(1, 6):
        frame[f"zone_temperature_{z}"] = np.full(len(stamps), 24.0)
        frame[f"occupied_{z}"] = stamps.hour >= 8
    log = pd.DataFrame(frame)
    day8 = (stamps.day == 8) & (stamps.hour == 8) & (stamps.minute == 0)
    log.loc[day8, "zone_temperature_2"] = 22.0  # day 8 is the second week's first day
    log["outdoor_temperature"] = np.where(stamps.day >= 8, 15.0, 20.0)
    log["decision_fallback"] = stamps.day >= 8
    table = violations_by(log, "week")
    assert list(table.index) == [1, 2]
    assert table.loc[2, "cold"] == 1 and table.loc[1, "cold"] == 0
    context = weekly_context(log)
    assert context["outdoor"].to_dict() == {1: 20.0, 2: 15.0}
    assert context["fallback"].to_dict() == {1: 0.0, 2: 100.0}
    with pytest.raises(ValueError, match="by must be one of"):
        violations_by(log, "month")
