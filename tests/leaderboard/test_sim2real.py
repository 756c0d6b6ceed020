"""leaderboard.sim2real and leaderboard.crosscheck on the committed sim2real results: each
EnergyPlus episode beside its RC twin; the January cross-check's figures from the logs."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from leaderboard.aggregate import episode_frame
from leaderboard.crosscheck import PUBLISHED, crosscheck_frame
from leaderboard.sim2real import RC_HISTORY, sim2real_frame, sim2real_markdown

RESULTS = Path(__file__).resolve().parents[2] / "leaderboard" / "results" / "sim2real"


def _records() -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted(RESULTS.glob("*__*.json"))]


def test_each_energyplus_episode_sits_beside_its_rc_twin() -> None:
    records = _records()
    table, unpaired = sim2real_frame(records)
    frame = episode_frame(records)
    on_energyplus = frame["city"].str.endswith("(EnergyPlus)")
    assert len(table) + len(unpaired) == int(on_energyplus.sum()) > 0
    row = table[(table.label == "default-schedule") & (table.period == "jan")].iloc[0]
    rc = frame[(frame.label == "default-schedule") & (frame.city == "Pittsburgh")]
    rc = rc[rc.period == "jan"].iloc[0]
    ep = frame[(frame.label == "default-schedule") & (frame.city == "Pittsburgh (EnergyPlus)")]
    ep = ep[ep.period == "jan"].iloc[0]
    assert (
        row["energy_kwh_rc"] == rc["energy_kwh"]
        and row["energy_kwh_energyplus"] == ep["energy_kwh"]
    )
    assert row["energy_kwh_delta"] == pytest.approx(ep["energy_kwh"] - rc["energy_kwh"])
    text = sim2real_markdown(table, unpaired)
    assert "| Pittsburgh | jan | default-schedule | 0 |" in text


def test_an_rc_history_label_pairs_with_the_plain_label_and_a_lone_one_is_listed() -> None:
    records = _records()
    ep = next(
        r
        for r in records
        if r["label"] == "default-schedule" and "EnergyPlus" in r["job"]["env_id"]
    )
    lone = {**ep, "key": "lone", "label": "nobody"}
    renamed = {**ep, "key": "renamed", "label": "default-schedule" + RC_HISTORY}
    table, unpaired = sim2real_frame([*records, lone, renamed])
    assert "lone" in unpaired and "renamed" not in unpaired
    assert (table.label == "default-schedule" + RC_HISTORY).sum() == 1


def test_the_cross_check_counts_occupied_violating_steps_over_all_steps() -> None:
    frame = crosscheck_frame(RESULTS)
    default = frame[frame.agent == "default-schedule"]
    assert set(default.env) == {"Pittsburgh", "Pittsburgh (EnergyPlus)"}
    for _, row in default.iterrows():
        assert 0 < row["building all-step"] < row["building occupied"] < 1
        zones = [row[f"zone {z} all-step"] for z in range(1, 6)]  # NaN without the job's log
        if not any(map(math.isnan, zones)):
            assert row["building all-step"] == pytest.approx(sum(zones) / 5)
        assert row["theirs kWh"] == PUBLISHED["default-schedule"]["kwh"]
    # the same share of occupied steps as the published pair (0.1035 / 0.258 = 0.401)
    share = default["building all-step"] / default["building occupied"]
    assert share.round(2).tolist() == [0.40, 0.40]
