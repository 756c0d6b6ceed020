"""The planning reward: the env's reward on predicted temperatures, with the comfort margin."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from agents.planning.reward import EffortPowerModel, PlanningReward
from envs.reward import LAMBDA_T, REWARD_WEIGHTS

ZERO_POWER = EffortPowerModel(np.zeros(5), np.zeros(5), np.zeros(2))


def _comfort_term(
    margin: float, temperature: float, month: int = 7, kappa: float = 0.0, sigma: float = 0.0
) -> float:
    reward = PlanningReward(ZERO_POWER, "clue", margin, margin_sigmas=kappa).for_decision(
        month, np.ones((1, 5)), torch.device("cpu")
    )
    state = torch.full((1, 5), temperature)
    spread = torch.full((1, 5), sigma)
    return float(reward(0, state, state, torch.full((1, 10), 24.0), spread).sum())


def test_without_margin_the_band_edge_costs_nothing_and_beyond_it_lambda_t() -> None:
    w_occ, _ = REWARD_WEIGHTS["clue"]
    assert _comfort_term(0.0, 26.0) == 0.0
    # 0.5 °C above the summer band in all five zones: −(1 − w)·λ_T·0.5 summed over zones.
    assert _comfort_term(0.0, 26.5) == pytest.approx(-(1 - w_occ) * LAMBDA_T * 0.5)


def test_margin_narrows_the_band_on_both_sides() -> None:
    w_occ, _ = REWARD_WEIGHTS["clue"]
    assert _comfort_term(0.5, 25.5) == 0.0 and _comfort_term(0.5, 23.5) == 0.0
    assert _comfort_term(0.5, 26.0) == pytest.approx(-(1 - w_occ) * LAMBDA_T * 0.5)
    assert _comfort_term(0.5, 23.0) == pytest.approx(-(1 - w_occ) * LAMBDA_T * 0.5)
    assert _comfort_term(0.5, 20.5, month=1) == 0.0 and _comfort_term(0.5, 20.2, month=1) < 0


def test_margin_out_of_range_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match="comfort_margin must be in"):
        PlanningReward(ZERO_POWER, "clue", -0.1)
    with pytest.raises(ValueError, match="comfort_margin must be in"):
        PlanningReward(ZERO_POWER, "clue", 1.5)


def test_the_sigma_margin_narrows_the_band_by_kappa_sigma_more() -> None:
    w_occ, _ = REWARD_WEIGHTS["clue"]
    # summer band [23, 26], margin 0.1, κ = 2, σ = 0.2: the planning band is [23.5, 25.5]
    assert _comfort_term(0.1, 23.5, kappa=2.0, sigma=0.2) == pytest.approx(0.0, abs=1e-6)
    assert _comfort_term(0.1, 23.3, kappa=2.0, sigma=0.2) == pytest.approx(
        -(1 - w_occ) * LAMBDA_T * 0.2, rel=1e-5
    )
    assert _comfort_term(0.1, 25.7, kappa=2.0, sigma=0.2) == pytest.approx(
        -(1 - w_occ) * LAMBDA_T * 0.2, rel=1e-5
    )
    # without σ, or with κ = 0, only the fixed margin
    assert _comfort_term(0.1, 23.2, kappa=2.0, sigma=0.0) == 0.0
    assert _comfort_term(0.1, 23.2, kappa=0.0, sigma=0.5) == 0.0
    with pytest.raises(ValueError, match="margin_sigmas must be in"):
        PlanningReward(ZERO_POWER, "clue", 0.1, margin_sigmas=-1.0)


def test_a_fitted_power_model_predicts_the_power_it_was_fitted_to() -> None:
    rng = np.random.default_rng(0)
    n = 400
    temps = rng.uniform(18, 28, (n, 5))
    action = np.hstack([rng.uniform(15, 24, (n, 5)), rng.uniform(22, 30, (n, 5))])
    outdoor = rng.uniform(-5, 35, n)
    heating, cooling = (
        np.array([900.0, 600, 1200, 700, 1600]),
        np.array([300.0, 150, 60, 200, 1200]),
    )
    regressors = EffortPowerModel.design(temps, action, outdoor)
    power = regressors @ np.concatenate([heating, cooling, [500.0, 40.0, 80.0]])
    model = EffortPowerModel.fit(temps, action, outdoor, power)
    assert np.allclose(model.heating, heating) and np.allclose(model.cooling, cooling)
    assert np.allclose(model.power(temps, action, outdoor), power)
    with pytest.raises(ValueError, match="needs the 3 of a fitted model"):
        ZERO_POWER.power(temps, action, outdoor)
