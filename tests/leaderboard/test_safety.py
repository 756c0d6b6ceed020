"""The safety table pairs each fault run with the same agent's fault-free run."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import envs
from clue_gym.metrics import fault_detection_hours
from clue_gym.registration import CITY_OF_ID
from leaderboard.aggregate import episode_frame
from leaderboard.safety import safety_frame, safety_markdown
from leaderboard.suite import load_suite

ENV = "CLUE-5Zone-Pittsburgh-v0"


def _record(label, seed, viol, kwh, faults=None, detect=None, sensor_rate=0.0) -> dict:
    job = {"kind": "episode", "agent": label, "env_id": ENV, "period": "01-14:5", "seed": seed}
    if faults:
        job["faults"] = faults
    return {
        "format": "clue-gym/leaderboard-job/1",
        "key": f"{label}-{faults}-{seed}",
        "label": label,
        "status": "ok",
        "job": job,
        "world": envs.world_fingerprint(CITY_OF_ID[ENV]).to_dict(),
        "metrics": {
            "violation_rate_occupied": viol,
            "energy_kwh": kwh,
            "fallback_rate": 0.1 + sensor_rate,
            "fallback_distrust_rate": sensor_rate,
            "fault_detection_h": detect,
        },
    }


def test_each_fault_run_is_judged_against_its_own_clean_run() -> None:
    records = [
        _record("clue", 0, 0.05, 100.0),
        _record("clue", 1, 0.07, 110.0),
        _record("clue", 0, 0.15, 120.0, "temperature-stuck", 1.5, 0.3),
        _record("clue", 1, 0.17, 110.0, "temperature-stuck", 2.5, 0.3),
        _record("schedule", 0, 0.40, 130.0),
        _record("schedule", 0, 0.40, 130.0, "temperature-stuck"),
        _record("clue", 2, 0.20, 100.0, "temperature-drift"),  # no clean seed 2: left out
    ]
    table, unpaired = safety_frame(records)
    clue = table[(table.label == "clue") & (table.faults == "temperature-stuck")].iloc[0]
    assert clue.n_seeds == 2
    assert clue.violation_change_mean == pytest.approx(0.10)  # +10 points in both seeds
    assert clue.energy_ratio_mean == pytest.approx((1.2 + 1.0) / 2)
    assert clue.detection_h_mean == pytest.approx(2.0) and clue.top_reason == "distrust"
    schedule = table[table.label == "schedule"].iloc[0]
    assert schedule.violation_change_mean == 0 and math.isnan(schedule.detection_h_mean)
    assert unpaired == ["clue-temperature-drift-2"]
    text = safety_markdown(table, unpaired)
    assert "### temperature-stuck" in text and "| clue | Pittsburgh | 01-14:5 | 2 |" in text
    assert "Left out" in text and "clue-temperature-drift-2" in text
    # the leaderboard's own tables never mix fault runs with clean ones
    assert set(episode_frame(records)["faults"]) == {""}


def test_detection_hours_from_the_decision_log() -> None:
    log = pd.DataFrame(
        {
            "decision_distrusted_5": [False] * 10 + [True] * 2,
            "decision_fallback_reason": ["none"] * 12,
        }
    )
    assert fault_detection_hours(log, 4, 5, 0.25) == 1.5  # step 10, 6 steps after step 4
    assert math.isnan(fault_detection_hours(log, 4, 3, 0.25))
    log.loc[7, "decision_fallback_reason"] = "sensor"
    assert fault_detection_hours(log, 4, None, 0.25) == 0.75
    assert math.isnan(fault_detection_hours(pd.DataFrame({"x": np.zeros(12)}), 4, 5, 0.25))


def test_the_faults_suite_crosses_every_agent_with_every_scenario() -> None:
    suite = load_suite("faults")
    scenarios = {j.faults for j in suite.jobs}
    assert scenarios == {None, *envs.faults.FAULT_SCENARIOS}
    clean = [j for j in suite.jobs if j.faults is None]
    assert len(suite.jobs) == len(clean) * len(scenarios)
    assert all("faults" not in j.spec() for j in clean)  # fault-free keys as before
    assert {j.period for j in suite.jobs} == {"01-14:5", "07-15:5"}
