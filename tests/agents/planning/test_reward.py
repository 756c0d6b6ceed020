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


def _transitions(rng: np.random.Generator, n: int = 600):
    temps = rng.uniform(18, 28, (n, 5))
    following = temps + rng.normal(0, 0.8, (n, 5))
    action = np.hstack([rng.uniform(15, 24, (n, 5)), rng.uniform(22, 30, (n, 5))])
    outdoor = rng.uniform(-5, 35, n)
    occupied = rng.random((n, 5)) < 0.5
    return temps, following, action, outdoor, occupied


def test_the_deadband_model_recovers_its_prices_and_plans_with_the_same_ones() -> None:
    from agents.planning.reward import DEADBAND_TERMS, DeadbandPowerModel

    rng = np.random.default_rng(0)
    data = _transitions(rng)
    zone = rng.uniform(50, 1500, (len(DEADBAND_TERMS), 5))
    base = np.array([800.0, 30.0, 60.0])
    power = DeadbandPowerModel.design(*data) @ np.concatenate([zone.ravel(), base])
    model = DeadbandPowerModel.fit(*data, power)
    np.testing.assert_allclose(model.zone, zone, rtol=1e-6)
    np.testing.assert_allclose(model.base, base, rtol=1e-6)
    np.testing.assert_allclose(model.power(*data), power, rtol=1e-9)
    # the planner's per-zone power, one step at a time, is the same model less its base terms
    temps, following, action, outdoor, occupied = data
    k = 7
    planned = model.zone_power(
        torch.as_tensor(temps[:k]),
        torch.as_tensor(following[:k]),
        torch.as_tensor(action[:k]),
        float(outdoor[0]),
        torch.as_tensor(occupied[0], dtype=torch.float64),
    ).sum(-1)
    same_step = (np.full(k, outdoor[0]), np.broadcast_to(occupied[0], (k, 5)))
    expected = model.power(temps[:k], following[:k], action[:k], *same_step)
    cold, hot = max(18.0 - outdoor[0], 0.0), max(outdoor[0] - 18.0, 0.0)
    np.testing.assert_allclose(planned.numpy(), expected - base @ [1.0, cold, hot], atol=1e-6)


def test_holding_a_zone_costs_its_load_and_floating_costs_nothing() -> None:
    from agents.planning.reward import DEADBAND_TERMS, DeadbandPowerModel

    model = DeadbandPowerModel(np.ones((len(DEADBAND_TERMS), 5)) * 100.0, np.zeros(3))
    occupied = torch.ones(5)

    def cost(start: float, end: float, cooling: float) -> float:
        temps = torch.full((1, 5), start)
        action = torch.cat([torch.full((1, 5), 15.0), torch.full((1, 5), cooling)], 1)
        return float(model.zone_power(temps, torch.full((1, 5), end), action, 32.0, occupied)[0, 0])

    assert cost(23.0, 23.5, 26.0) == 0.0  # inside the deadband: off
    assert cost(24.0, 24.0, 24.0) > 0.0  # held at the cooling setpoint: the load of holding
    assert cost(23.0, 23.0, 23.0) > cost(24.0, 24.0, 24.0)  # a lower setpoint, more load
    # the effort model prices the same two holds at nothing
    effort = EffortPowerModel(np.ones(5), np.ones(5), np.zeros(3))
    hold = torch.full((1, 5), 24.0)
    action = torch.cat([torch.full((1, 5), 15.0), hold], 1)
    assert float(effort.zone_power(hold, hold, action, 32.0, occupied).sum()) == 0.0


def test_either_power_model_is_saved_and_read_back() -> None:
    from agents.planning.reward import (
        DEADBAND_TERMS,
        DeadbandPowerModel,
        power_model_from_state,
        power_model_state,
    )

    deadband = DeadbandPowerModel(np.arange(len(DEADBAND_TERMS) * 5.0).reshape(-1, 5), np.ones(3))
    effort = EffortPowerModel(np.ones(5), np.full(5, 2.0), np.zeros(3))
    for model in (deadband, effort):
        back = power_model_from_state(power_model_state(model))
        assert type(back) is type(model)
        for name, value in model.state_dict().items():
            np.testing.assert_array_equal(back.state_dict()[name], value)
    # a state saved before there were two models is an effort model's
    assert isinstance(power_model_from_state(effort.state_dict()), EffortPowerModel)


def test_an_unknown_power_model_names_the_choices() -> None:
    from agents.planning.mppi import PlannerFields
    from agents.planning.reward import fit_power_model

    with pytest.raises(ValueError, match=r"power_model must be one of \('effort', 'deadband'\)"):
        PlannerFields(power_model="watts")
    with pytest.raises(ValueError, match=r"power_model must be one of"):
        fit_power_model("watts", None)
