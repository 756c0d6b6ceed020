"""The filter's one-step error model and how the planning posterior uses it."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from agents.clue.agent import CLUEAgent, CLUEConfig
from agents.clue.error_model import ERROR_FEATURES, OneStepErrorModel, error_features
from agents.data import collect


def test_fit_recovers_a_log_linear_error_scale() -> None:
    g = torch.Generator().manual_seed(0)
    n = 4000
    temperature = 20 + 4 * torch.rand(5, n, generator=g, dtype=torch.float64)
    heating = 15 + 10 * torch.rand(5, n, generator=g, dtype=torch.float64)
    cooling = heating + 3
    previous = torch.rand(5, n, generator=g, dtype=torch.float64)
    phi = error_features(temperature, heating, cooling, previous)
    assert phi.shape == (5, n, len(ERROR_FEATURES))
    w = torch.tensor([-3.0, 0.5, 0.3, 0.4], dtype=torch.float64).expand(5, -1)
    scale = torch.exp(0.5 * (phi * w[:, None]).sum(-1))
    errors = (scale * torch.randn(5, n, generator=g, dtype=torch.float64)).abs()
    fitted = OneStepErrorModel.fit(phi, errors)
    # log e² of a Gaussian is log σ² + E[log χ²₁] (= −1.27): only the bias shifts (and the
    # 1e-4 floor of the fit lifts it a little)
    np.testing.assert_allclose(fitted.weights[:, 1:], w[:, 1:], atol=0.1)
    np.testing.assert_allclose(fitted.weights[:, 0], -3.0 - 1.27, atol=0.25)
    cross = OneStepErrorModel.cross_fitted(phi, errors, block=500)
    assert cross.shape == (5, n) and torch.all(cross > 0)


@pytest.fixture(scope="module")
def agent():
    data = collect("Pittsburgh", days=2, before="apr", seed=0)
    config = CLUEConfig(days=2, finetune_iterations=5, samples=64, horizon=4, inducing=16)
    return CLUEAgent.from_dataset(data, config)


def test_first_step_sigma_adds_the_error_variance_and_filter_decisions_stay_exact(agent) -> None:
    post = agent.posterior
    g = torch.Generator().manual_seed(1)
    state = 18 + 6 * torch.rand(300, 5, generator=g)
    action = 15 + 15 * torch.rand(300, 10, generator=g)
    disturbance = torch.cat([agent.gp.x_raw[0, 40, :4], agent.gp.x_raw[:, 40, 4]]).float()
    _, certified = post.predict(state, action, disturbance, 0)
    extra = agent._error_variance(state, action).T
    certify, post.certify = post.certify, None
    try:
        _, exact = post.predict(state, action, disturbance, 0)  # exact variance, every row
        post.first_step_noise = None
        _, latent = post.predict(state, action, disturbance, 0)
    finally:
        post.certify, post.first_step_noise = certify, agent._error_variance
    np.testing.assert_allclose(exact, latent + extra, rtol=1e-4, atol=1e-6)
    eps = torch.as_tensor(agent.epsilon, dtype=torch.float32)
    flag_exact, flag_certified = exact.sqrt() > eps, certified.sqrt() > eps
    assert torch.equal(flag_exact, flag_certified)
    assert 0 < flag_exact.float().mean() < 1  # the test exercises both outcomes


def test_a_large_last_error_flags_every_sample(agent) -> None:
    obs = collect("Pittsburgh", days=1, before="apr", seed=1).observations[50]
    agent.start_episode()
    _, calm, _ = agent._decide(obs, None, np.zeros(5, bool))
    assert calm["fallback_zones"] < 5
    agent._previous_error = torch.full((5,), 3.0, dtype=torch.float64)
    _, record, _ = agent._decide(obs, None, np.zeros(5, bool))
    assert record["fallback_zones"] == 5 and record["fallback_reason"] == "filter"
