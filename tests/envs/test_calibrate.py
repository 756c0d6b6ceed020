"""Calibration against EnergyPlus, from the shipped EnergyPlus reference runs (no E+ needed)."""

from __future__ import annotations

import numpy as np
import pytest

from envs.building import load_building
from envs.calibrate import REFERENCE_DIR, Case, case_errors, fit, with_calibration
from envs.replay import replay

pytestmark = pytest.mark.skipif(
    not (REFERENCE_DIR / "Pittsburgh__default.npz").is_file(),
    reason="EnergyPlus reference runs not shipped (run python -m envs.calibrate)",
)


def test_calibration_on_one_case_reduces_the_error():
    base = with_calibration(load_building(), {})
    case = Case(base, "Pittsburgh", "default")
    before = case_errors(base, case)
    values, report = fit(base, [case], max_nfev=2)
    after = case_errors(with_calibration(base, values), case)
    assert report["cost_end"] < report["cost_start"]
    assert after["mae"] < before["mae"]


def test_replay_of_the_default_schedule_matches_the_env():
    """The replay tool and the env run the same physics on the same setpoints."""
    from agents.rule_based import DefaultSchedule
    from envs import FiveZoneEnv

    building = load_building()
    case = Case(building, "Tucson", "default")
    r = replay(
        building, case.weather, case.setpoints.heating, case.setpoints.cooling, solar=case.solar
    )
    env = FiveZoneEnv("Tucson", period=("01-08", 2), forecast_steps=0)
    obs, _ = env.reset(seed=0)
    agent = DefaultSchedule(forecast_steps=0)
    temps = []
    for _ in range(192):
        a, _ = agent.predict(obs)
        obs, *_, info = env.step(a)
        temps.append(info["zone_temperature"].copy())
    # Different warm-up histories (the env warms up on Jan 1-7 only), same dynamics after days.
    np.testing.assert_allclose(
        np.array(temps)[96:], r.zone_temperature[7 * 96 + 96 : 9 * 96], atol=0.05
    )
