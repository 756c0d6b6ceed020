"""``agents.features``: the GP inputs the planning layer, CLUE and DE-MBRL share (Table 1)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from agents.features import (
    FEATURE_NAMES,
    N_FEATURES,
    Standardizer,
    disturbance_horizon,
    transitions,
    zone_inputs,
)
from envs import FORECAST_VARIABLES, N_ZONES, observation_layout

F = 4


def _indexed(n: int = 1) -> np.ndarray:
    """Observations whose every element is its own index (+1000 per row), to read by name."""
    dim = observation_layout(F).dim
    return np.arange(dim, dtype=np.float64)[None, :] + 1000.0 * np.arange(n)[:, None]


def test_disturbance_horizon_is_now_then_the_forecast() -> None:
    layout = observation_layout(F)
    obs = _indexed()[0]
    horizon = disturbance_horizon(obs, F, horizon=F + 1)
    assert horizon.shape == (F + 1, len(FORECAST_VARIABLES))
    for j, var in enumerate(FORECAST_VARIABLES):
        assert horizon[0, j] == layout.index(var)
        for k in range(1, F + 1):
            assert horizon[k, j] == layout.index(f"forecast_{var}_{k}")


def test_a_horizon_beyond_the_forecast_is_refused() -> None:
    with pytest.raises(ValueError, match=r"planning horizon 6 needs forecast_steps >= 5"):
        disturbance_horizon(_indexed()[0], F, horizon=F + 2)


def test_zone_inputs_are_zone_major_with_the_weather_shared() -> None:
    layout = observation_layout(F)
    obs = _indexed(3)
    action = torch.arange(3 * 2 * N_ZONES, dtype=torch.float64).reshape(3, 2 * N_ZONES)
    next_temperature = np.zeros((3, N_ZONES))
    x, _ = transitions(obs, action.numpy(), next_temperature, F)
    assert x.shape == (N_ZONES, 3, N_FEATURES) == (5, 3, len(FEATURE_NAMES))
    for z in range(N_ZONES):
        for row in range(3):
            weather = [obs[row, layout.index(v)] for v in FEATURE_NAMES[:4]]
            assert x[z, row, :4].tolist() == weather
            assert x[z, row, 4] == obs[row, layout.index(f"occupancy_{z + 1}")]
            assert x[z, row, 5] == obs[row, layout.index(f"zone_temperature_{z + 1}")]
            assert x[z, row, 6] == action[row, z]
            assert x[z, row, 7] == action[row, N_ZONES + z]
    # one (9,) disturbance broadcasts over a batch of states
    one = zone_inputs(torch.zeros(9), torch.zeros(7, N_ZONES), torch.zeros(7, 2 * N_ZONES))
    assert one.shape == (N_ZONES, 7, N_FEATURES)


def test_targets_are_the_change_or_the_next_temperature() -> None:
    layout = observation_layout(F)
    obs = _indexed(2)
    now = layout.get(obs, "zone_temperature")
    nxt = now + np.arange(N_ZONES)
    action = np.full((2, 2 * N_ZONES), 21.0)
    _, change = transitions(obs, action, nxt, F, target="change")
    _, absolute = transitions(obs, action, nxt, F, target="next")
    assert change.shape == absolute.shape == (N_ZONES, 2)
    assert torch.equal(change, torch.arange(N_ZONES, dtype=torch.float64)[:, None].expand(-1, 2))
    assert torch.equal(absolute, torch.as_tensor(nxt.T))
    with pytest.raises(ValueError, match=r"target must be one of \('change', 'next'\)"):
        transitions(obs, action, nxt, F, target="delta")


def test_standardizer_keeps_constant_columns_finite_and_round_trips() -> None:
    gen = torch.Generator().manual_seed(0)
    x = torch.randn(N_ZONES, 50, N_FEATURES, generator=gen, dtype=torch.float64)
    x[..., 2] = 3.0  # a constant input (e.g. no wind)
    y = torch.randn(N_ZONES, 50, generator=gen, dtype=torch.float64)
    s = Standardizer.fit(x, y)
    z = s.inputs(x)
    assert torch.all(s.x_std[:, 2] == 1.0) and torch.all(z[..., 2] == 0.0)
    assert torch.allclose(
        z[..., [0, 1, 3]].mean(dim=1), torch.zeros(N_ZONES, 3, dtype=torch.float64), atol=1e-12
    )
    assert torch.allclose(s.targets(y).std(dim=1), torch.ones(N_ZONES, dtype=torch.float64))
    again = Standardizer.from_state_dict(s.state_dict())
    restored, saved = again.state_dict(), s.state_dict()
    assert restored.keys() == saved.keys()
    assert all(torch.equal(restored[k], saved[k]) for k in saved)
