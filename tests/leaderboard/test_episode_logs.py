"""leaderboard.episode_logs: the logs of one city-period, sweeps only when asked."""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd

from leaderboard.episode_logs import city_period_logs

ROOT = Path(__file__).resolve().parents[2]
SUITE = str(ROOT / "leaderboard" / "suites" / "filter_floor.yaml")


def test_a_sweeps_logs_are_read_when_asked_and_missing_ones_named(tmp_path) -> None:
    folder = tmp_path / "filter_floor"
    folder.mkdir()
    for record in (ROOT / "leaderboard" / "results" / "filter_floor").glob("*Tucson__08-05*.json"):
        shutil.copy(record, folder)
    [swept] = folder.glob("clue__Tucson__08-05+14d__s0__c6b8c4b774.json")
    log = pd.DataFrame({"timestamp": ["1991-08-05 00:15"], "zone_temperature_1": [24.0]})
    log.to_csv(str(swept).replace(".json", ".log.csv.gz"), index=False)
    plain = city_period_logs(SUITE, tmp_path, "Tucson", "08-05:14")
    assert plain.env_id == "CLUE-5Zone-Tucson-v0" and plain.logs == {}
    assert plain.without == {"clue-static", "default-schedule", "banded-schedule"}
    found = city_period_logs(SUITE, tmp_path, "Tucson", "08-05:14", sweeps=True)
    assert list(found.logs) == ["clue min_accuracy=0.9"]
    assert "clue min_accuracy=0.8" in found.without
    only = city_period_logs(SUITE, tmp_path, "Tucson", "08-05:14", ["clue-static"], sweeps=True)
    assert only.logs == {} and only.without == {"clue-static"}
    assert city_period_logs(SUITE, tmp_path, "Tucson", "02-04:14").env_id is None
