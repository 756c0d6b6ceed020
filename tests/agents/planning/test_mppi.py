"""The shared MPPI planner on problems with known answers."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from agents.planning.mppi import MPPIConfig, MPPIPlanner


class Linear1D:
    """x' = a x + b u with a known uncertainty σ(u) = |u − 5| / 10 (zero at u = 5)."""

    def __init__(self, a: float = 0.8, b: float = 0.2) -> None:
        self.a, self.b = a, b

    def predict(self, state, action, disturbance, step):
        mean = self.a * state + self.b * action
        var = ((action - 5.0) / 10.0) ** 2
        return mean, var


def _reward(target: float):
    def reward(step, state, next_state, action, sigma):
        return -((next_state - target) ** 2)

    return reward


def test_drives_a_linear_system_to_the_optimal_setpoint() -> None:
    planner = MPPIPlanner(
        MPPIConfig(
            samples=400, horizon=10, temperature=0.05, noise_std=2.0, uncertainty_weight=0.0
        ),
        np.array([0.0]),
        np.array([10.0]),
    )
    model, x = Linear1D(), np.array([0.0])
    nominal = planner.initial_nominal(np.array([0.0]))
    gen = torch.Generator().manual_seed(0)
    actions = []
    for _ in range(40):
        plan = planner.plan(model, x, np.zeros((10, 1)), _reward(7.0), None, nominal, gen)
        nominal = plan.next_nominal
        x = model.a * x + model.b * plan.action
        actions.append(float(plan.action[0]))
    assert abs(float(x[0]) - 7.0) < 0.15
    assert abs(np.mean(actions[-10:]) - 7.0) < 0.3  # steady state: x = u


def test_filter_drops_exactly_the_sequences_above_epsilon() -> None:
    planner = MPPIPlanner(
        MPPIConfig(samples=300, horizon=3, noise_std=3.0), np.array([0.0]), np.array([10.0])
    )
    nominal = planner.initial_nominal(np.array([5.0]))
    plan = planner.plan(
        Linear1D(),
        np.array([0.0]),
        np.zeros((3, 1)),
        _reward(7.0),
        0.1,
        nominal,
        torch.Generator().manual_seed(1),
    )
    expected = int((plan.first_sigma[:, 0] <= 0.1).sum())
    assert 0 < expected < 300 and plan.kept[0] == expected and not plan.fallback[0]
    # The chosen first action is a weighted mean of kept first actions: within σ ≤ 0.1.
    assert abs(float(plan.action[0]) - 5.0) <= 1.0 + 1e-5


def test_falls_back_when_every_sequence_is_too_uncertain() -> None:
    planner = MPPIPlanner(
        MPPIConfig(samples=100, horizon=3, noise_std=3.0), np.array([0.0]), np.array([10.0])
    )
    nominal = planner.initial_nominal(np.array([9.0]))
    plan = planner.plan(
        Linear1D(),
        np.array([0.0]),
        np.zeros((3, 1)),
        _reward(7.0),
        1e-9,
        nominal,
        torch.Generator().manual_seed(2),
    )
    assert plan.fallback[0] and plan.kept[0] == 0
    np.testing.assert_allclose(plan.action, [9.0])  # the nominal, unchanged


class TwoZones:
    """Two independent 1-D systems; zone 1 is only certain near u = 5."""

    def predict(self, state, action, disturbance, step):
        mean = 0.8 * state + 0.2 * action
        var = torch.stack(
            [torch.zeros_like(action[:, 0]), ((action[:, 1] - 5.0) / 10.0) ** 2], dim=-1
        )
        return mean, var


