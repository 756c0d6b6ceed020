"""Summary metrics against a hand-computed tiny episode."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest

from clue_gym.metrics import (
    DEFAULT_FLAG_E_STAR,
    Metrics,
    check_tolerance,
    compare,
    compute_metrics,
    metrics_from_dict,
    paper_violation_rate,
)
from envs.rules import STEP_HOURS

AREA = 10.0
PAPER = Path(__file__).resolve().parents[2] / "leaderboard" / "results" / "paper"


def tiny_log(episode: int = 0) -> pd.DataFrame:
    """Four steps, two zones, known violations, occupancy, energy and decision times."""
    return pd.DataFrame(
        {
            "episode": [episode] * 4,
            "step": [0, 1, 2, 3],
            "reward": [-1.0, -2.0, 0.0, -1.0],
            "energy_kwh": [1.0, 2.0, 0.0, 1.0],
            "comfort_violation_1": [0.0, 0.4, 0.0, 1.0],
            "comfort_violation_2": [0.2, 0.0, 0.0, 0.0],
            "occupied_1": [False, True, True, False],
            "occupied_2": [True, True, False, False],
            "decision_ms": [1.0, 2.0, 3.0, 4.0],
            "decision_fallback": [False, True, False, False],
            "clipped_actions": [0, 2, 0, 1],
            "setpoint_conflicts": [0, 0, 1, 0],
        }
    )


def test_hand_computed_episode() -> None:
    m = compute_metrics(tiny_log(), step_hours=STEP_HOURS, floor_area_m2=AREA)
    assert (m.n_episodes, m.n_steps) == (1, 4)
    assert m.cumulative_reward == pytest.approx(-4.0)
    assert m.energy_kwh == pytest.approx(4.0)
    assert m.energy_kwh_per_m2 == pytest.approx(0.4)
    # violating zone-steps (> 0 K): z1 at steps 1, 3; z2 at step 0 -> 3 of 8
    assert m.violation_rate == pytest.approx(3 / 8)
    # occupied zone-steps: z1 steps 1, 2; z2 steps 0, 1 -> 4; violating among them: 2
    assert m.violation_rate_occupied == pytest.approx(2 / 4)
    # the paper's: the violating occupied zone-steps (2) over all zone-steps (8)
    assert m.violation_rate_paper == pytest.approx(2 / 8)
    # K·h: z1 (0.4 + 1.0) * 0.25 = 0.35, z2 0.2 * 0.25 = 0.05
    assert m.discomfort_kh_per_zone == pytest.approx((0.35, 0.05))
    assert m.discomfort_kh == pytest.approx(0.40)
    assert m.discomfort_occupied_kh == pytest.approx((0.4 + 0.2) * 0.25)
    assert m.decision_ms_mean == pytest.approx(2.5)
    assert m.decision_ms_median == pytest.approx(2.5)
    assert m.decision_ms_p95 == pytest.approx(3.85)  # linear interpolation: 1 + 0.95 * 3
    assert m.fallback_rate == pytest.approx(0.25)
    assert m.clipped_actions == 3 and m.setpoint_conflicts == 1
    assert m.tolerance == 0.01  # DEFAULT_TOLERANCE_K


def test_the_paper_metric_reading_fits_its_group_s_public_results() -> None:
    import envs

    # default controller, Pittsburgh January, EnergyPlus: 0.1035 over all steps, 0.258 occupied
    share = envs.FiveZoneEnv("Pittsburgh", period="jan").occupied_share()
    assert share == pytest.approx(0.4019, abs=1e-4)
    assert paper_violation_rate(0.258, share) == pytest.approx(0.1035, abs=5e-4)
    assert 0.1035 / share == pytest.approx(0.258, abs=5e-4)  # rounds to their 0.258
    assert paper_violation_rate(math.nan, 0.0) == 0.0  # never occupied: nothing counts


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, -0.01, "warm", None])
def test_a_tolerance_that_would_hide_violations_is_refused(bad) -> None:
    with pytest.raises(ValueError, match="tolerance must be a"):
        check_tolerance(bad)
    with pytest.raises(ValueError, match="tolerance must be a"):
        compute_metrics(tiny_log(), step_hours=STEP_HOURS, floor_area_m2=AREA, tolerance=bad)
    assert check_tolerance(0) == 0.0 and check_tolerance(0.5) == 0.5


def test_tolerance_changes_rates_not_integrals() -> None:
    m = compute_metrics(tiny_log(), step_hours=STEP_HOURS, floor_area_m2=AREA, tolerance=0.3)
    assert m.violation_rate == pytest.approx(2 / 8)  # 0.4 and 1.0 exceed 0.3, 0.2 does not
    assert m.violation_rate_occupied == pytest.approx(1 / 4)
    assert m.discomfort_kh == pytest.approx(0.40)


def test_episodes_average_extensive_and_pool_rates() -> None:
    log = pd.concat([tiny_log(0), tiny_log(1)], ignore_index=True)
    log.loc[log["episode"] == 1, "energy_kwh"] *= 3  # episode 1 uses 12 kWh
    m = compute_metrics(log, step_hours=STEP_HOURS, floor_area_m2=AREA)
    assert (m.n_episodes, m.n_steps) == (2, 8)
    assert m.energy_kwh == pytest.approx((4.0 + 12.0) / 2)
    assert m.cumulative_reward == pytest.approx(-4.0)
    assert m.discomfort_kh == pytest.approx(0.40)
    assert m.violation_rate_occupied == pytest.approx(0.5)


def test_optional_columns_absent_give_nan() -> None:
    log = tiny_log().drop(columns=["decision_ms", "decision_fallback", "clipped_actions"])
    m = compute_metrics(log, step_hours=STEP_HOURS, floor_area_m2=AREA)
    assert math.isnan(m.decision_ms_mean) and math.isnan(m.fallback_rate)
    assert math.isnan(m.clipped_actions)


def test_the_learning_part_of_the_decision_is_averaged_apart() -> None:
    log = tiny_log().assign(decision_learn_ms=[0.5, 0.5, 1.0, 2.0])
    m = compute_metrics(log, step_hours=STEP_HOURS, floor_area_m2=AREA)
    assert m.learn_ms_mean == pytest.approx(1.0) and m.decision_ms_mean == pytest.approx(2.5)
    assert math.isnan(
        compute_metrics(tiny_log(), step_hours=STEP_HOURS, floor_area_m2=AREA).learn_ms_mean
    )


def test_never_occupied_rate_is_nan() -> None:
    log = tiny_log()
    log[["occupied_1", "occupied_2"]] = False
    m = compute_metrics(log, step_hours=STEP_HOURS, floor_area_m2=AREA)
    assert math.isnan(m.violation_rate_occupied)
    assert m.discomfort_occupied_kh == 0.0


def test_missing_columns_name_the_fix() -> None:
    with pytest.raises(ValueError, match="comfort_violation_<z>"):
        compute_metrics(
            tiny_log().drop(columns=["occupied_2"]), step_hours=0.25, floor_area_m2=AREA
        )
    with pytest.raises(ValueError, match="energy_kwh"):
        compute_metrics(
            tiny_log().drop(columns=["energy_kwh"]), step_hours=0.25, floor_area_m2=AREA
        )


def test_compare_and_round_trip() -> None:
    m = compute_metrics(tiny_log(), step_hours=STEP_HOURS, floor_area_m2=AREA)
    log = tiny_log()
    log["energy_kwh"] *= 2
    log["reward"] -= 1
    log["comfort_violation_2"] = 0.0
    base = compute_metrics(log, step_hours=STEP_HOURS, floor_area_m2=AREA)
    c = compare(m, base)
    assert c.energy_ratio_vs_default == pytest.approx(0.5)
    assert c.discomfort_ratio_vs_default == pytest.approx(0.40 / 0.35)
    assert c.violation_rate_delta_vs_default == pytest.approx(0.5 - 1 / 4)
    assert c.reward_delta_vs_default == pytest.approx(4.0)
    flat = m.to_dict()
    assert flat["discomfort_kh_zone1"] == pytest.approx(0.35)
    assert metrics_from_dict(flat) == m
    assert isinstance(metrics_from_dict({**flat, "fallback_rate": None}), Metrics)


def flag_log() -> pd.DataFrame:
    """``tiny_log`` with one-step predictions, realised temperatures and flags (two zones).

    Errors |predicted − realised|, zone 1: 0.2, 1.0, – (no prediction), 0.5; zone 2: 1.0, 0.1,
    1.0, 0.75. Flags, zone 1: F, T, T (not judged), T; zone 2: T, F, F, T.
    """
    log = tiny_log()
    log["zone_temperature_1"] = [20.0, 21.0, 22.0, 23.0]
    log["zone_temperature_2"] = [20.0, 20.0, 20.0, 20.0]
    log["decision_predicted_temperature_1"] = [20.2, 22.0, math.nan, 23.5]
    log["decision_predicted_temperature_2"] = [21.0, 20.1, 19.0, 20.75]
    log["decision_flagged_1"] = [False, True, True, True]
    log["decision_flagged_2"] = [True, False, False, True]
    return log


def flags(log: pd.DataFrame) -> Metrics:
    return compute_metrics(log, step_hours=STEP_HOURS, floor_area_m2=AREA)


def test_flag_quality_hand_computed() -> None:
    m = flags(flag_log())
    # 7 zone-steps judged; large (> 0.5 strictly; 0.5 itself is not): z1 s1, z2 s0, s2, s3.
    # flagged among them: z1 s1 (hit), z1 s3 (false alarm), z2 s0 (hit), z2 s3 (hit)
    assert (m.flag_n, m.flag_positives, m.flag_count) == (7, 4, 4)
    assert m.flag_e_star == DEFAULT_FLAG_E_STAR == 0.5
    assert m.flag_precision == pytest.approx(3 / 4)
    assert m.flag_recall == pytest.approx(3 / 4)
    assert m.flag_accuracy == pytest.approx(5 / 7)  # 3 hits + z1 s0, z2 s1 rightly unflagged
    assert m.one_step_mae == pytest.approx((0.2 + 1.0 + 0.5 + 1.0 + 0.1 + 1.0 + 0.75) / 7)


def test_flag_quality_uses_the_agents_e_star() -> None:
    log = flag_log()
    log["decision_e_star"] = 0.8  # 0.75 is no longer large
    m = flags(log)
    assert m.flag_e_star == pytest.approx(0.8) and m.flag_positives == 3
    assert m.flag_precision == pytest.approx(2 / 4)
    assert m.flag_recall == pytest.approx(2 / 3)
    assert m.flag_accuracy == pytest.approx(4 / 7)


def test_flag_quality_zero_denominators_are_nan() -> None:
    log = flag_log()
    log[["decision_flagged_1", "decision_flagged_2"]] = False  # no filter: nothing flagged
    m = flags(log)
    assert math.isnan(m.flag_precision) and m.flag_recall == 0.0
    assert m.flag_accuracy == pytest.approx(3 / 7)  # the 3 small errors
    log = flag_log()
    log["decision_e_star"] = 5.0  # no large error
    m = flags(log)
    assert math.isnan(m.flag_recall) and m.flag_precision == 0.0
    assert m.flag_accuracy == pytest.approx(3 / 7)  # the 3 unflagged of 7


def test_flag_quality_reads_flags_as_csv_text() -> None:
    log = flag_log()
    for z in (1, 2):
        log[f"decision_flagged_{z}"] = log[f"decision_flagged_{z}"].map(str).astype(object)
    assert flags(log) == flags(flag_log())


def test_flag_fields_nan_without_predictions() -> None:
    m = flags(tiny_log())
    for name in (
        "flag_e_star",
        "one_step_mae",
        "flag_precision",
        "flag_recall",
        "flag_accuracy",
        "flag_positives",
        "flag_count",
        "flag_n",
    ):
        assert math.isnan(getattr(m, name)), name
    assert m.fallback_reason_rates == () and math.isnan(m.fallback_reason_rate("filter"))
    assert not any(k.startswith("fallback_") and k != "fallback_rate" for k in m.to_dict())


def test_flag_columns_must_match_per_zone() -> None:
    with pytest.raises(
        ValueError,
        match="2 decision_predicted_temperature_<z> columns but 2 "
        "zone_temperature_<z> and 1 decision_flagged_<z>",
    ):
        flags(flag_log().drop(columns=["decision_flagged_2"]))


def test_fallback_reason_rates() -> None:
    from agents.planning.agent import FALLBACK_REASONS

    log = tiny_log()
    log["decision_fallback_reason"] = ["none", "filter", "filter", "error"]
    m = flags(log)
    reasons = [r for r in FALLBACK_REASONS if r != "none"]
    assert [r for r, _ in m.fallback_reason_rates] == reasons  # every reason, in order
    assert m.fallback_reason_rate("filter") == pytest.approx(0.5)
    assert m.fallback_reason_rate("error") == pytest.approx(0.25)
    assert m.fallback_reason_rate("observation") == 0.0
    assert sum(rate for _, rate in m.fallback_reason_rates) + 0.25 == pytest.approx(1.0)
    flat = m.to_dict()
    assert flat["fallback_filter_rate"] == pytest.approx(0.5) and "fallback_none_rate" not in flat
    assert metrics_from_dict(flat).fallback_reason_rates == m.fallback_reason_rates


def test_round_trip_with_flags_and_reasons() -> None:
    log = flag_log()
    log["decision_fallback_reason"] = ["none", "filter", "sensor", "none"]
    m = flags(log)
    assert metrics_from_dict(m.to_dict()) == m


def test_records_written_before_the_flag_fields_still_load() -> None:
    old = {
        k: v
        for k, v in flags(tiny_log()).to_dict().items()
        if not k.startswith(("flag_", "one_step"))
    }
    m = metrics_from_dict(old)
    assert math.isnan(m.flag_accuracy) and math.isnan(m.one_step_mae)
    assert m.fallback_reason_rates == ()
    # a committed paper-suite record (written before these fields existed)
    records = (json.loads(p.read_text()) for p in sorted(PAPER.glob("default-schedule__*.json")))
    record = next(r for r in records if "flag_recall" not in r["metrics"])
    m = metrics_from_dict(record["metrics"])
    assert math.isnan(m.flag_recall) and math.isnan(m.fallback_reason_rate("filter"))
    assert m.n_steps > 0


def test_unknown_metric_keys_are_named() -> None:
    flat = flags(tiny_log()).to_dict()
    with pytest.raises(ValueError, match=r"not metrics of clue_gym.metrics.Metrics: \['bogus'\]"):
        metrics_from_dict({**flat, "bogus": 1.0})


def test_every_printed_table_column_has_a_meaning() -> None:
    """The legend under the tables covers each metric column of the CLI's and the
    leaderboard's tables (a new column without a meaning fails here)."""
    from clue_gym.cli import TABLE_COLUMNS as CLI_COLUMNS
    from clue_gym.cli import format_table
    from clue_gym.metrics import METRIC_MEANINGS, column_legend
    from leaderboard.aggregate import TABLE_COLUMNS as BOARD_COLUMNS

    metrics = [m for m, _, _ in CLI_COLUMNS if m not in ("city", "agent")]
    metrics += [m for m, _, _ in BOARD_COLUMNS]
    assert not [m for m in metrics if m not in METRIC_MEANINGS]
    text = format_table([{"city": "Tucson", "agent": "clue", "energy_kwh": 1.0}])
    assert "columns: energy kWh: HVAC electricity" in " ".join(text.split())
    assert column_legend([("no_such_metric", "x")]) == ""
