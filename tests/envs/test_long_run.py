"""The default run's check of long episodes: two years, finite and without drift.

``tests/envs/test_physics.py::test_ten_years_without_drift_or_non_finite_values`` runs ten
years per city under the ``slow`` marker (``pytest -m slow``); this is its fast counterpart.
"""

from __future__ import annotations

import numpy as np
import pytest

from envs.five_zone_env import FiveZoneEnv
from envs.rules import DAYS_PER_YEAR, STEPS_PER_DAY

JANUARY_STEPS = 31 * STEPS_PER_DAY


@pytest.mark.parametrize("city", ["Pittsburgh", "Tucson"])
def test_two_years_without_drift_or_non_finite_values(city: str) -> None:
    env = FiveZoneEnv(city, period=("01-01", 2 * DAYS_PER_YEAR), forecast_steps=0, warmup_days=7)
    env.reset(seed=0)
    action = np.array([20.0] * 5 + [25.0] * 5, dtype=np.float32)
    jan_means = []
    for year in range(2):
        temps = np.empty((DAYS_PER_YEAR * STEPS_PER_DAY, 5))
        for t in range(len(temps)):
            obs, reward, _, _, info = env.step(action)
            temps[t] = info["zone_temperature"]
            if not (np.isfinite(obs).all() and np.isfinite(reward)):
                raise AssertionError(f"non-finite value in year {year}, step {t}")
        jan_means.append(temps[:JANUARY_STEPS].mean())
    # the same January a year later: the state carries no drift (the ten-year test: < 0.1 °C)
    assert abs(jan_means[0] - jan_means[1]) < 0.1
