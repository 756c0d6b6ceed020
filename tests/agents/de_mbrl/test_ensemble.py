"""The deep ensemble: the paper's variance formula, zero when members agree, growing off-data."""

from __future__ import annotations

import pytest
import torch

from agents.de_mbrl.ensemble import (
    DeepEnsemble,
    EnsembleDynamics,
    TrainingConfig,
    network_inputs,
)
from agents.features import Standardizer


def _identity_standardizer(zones: int = 5, d: int = 8) -> Standardizer:
    return Standardizer(
        torch.zeros(zones, d), torch.ones(zones, d), torch.zeros(zones), torch.ones(zones)
    )


@pytest.mark.parametrize("joint", [False, True], ids=["per-zone", "joint"])
def test_variance_is_the_papers_formula_and_zero_when_members_agree(joint: bool) -> None:
    ensemble = DeepEnsemble(
        members=5, hidden=(4,), zones=1 if joint else 5, inputs=13 if joint else 8, seed=0
    )
    model = EnsembleDynamics(ensemble, _identity_standardizer())
    x = torch.randn(5, 7, 8)
    members = ensemble(network_inputs(x, joint)).reshape(5, 5, 7)  # (M, 5, n)
    mean, var = model.predict_change(x)
    expected = members.square().mean(0) - members.mean(0).square()  # (1/M) Σ μ_m² − μ*²
    torch.testing.assert_close(var, expected, atol=1e-5, rtol=1e-4)
    torch.testing.assert_close(mean, members.mean(0))
    with torch.no_grad():  # every member a copy of the first: the variance vanishes
        for p in (*ensemble.weights, *ensemble.biases):
            p[:] = p[:1].clone()
    _, agree = model.predict_change(x)
    assert float(agree.abs().max()) == 0.0


def test_variance_grows_off_distribution_1d() -> None:
    """y = sin(x) on x ∈ [−1, 1]: members fit the data alike and disagree far outside."""
    torch.manual_seed(0)
    x = torch.rand(1, 256, 1) * 2 - 1
    y = torch.sin(3 * x[..., 0])
    ensemble = DeepEnsemble(members=5, hidden=(32, 32), zones=1, inputs=1, seed=0)
    ensemble.fit(x, y, TrainingConfig(epochs=60, batch_size=64, learning_rate=1e-2), seed=0)
    with torch.no_grad():
        inside = ensemble(torch.linspace(-0.9, 0.9, 50).view(1, 50, 1)).var(0).mean()
        outside = ensemble(torch.linspace(4.0, 6.0, 50).view(1, 50, 1)).var(0).mean()
        fit = (ensemble(x).mean(0) - y).abs().mean()
    assert float(fit) < 0.1
    assert float(outside) > 10 * float(inside)


def test_training_is_seeded() -> None:
    x, y = torch.randn(5, 64, 8), torch.randn(5, 64)
    runs = []
    for _ in range(2):
        e = DeepEnsemble(members=3, hidden=(8,), seed=3)
        e.fit(x, y, TrainingConfig(epochs=2, batch_size=16), seed=3)
        runs.append(e(x))
    torch.testing.assert_close(runs[0], runs[1], rtol=0, atol=0)


def test_joint_inputs_append_the_zone_one_hot() -> None:
    x = torch.arange(5 * 2 * 8, dtype=torch.float32).reshape(5, 2, 8)
    joint = network_inputs(x, True)
    assert joint.shape == (1, 10, 13)
    torch.testing.assert_close(joint[0, 2:4, :8], x[1])  # zone-major rows
    assert joint[0, 3, 8:].tolist() == [0, 1, 0, 0, 0]
