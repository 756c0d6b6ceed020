"""Summary metrics against a hand-computed tiny episode."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from clue_gym.metrics import Metrics, compare, compute_metrics, metrics_from_dict
from envs.rules import STEP_HOURS

AREA = 10.0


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
