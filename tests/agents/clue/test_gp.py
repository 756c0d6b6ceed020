"""Known answers for the GP dynamics model (Eqs. 3–6) and its planning posterior."""

from __future__ import annotations

import gpytorch
import numpy as np
import pytest
import torch

from agents.clue.gp import GPDynamics, KernelHyperparameters, MahalanobisRBFKernel
from agents.clue.posterior import EXACT_ROWS, PlanningPosterior
from agents.features import Standardizer, zone_inputs


def _identity_standardizer() -> Standardizer:
    z = torch.zeros(5, 8, dtype=torch.float64)
    return Standardizer(
        z,
        torch.ones_like(z),
        torch.zeros(5, dtype=torch.float64),
        torch.ones(5, dtype=torch.float64),
    )


def _random_hyper(seed: int) -> KernelHyperparameters:
    torch.manual_seed(seed)
    hyper = KernelHyperparameters(full=True).double()
    with torch.no_grad():
        k = hyper.covar_module.base_kernel
        k.raw_diagonal.copy_(torch.randn_like(k.raw_diagonal) * 0.3 - 1.0)
        k.raw_lower.copy_(torch.randn_like(k.raw_lower) * 0.1)
        hyper.covar_module.outputscale = torch.tensor(
            [0.5, 1.0, 1.5, 2.0, 2.5], dtype=torch.float64
        )
        hyper.likelihood.noise = torch.full((5, 1), 0.05, dtype=torch.float64)
        hyper.mean_module.constant.copy_(torch.linspace(-0.2, 0.2, 5))
    return hyper


def _numpy_posterior(hyper, x, y, xs):
    """Eqs. 3–5 written out in NumPy for one zone at a time."""
    means, variances = [], []
    f = hyper.covar_module.base_kernel.factor.detach().numpy()
    scale = hyper.outputscale.detach().numpy()
    noise = hyper.noise.detach().numpy()
    m0 = hyper.prior_mean().detach().numpy()
    for z in range(5):
        p = f[z] @ f[z].T  # Θ⁻²

        def k(a, b, z=z, p=p):
            d = a[:, None, :] - b[None, :, :]
            return scale[z] * np.exp(-0.5 * np.einsum("ijk,kl,ijl->ij", d, p, d))

        kxx = k(x[z], x[z]) + noise[z] * np.eye(len(x[z]))
        ks = k(xs[z], x[z])
        means.append(m0[z] + ks @ np.linalg.solve(kxx, y[z] - m0[z]))
        variances.append(scale[z] - np.einsum("ij,ji->i", ks, np.linalg.solve(kxx, ks.T)))
    return np.array(means), np.array(variances)


