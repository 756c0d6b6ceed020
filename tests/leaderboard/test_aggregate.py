"""Aggregation of hand-made job records gives the hand-computed tables."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

import envs
from clue_gym.registration import CITY_OF_ID
from leaderboard.aggregate import (
    MixedWorldsError,
    aggregate,
    cell,
    episode_frame,
    write_tables,
)
from leaderboard.jobs import read_record
from leaderboard.report import table_frame


def record(
    label: str,
    agent: str,
    seed: int,
    reward: float,
    viol: float,
    kwh: float,
    ratio: float,
    fallback: float = math.nan,
    status: str = "ok",
    env_id: str = "CLUE-5Zone-Pittsburgh-v0",
) -> dict:
    return {
        "format": "clue-gym/leaderboard-job/1",
        "key": f"{label}-{env_id}-{seed}",
        "label": label,
        "status": status,
        "error": None if status == "ok" else "boom",
        "job": {"kind": "episode", "agent": agent, "env_id": env_id, "period": "jan", "seed": seed},
        "world": envs.world_fingerprint(CITY_OF_ID[env_id]).to_dict(),
        "metrics": {
            "cumulative_reward": reward,
            "violation_rate_occupied": viol,
            "violation_rate": viol / 2,
            "discomfort_kh": 10.0 * seed,
            "energy_kwh": kwh,
            "decision_ms_mean": 50.0 + seed,
            "fallback_rate": fallback,
        },
        "comparison": {"energy_ratio_vs_default": ratio},
    }


RECORDS = [
    record("clue", "clue", 0, -10.0, 0.10, 100.0, 0.8, fallback=0.2),
    record("clue", "clue", 1, -20.0, 0.30, 120.0, 1.0, fallback=0.4),
    record("default-schedule", "default-schedule", 0, -30.0, 0.5, 125.0, 1.0),
    record("clue", "clue", 2, -99.0, 0.9, 999.0, 9.0, status="failed"),
    record("clue", "clue", 0, -5.0, 0.0, 80.0, 0.9, env_id="CLUE-5Zone-Tucson-v0"),
]


def test_aggregate_is_mean_and_population_std_over_seeds() -> None:
    table = aggregate(episode_frame(RECORDS)).set_index(["city", "label"])
    clue = table.loc[("Pittsburgh", "clue")]
    assert clue["n_seeds"] == 2  # the failed seed is left out
    assert clue["cumulative_reward_mean"] == pytest.approx(-15.0)
    assert clue["cumulative_reward_std"] == pytest.approx(5.0)  # ddof=0
    assert clue["violation_rate_occupied_mean"] == pytest.approx(0.2)
    assert clue["violation_rate_mean"] == pytest.approx(0.1)
    assert clue["energy_kwh_mean"] == pytest.approx(110.0)
    assert clue["energy_kwh_std"] == pytest.approx(10.0)
    assert clue["energy_ratio_vs_default_mean"] == pytest.approx(0.9)
    assert clue["discomfort_kh_mean"] == pytest.approx(5.0)
    assert clue["fallback_rate_mean"] == pytest.approx(0.3)
    assert table.loc[("Tucson", "clue")]["energy_kwh_mean"] == pytest.approx(80.0)
    assert list(table.index) == [
        ("Pittsburgh", "clue"),
        ("Pittsburgh", "default-schedule"),
        ("Tucson", "clue"),
    ]  # the records' order


def test_markdown_and_csv(tmp_path: Path) -> None:
    table, text, paths = write_tables(RECORDS, tmp_path, "t")
    assert "## Pittsburgh, jan" in text and "## Tucson, jan" in text
    row = next(line for line in text.splitlines() if line.startswith("| clue | 2 |"))
    assert row == (
        "| clue | 2 | -15.0 ± 5.0 | 20.0 ± 10.0 | 8.0 ± 4.0 | 10.0 ± 5.0 | 5.0 ± 5.0 "
        "| 110.0 ± 10.0 | 0.900 ± 0.100 | 50.5 ± 0.5 | 30.0 ± 10.0 |"
    )
    one = next(line for line in text.splitlines() if line.startswith("| default-schedule"))
    assert one == (
        "| default-schedule | 1 | -30.0 | 50.0 | 20.1 | 25.0 | 0.0 | 125.0 | 1.000 | 50.0 | – |"
    )  # viol. paper: 50 % of occupied zone-steps x January's occupied share 0.402
    assert "Failed jobs" in text and "boom" in text
    csv = pd.read_csv(paths["csv"])
    assert csv.loc[0, "cumulative_reward_std"] == pytest.approx(5.0)


def flag_record(label: str, seed: int, precision: float, recall: float, **more: float) -> dict:
    base = record(label, label, seed, -10.0, 0.1, 100.0, 0.9, fallback=0.1)
    base["key"] += "-flags"
    base["metrics"].update(
        flag_precision=precision,
        flag_recall=recall,
        flag_accuracy=0.9,
        one_step_mae=0.25 + 0.1 * seed,
        flag_e_star=0.5,
        flag_positives=10.0,
        flag_count=4.0,
        flag_n=480.0,
        **more,
    )
    return base


def test_flag_quality_and_fallback_reason_tables(tmp_path: Path) -> None:
    records = [
        flag_record("clue", 0, 0.5, 0.2, fallback_filter_rate=0.1, fallback_error_rate=0.0),
        flag_record("clue", 1, 1.0, 0.4, fallback_filter_rate=0.3, fallback_error_rate=0.0),
        flag_record("clue-no-cb", 0, math.nan, 0.0, fallback_filter_rate=0.0),
        record("default-schedule", "default-schedule", 0, -30.0, 0.5, 125.0, 1.0),
    ]
    _, text, _ = write_tables(records, tmp_path, "t")
    flag_table = text.split("## Flag quality\n")[1].split("## Fallback reasons\n")[0]
    lines = [line for line in flag_table.splitlines() if line.startswith("|")]
    assert lines == [
        "| agent | city | period | seeds | precision | recall | accuracy | one-step MAE °C "
        "| e* °C | errors > e* | flagged | zone-steps |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        "| clue | Pittsburgh | jan | 2 | 0.750 ± 0.250 | 0.300 ± 0.100 | 0.900 ± 0.000 "
        "| 0.300 ± 0.050 | 0.500 ± 0.000 | 10.0 ± 0.0 | 4.0 ± 0.0 | 480.0 ± 0.0 |",
        "| clue-no-cb | Pittsburgh | jan | 1 | – | 0.000 | 0.900 | 0.250 | 0.500 | 10.0 "
        "| 4.0 | 480.0 |",
    ]  # the schedule reports no predictions: no row
    reasons = text.split("## Fallback reasons\n")[1]
    lines = [line for line in reasons.splitlines() if line.startswith("|")]
    assert lines[0] == "| agent | city | period | seeds | fallback % | filter % | error % |"
    assert lines[2:] == [
        "| clue | Pittsburgh | jan | 2 | 10.0 ± 0.0 | 20.0 ± 10.0 | 0.0 ± 0.0 |",
        "| clue-no-cb | Pittsburgh | jan | 1 | 10.0 | 0.0 | – |",
    ]


def test_records_without_flags_get_no_flag_tables(tmp_path: Path) -> None:
    _, text, _ = write_tables(RECORDS, tmp_path, "t")
    assert "## Flag quality" not in text and "## Fallback reasons" not in text
    paper = Path(__file__).resolve().parents[2] / "leaderboard" / "results" / "paper"
    records = [r for p in sorted(paper.glob("*.json")) if (r := read_record(p)) is not None]
    # the records written before the flag fields (issue #15's)
    old = [r for r in records if "flag_n" not in (r.get("metrics") or {})]
    assert len(old) >= 24
    _, text, _ = write_tables(old, tmp_path, "paper")
    assert "## Pittsburgh, jan" in text and "## Flag quality" not in text


def test_tables_name_their_world(tmp_path: Path) -> None:
    table, text, paths = write_tables(RECORDS, tmp_path, "t")
    for city in ("Pittsburgh", "Tucson"):
        world = envs.world_fingerprint(city)
        assert f"## {city}, jan\n\nWorld: {world.label} (sha256 `{world.digest}`)\n" in text
        assert set(table.loc[table["city"] == city, "world"]) == {world.label}
    csv = pd.read_csv(paths["csv"])
    assert list(csv["world_digest"]) == list(table["world_digest"])


def test_aggregation_refuses_two_worlds(tmp_path: Path) -> None:
    pittsburgh = envs.world_fingerprint("Pittsburgh").to_dict()
    other_weather = {**pittsburgh, "weather_sha256": "0" * 64, "digest": "1" * 64}
    other_label = {**other_weather, "label": "world v1 · 11111111"}
    mixed = [*RECORDS[:2], {**RECORDS[2], "world": other_label}]
    with pytest.raises(MixedWorldsError) as caught:
        write_tables(mixed, tmp_path, "t")
    message = str(caught.value)
    assert "results of two worlds in one table" in message and "\n" not in message
    assert "world v1 · 11111111" in message and pittsburgh["label"] in message
    assert "rerun the stale jobs" in message and not (tmp_path / "leaderboard.md").exists()
    # another building, even for another city, is another world as well
    tucson = {**RECORDS[4]["world"], "building_sha256": "2" * 64, "digest": "3" * 64}
    with pytest.raises(MixedWorldsError, match="two worlds"):
        episode_frame([RECORDS[0], {**RECORDS[4], "world": tucson}])
    unstamped = {k: v for k, v in RECORDS[0].items() if k != "world"}
    with pytest.raises(MixedWorldsError, match="records no world fingerprint.*stamp_world"):
        episode_frame([unstamped, RECORDS[1]])


def test_cell_formats() -> None:
    assert cell(0.1234, 0.01, 3, "pct") == "12.3 ± 1.0"
    assert cell(1.5, 0.25, 1, "ratio") == "1.500"
    assert cell(math.nan, math.nan, 2, "num") == "–"


def test_table2_and_table3_frames() -> None:
    def table_record(kind: str, seed: int, rows: list[dict]) -> dict:
        return {
            "key": f"{kind}{seed}",
            "label": kind,
            "status": "ok",
            "table": rows,
            "world": envs.world_fingerprint("NewYork").to_dict(),
            "job": {
                "kind": kind,
                "agent": "",
                "env_id": "CLUE-5Zone-NewYork-v0",
                "period": "jan",
                "seed": seed,
            },
        }

    records = [
        table_record(
            "uncertainty",
            s,
            [
                {
                    "model": "DE",
                    "mae": 0.2 + 0.2 * s,
                    "accuracy": 0.9,
                    "precision": 0.5,
                    "recall": 0.1,
                },
                {
                    "model": "GP-M",
                    "mae": 0.1,
                    "accuracy": 0.8 + 0.1 * s,
                    "precision": 0.6,
                    "recall": 0.7,
                },
            ],
        )
        for s in (0, 1)
    ]
    table = table_frame(records, "uncertainty").set_index("model")
    assert table.loc["DE", "mae_mean"] == pytest.approx(0.3)
    assert table.loc["DE", "mae_std"] == pytest.approx(0.1)
    assert table.loc["GP-M", "accuracy_mean"] == pytest.approx(0.85)
    assert table.loc["GP-M", "n_seeds"] == 2 and table.loc["DE", "city"] == "NewYork"
    threshold = [
        table_record(
            "threshold",
            0,
            [{"e_star": 0.5, "epsilon": 0.2, "accuracy": 0.9, "precision": 0.8, "recall": 0.4}],
        )
    ]
    assert table_frame(threshold, "threshold")["epsilon_mean"].tolist() == [0.2]


def test_records_before_the_paper_metric_get_it_exactly_from_the_occupied_rate() -> None:
    frame = episode_frame(RECORDS)
    share = envs.FiveZoneEnv("Pittsburgh", period="jan").occupied_share()
    assert frame["violation_rate_paper"].tolist() == pytest.approx(
        [0.10 * share, 0.30 * share, 0.5 * share, 0.0]  # Tucson's record: 0 violations
    )
    measured = record("clue", "clue", 2, -10.0, 0.2, 100.0, 0.8)
    measured["metrics"]["violation_rate_paper"] = 0.07  # a record that measured it keeps it
    assert episode_frame([measured])["violation_rate_paper"].tolist() == [0.07]