def test_groups_filter_and_fall_back_independently() -> None:
    planner = MPPIPlanner(
        MPPIConfig(samples=200, horizon=3, noise_std=3.0),
        np.zeros(2),
        np.full(2, 10.0),
        groups=np.array([0, 1]),
        state_groups=np.array([0, 1]),
    )

    def reward(step, state, next_state, action, sigma):
        return -((next_state - 7.0) ** 2)

    plan = planner.plan(
        TwoZones(),
        np.zeros(2),
        np.zeros((3, 1)),
        reward,
        1e-9,
        planner.initial_nominal(np.array([5.0, 8.0])),
        torch.Generator().manual_seed(3),
    )
    assert not plan.fallback[0] and plan.fallback[1]
    assert plan.kept[0] == 200 and plan.kept[1] == 0
    assert plan.action[1] == pytest.approx(8.0)


def test_actions_respect_bounds_and_heating_below_cooling() -> None:
    planner = MPPIPlanner(
        MPPIConfig(samples=500, horizon=4, noise_std=10.0),
        np.array([15.0, 15.0]),
        np.array([30.0, 30.0]),
        conflict_pairs=np.array([[0, 1]]),
    )
    actions, _ = planner._sample(
        torch.tensor(planner.initial_nominal(np.array([22.0, 23.0]))),
        torch.Generator().manual_seed(4),
    )
    assert (actions >= 15).all() and (actions <= 30).all()
    assert (actions[..., 0] <= actions[..., 1]).all()


class CoolingDownZone:
    """An ideal thermostat in a zone that loses 0.5 K a step: x' = clip(x − 0.5, h, c)."""

    def predict(self, state, action, disturbance, step):
        mean = torch.minimum(torch.maximum(state - 0.5, action[:, :1]), action[:, 1:])
        return mean, torch.zeros_like(mean)


def _cold_penalty(step, state, next_state, action, sigma):
    """Below 23 °C costs 1 per K; heating effort 0.01 per K (the planning reward's shape)."""
    return -(23.0 - next_state).clamp_min(0.0) - 0.01 * (action[:, :1] - state).clamp_min(0.0)


def test_band_sample_holds_the_band_on_occupied_steps_only() -> None:
    planner = MPPIPlanner(
        MPPIConfig(horizon=4),
        np.full(2, 15.0),
        np.full(2, 30.0),
        conflict_pairs=np.array([[0, 1]]),
    )
    nominal = planner.initial_nominal(np.array([16.0, 28.0]))
    occupied = np.array([False, True, True, False])
    held = planner.band_sample(nominal, occupied, 23.1, 25.9)
    np.testing.assert_allclose(held[:, 0], [16.0, 23.1, 23.1, 16.0])
    np.testing.assert_allclose(held[:, 1], [28.0, 25.9, 25.9, 28.0])
    np.testing.assert_array_equal(nominal[:, 0], 16.0)  # the nominal is left as it was


@pytest.mark.parametrize("with_band_sample", [False, True])
def test_band_sample_reaches_a_setpoint_random_samples_miss(with_band_sample: bool) -> None:
    """A heating setpoint at 16 °C while the zone cools towards the band's 23 °C: 4.7 noise
    σ away, so no random sample heats in time and the plan lets the zone go cold; with the
    band sample the first action holds the band."""
    planner = MPPIPlanner(
        MPPIConfig(samples=1000, horizon=6, noise_std=1.5, uncertainty_weight=0.0),
        np.full(2, 15.0),
        np.full(2, 30.0),
        conflict_pairs=np.array([[0, 1]]),
    )
    nominal = planner.initial_nominal(np.array([16.0, 28.0]))
    candidate = planner.band_sample(nominal, np.ones(6, bool), 23.1, 25.9)
    plan = planner.plan(
        CoolingDownZone(),
        np.array([23.3]),
        np.zeros((6, 1)),
        _cold_penalty,
        None,
        nominal,
        torch.Generator().manual_seed(5),
        candidate if with_band_sample else None,
    )
    if with_band_sample:
        assert plan.action[0] == pytest.approx(23.1, abs=0.05)
    else:
        assert plan.action[0] < 22.8  # the next state, x − 0.5 = 22.8, is below the band