def test_posterior_equals_closed_form_numpy() -> None:
    rng = np.random.default_rng(0)
    x, y, xs = rng.normal(size=(5, 12, 8)), rng.normal(size=(5, 12)), rng.normal(size=(5, 4, 8))
    hyper = _random_hyper(0)
    gp = GPDynamics(torch.as_tensor(x), torch.as_tensor(y), hyper, _identity_standardizer())
    mean, var = gp.predict_exact(torch.as_tensor(xs))
    ref_mean, ref_var = _numpy_posterior(hyper, x, y, xs)
    np.testing.assert_allclose(mean.numpy(), ref_mean, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(var.numpy(), ref_var, rtol=1e-7, atol=1e-10)


def test_full_kernel_with_diagonal_theta_equals_ard_rbf() -> None:
    torch.manual_seed(1)
    ours = MahalanobisRBFKernel(8, full=True).double()
    with torch.no_grad():
        ours.raw_diagonal.copy_(torch.randn(8))
        ours.raw_lower.zero_()
    ard = gpytorch.kernels.RBFKernel(ard_num_dims=8).double()
    ard.lengthscale = 1.0 / torch.nn.functional.softplus(ours.raw_diagonal.detach())
    a, b = torch.randn(7, 8, dtype=torch.float64), torch.randn(5, 8, dtype=torch.float64)
    np.testing.assert_allclose(
        ours(a, b).to_dense().detach().numpy(), ard(a, b).to_dense().detach().numpy(), rtol=1e-10
    )
    # The off-diagonal factor matters: the full kernel then differs from every ARD kernel.
    with torch.no_grad():
        ours.raw_lower.fill_(0.5)
    assert not np.allclose(
        ours(a, b).to_dense().detach().numpy(), ard(a, b).to_dense().detach().numpy()
    )


def _planning_case(seed: int = 0, n: int = 60):
    rng = np.random.default_rng(seed)
    dist = np.column_stack(
        [
            rng.normal(5, 5, n),
            rng.uniform(30, 90, n),
            rng.uniform(0, 8, n),
            rng.uniform(0, 500, n),
            rng.integers(0, 10, (n, 5)),
        ]
    )
    temp = rng.normal(21, 2, (n, 5))
    action = np.column_stack([rng.uniform(15, 22, (n, 5)), rng.uniform(23, 30, (n, 5))])
    x = zone_inputs(torch.as_tensor(dist), torch.as_tensor(temp), torch.as_tensor(action))
    y = (
        0.1 * (torch.as_tensor(action[:, :5]) - torch.as_tensor(temp)).clamp_min(0).T
        + 0.02 * (torch.as_tensor(dist[:, :1]) - torch.as_tensor(temp)).T
    )
    return dist, temp, action, x, y


def test_planning_posterior_first_step_is_exact_and_dtc_with_all_points_is_exact() -> None:
    dist, temp, action, x, y = _planning_case()
    gp = GPDynamics(x, y, _random_hyper(2))
    post = PlanningPosterior(gp, inducing=60, variance_inducing=60, dtype=torch.float64)
    state, act = torch.as_tensor(temp[:9]), torch.as_tensor(action[:9])
    d = torch.as_tensor(dist[0])
    exact_mean, exact_var = gp.predict_exact(zone_inputs(d, state, act))
    mean0, var0 = post.predict(state, act, d, step=0)
    np.testing.assert_allclose(mean0.numpy(), (state + exact_mean.T).numpy(), atol=1e-8)
    np.testing.assert_allclose(var0.numpy(), exact_var.T.numpy(), atol=1e-8)
    # With every training input as an inducing input, DTC is the exact GP.
    mean1, var1 = post.predict(state, act, d, step=1)
    np.testing.assert_allclose(mean1.numpy(), mean0.numpy(), atol=1e-5)
    np.testing.assert_allclose(var1.numpy(), var0.numpy(), atol=1e-5)


def test_variance_grows_away_from_the_data() -> None:
    dist, temp, action, x, y = _planning_case()
    gp = GPDynamics(x, y, _random_hyper(3))
    post = PlanningPosterior(gp, inducing=32, dtype=torch.float64)
    d = torch.as_tensor(dist[0])
    near = post.predict(torch.as_tensor(temp[:1]), torch.as_tensor(action[:1]), d, 0)[1]
    far_temp = torch.full((1, 5), 60.0, dtype=torch.float64)
    far = post.predict(far_temp, torch.as_tensor(action[:1]), d, 0)[1]
    assert (far > near).all()
    np.testing.assert_allclose(
        far.numpy()[0],
        (gp.hyper.outputscale * gp.standardizer.y_std**2).detach().numpy(),
        rtol=1e-6,
    )


def test_kernel_learning_reduces_heldout_error() -> None:
    dist, temp, action, x, y = _planning_case(4)
    gp = GPDynamics(x, y, KernelHyperparameters(full=True))
    history = gp.learn_kernel(60, lr=5e-2, loss="mse", seed=0)
    assert np.mean(history[-10:]) < np.mean(history[:10])
    gp_mll = GPDynamics(x, y, KernelHyperparameters(full=False))
    history = gp_mll.learn_kernel(60, lr=5e-2, loss="mll", seed=0)
    assert history[-1] < history[0]


# 700 points: the exact rows continue the 128-pivot bound in blocks of 256 (three, the last
# one short), so every branch of certified_variance runs
@pytest.mark.parametrize("n", [60, 700])
def test_certified_variance_decides_the_threshold_exactly(n: int) -> None:
    dist, temp, action, x, y = _planning_case(5, n)
    gp = GPDynamics(x, y, _random_hyper(4))
    post = PlanningPosterior(gp, inducing=12, dtype=torch.float64)
    rng = np.random.default_rng(0)
    state = torch.as_tensor(temp[:1] + rng.normal(0, 3, (400, 5)))
    act = torch.as_tensor(np.clip(action[:1] + rng.normal(0, 4, (400, 10)), 15, 30))
    d = torch.as_tensor(dist[0])
    _, exact = post.predict(state, act, d, step=0)
    sigma = exact.sqrt()
    threshold = torch.quantile(sigma, 0.5, dim=0)  # half the rows on each side, per zone
    post.certify = threshold
    _, certified = post.predict(state, act, d, step=0)
    assert torch.equal(certified.sqrt() > threshold, sigma > threshold)
    assert (certified >= exact - 1e-10).all()  # an upper bound where not exact
    flagged = sigma > threshold
    np.testing.assert_allclose(certified[flagged].numpy(), exact[flagged].numpy(), rtol=1e-10)
    # predict makes the kernel rows in blocks of EXACT_ROWS (400 rows: seven, the last short);
    # the same mean and variance as from the whole kernel at once
    assert 400 % EXACT_ROWS and 400 > EXACT_ROWS
    zx = post._mapped(d, state, act)
    k = post._kernel(zx, post.z_aug)
    limit = threshold / post.y_std
    mean, variance = post._certified_step(zx, limit)
    np.testing.assert_allclose(mean, (k * post.alpha.unsqueeze(1)).sum(-1), rtol=1e-12)
    np.testing.assert_allclose(variance, post.certified_variance(k, limit), rtol=1e-12)
