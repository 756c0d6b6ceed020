"""The GP dynamics model: five zones as one batched exact GP (paper Eqs. 3–6) in GPyTorch.

* Kernel (Eq. 3): ``k(x, x') = θ_scale · exp(−½ (x − x')ᵀ Θ⁻² (x − x'))`` with a full
  symmetric positive-definite Θ⁻² = L Lᵀ, L lower-triangular with a softplus-positive diagonal
  (:class:`MahalanobisRBFKernel`; 36 free numbers per zone for the 8×8 matrix plus the scale —
  the paper's "65 numbers" count a full, unconstrained 8×8 Θ, of which only the symmetric part
  matters). ``full=False`` keeps only the diagonal: GPyTorch's ARD RBF.
* Exact posterior (Eqs. 4–6) with a constant prior mean and a Gaussian observation noise σ_n²
  bounded below by 1e-4 (standardised units): the paper sets σ_n² = 0, which makes K singular
  on 15-minute data whose neighbouring rows nearly coincide, so a small learned noise is the
  smallest change that keeps the Cholesky factor valid.
* The uncertainty σ is the **latent** posterior standard deviation ``sqrt(k_post(x, x))``
  (Eq. 5, without σ_n²): the epistemic part that grows away from the data, which is what the
  paper's filter means to test. The observation noise is a floor common to every input and
  would only shift ε.
* Kernel learning: Eq. 9's loss, the MSE of posterior-mean predictions on held-out points
  (contiguous 4-hour blocks, redrawn every iteration, each predicted from the rest: on
  15-minute data a random split would only test interpolation between neighbours), or the
  exact marginal log likelihood (``loss="mll"``). Adam, as the paper.

:class:`KernelHyperparameters` is a plain ``nn.Module`` holding mean, kernel and noise, so the
same parameters serve GPyTorch's ``ExactGP`` (:meth:`GPDynamics.gpytorch_model`), the
functional losses used by meta kernel learning (``torch.func.functional_call``) and the fast
planner path (:mod:`agents.clue.posterior`).
"""

from __future__ import annotations

import math

import gpytorch
import torch
from gpytorch.constraints import GreaterThan
from torch import nn

from agents.features import N_FEATURES, Standardizer

N_ZONES = 5
NOISE_FLOOR = 1e-4
HOLDOUT_BLOCK = 16  # steps: 4 hours
HOLDOUT_FRACTION = 0.2
BATCH_POINTS = 256


class MahalanobisRBFKernel(gpytorch.kernels.Kernel):
    """RBF kernel with a full precision matrix Θ⁻² = L Lᵀ (paper Eq. 3, without θ_scale).

    Args:
        dims: input dimension d.
        full: learn the full lower-triangular factor (True) or only its diagonal (ARD).
        batch_shape: one kernel per batch element (the five zones).
    """

    has_lengthscale = False

    def __init__(
        self, dims: int = N_FEATURES, full: bool = True, batch_shape: torch.Size | None = None
    ) -> None:
        batch_shape = torch.Size() if batch_shape is None else batch_shape
        super().__init__(batch_shape=batch_shape)
        self.dims, self.full = dims, full
        # softplus(raw) = 1/lengthscale; start from lengthscale ≈ 2 standard deviations.
        diag0 = math.log(math.expm1(0.5))
        self.register_parameter(
            "raw_diagonal", nn.Parameter(torch.full((*batch_shape, dims), diag0))
        )
        if full:
            self.register_parameter(
                "raw_lower", nn.Parameter(torch.zeros(*batch_shape, dims, dims))
            )

    @property
    def factor(self) -> torch.Tensor:
        """L, ``(*batch, d, d)`` lower-triangular with a positive diagonal."""
        diag = torch.diag_embed(nn.functional.softplus(self.raw_diagonal))
        if not self.full:
            return diag
        return diag + torch.tril(self.raw_lower, diagonal=-1)

    @property
    def precision(self) -> torch.Tensor:
        """Θ⁻² = L Lᵀ, ``(*batch, d, d)``."""
        f = self.factor
        return f @ f.transpose(-1, -2)

    def forward(
        self, x1: torch.Tensor, x2: torch.Tensor, diag: bool = False, **params: object
    ) -> torch.Tensor:
        # (x − x')ᵀ L Lᵀ (x − x') = ‖(x − x')ᵀ L‖²: an ordinary RBF on inputs mapped by L.
        f = self.factor
        z1, z2 = x1 @ f, x2 @ f
        d2 = self.covar_dist(z1, z2, square_dist=True, diag=diag, **params)
        return torch.exp(-0.5 * d2)


class KernelHyperparameters(nn.Module):
    """Prior mean, scaled kernel and noise of the five zone GPs: the ``θ_k`` of Algorithm 1.

    Args:
        full: full Θ (True) or ARD diagonal.
        zones: batch size (5).
    """

    def __init__(self, full: bool = True, zones: int = N_ZONES) -> None:
        super().__init__()
        batch = torch.Size([zones])
        self.full = full
        self.mean_module = gpytorch.means.ConstantMean(batch_shape=batch)
        self.covar_module = gpytorch.kernels.ScaleKernel(
            MahalanobisRBFKernel(N_FEATURES, full=full, batch_shape=batch), batch_shape=batch
        )
        self.likelihood = gpytorch.likelihoods.GaussianLikelihood(
            batch_shape=batch, noise_constraint=GreaterThan(NOISE_FLOOR)
        )
        self.likelihood.noise = 1e-2

    @property
    def noise(self) -> torch.Tensor:
        """σ_n², ``(zones,)``."""
        return self.likelihood.noise.squeeze(-1)

    @property
    def outputscale(self) -> torch.Tensor:
        """θ_scale, ``(zones,)``."""
        return self.covar_module.outputscale

    def prior_mean(self) -> torch.Tensor:
        """The constant prior mean, ``(zones,)``."""
        return self.mean_module.constant.reshape(-1)

    def covariance(self, x1: torch.Tensor, x2: torch.Tensor) -> torch.Tensor:
        """k(x1, x2) dense, ``(zones, n1, n2)`` for ``x1 (zones, n1, d)``, ``x2 (zones, n2, d)``."""
        return self.covar_module(x1, x2).to_dense()

    def forward(
        self, x: torch.Tensor, y: torch.Tensor, holdout: torch.Tensor | None, loss: str
    ) -> torch.Tensor:
        """The kernel-learning loss on one task (used through ``functional_call``).

        Args:
            x: ``(zones, n, d)`` standardised inputs; y: ``(zones, n)`` standardised targets.
            holdout: ``(n,)`` bool mask of held-out points (``loss="mse"``).
            loss: ``"mse"`` (Eq. 9) or ``"mll"`` (negative marginal log likelihood per point).
        """
        if loss == "mse":
            if holdout is None:
                raise ValueError("loss='mse' needs a holdout mask; pass holdout (n,) bool")
            return heldout_mse(self, x, y, holdout)
        if loss == "mll":
            return negative_mll(self, x, y)
        raise ValueError(f"loss must be 'mse' or 'mll', got {loss!r}")


def heldout_mse(
    hyper: KernelHyperparameters, x: torch.Tensor, y: torch.Tensor, holdout: torch.Tensor
) -> torch.Tensor:
    """Eq. 9: MSE of the posterior mean (Eq. 4) on held-out points given the others.

    Args:
        x: ``(zones, n, d)``; y: ``(zones, n)``; holdout: ``(n,)`` bool.

    Returns:
        The mean over zones and held-out points (standardised units).
    """
    xt, yt, xh, yh = x[:, ~holdout], y[:, ~holdout], x[:, holdout], y[:, holdout]
    m = hyper.prior_mean().unsqueeze(-1)
    k_tt = hyper.covariance(xt, xt)
    k_tt = k_tt + hyper.noise[:, None, None] * torch.eye(k_tt.shape[-1], dtype=x.dtype)
    chol = torch.linalg.cholesky(k_tt)
    alpha = torch.cholesky_solve((yt - m).unsqueeze(-1), chol)
    mean = m + (hyper.covariance(xh, xt) @ alpha).squeeze(-1)
    return ((mean - yh) ** 2).mean()


def negative_mll(hyper: KernelHyperparameters, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """Exact negative marginal log likelihood per point, summed over zones (GPyTorch's MLL)."""
    m = hyper.prior_mean().unsqueeze(-1)
    k = hyper.covariance(x, x) + hyper.noise[:, None, None] * torch.eye(x.shape[1], dtype=x.dtype)
    dist = torch.distributions.MultivariateNormal(m.expand_as(y), covariance_matrix=k)
    return -(dist.log_prob(y).sum() / y.shape[1])


def holdout_blocks(
    n: int,
    generator: torch.Generator,
    block: int = HOLDOUT_BLOCK,
    fraction: float = HOLDOUT_FRACTION,
) -> torch.Tensor:
    """A random ``(n,)`` mask holding out contiguous blocks, about ``fraction`` of the points."""
    n_blocks = max(1, math.ceil(n / block))
    pick = torch.rand(n_blocks, generator=generator) < fraction
    if not pick.any():
        pick[torch.randint(n_blocks, (1,), generator=generator)] = True
    if pick.all():
        pick[0] = False
    return pick.repeat_interleave(block)[:n]


def minibatch(
    x: torch.Tensor, y: torch.Tensor, points: int, generator: torch.Generator
) -> tuple[torch.Tensor, torch.Tensor]:
    """About ``points`` points of ``x (zones, n, d)``, ``y (zones, n)`` in random contiguous
    4-hour blocks, in time order (all points when ``n <= points``)."""
    n = x.shape[1]
    if n <= points:
        return x, y
    n_blocks = math.ceil(n / HOLDOUT_BLOCK)
    take = torch.randperm(n_blocks, generator=generator)[: max(1, points // HOLDOUT_BLOCK)]
    idx = (take.sort().values[:, None] * HOLDOUT_BLOCK + torch.arange(HOLDOUT_BLOCK)).ravel()
    idx = idx[idx < n]
    return x[:, idx], y[:, idx]


class _BatchedExactGP(gpytorch.models.ExactGP):
    """GPyTorch's ExactGP over the five zones, sharing a :class:`KernelHyperparameters`."""

    def __init__(self, x: torch.Tensor, y: torch.Tensor, hyper: KernelHyperparameters) -> None:
        super().__init__(x, y, hyper.likelihood)
        self.mean_module = hyper.mean_module
        self.covar_module = hyper.covar_module

    def forward(self, x: torch.Tensor) -> gpytorch.distributions.MultivariateNormal:
        return gpytorch.distributions.MultivariateNormal(self.mean_module(x), self.covar_module(x))


class GPDynamics:
    """Five zone GPs conditioned on a building's transitions (standardised inside).

    Args:
        x: ``(5, n, 8)`` raw inputs (:func:`agents.features.transitions`).
        y: ``(5, n)`` raw targets (temperature change, °C).
        hyper: the kernel hyperparameters (a prior to fine-tune, or fresh).
        standardizer: input/target statistics; None fits them on ``(x, y)``.
        target: what ``y`` is: ``"change"`` of the zone temperature or the ``"next"`` one.
    """

    def __init__(
        self,
        x: torch.Tensor,
        y: torch.Tensor,
        hyper: KernelHyperparameters,
        standardizer: Standardizer | None = None,
        target: str = "change",
    ) -> None:
        if target not in ("change", "next"):
            raise ValueError(f"target must be 'change' or 'next', got {target!r}")
        self.target = target
        if x.dim() != 3 or x.shape[0] != N_ZONES or x.shape[2] != N_FEATURES:
            raise ValueError(f"x must be (5, n, 8), got {tuple(x.shape)}")
        if y.shape != x.shape[:2]:
            raise ValueError(f"y must be (5, n) = {tuple(x.shape[:2])}, got {tuple(y.shape)}")
        if not (torch.isfinite(x).all() and torch.isfinite(y).all()):
            raise ValueError("training data contain NaN or inf; drop those transitions first")
        self.x_raw, self.y_raw = x.double(), y.double()
        self.standardizer = standardizer or Standardizer.fit(self.x_raw, self.y_raw)
        self.x = self.standardizer.inputs(self.x_raw)
        self.y = self.standardizer.targets(self.y_raw)
        self.hyper = hyper.double()

    @property
    def n(self) -> int:
        return self.x.shape[1]

    def learn_kernel(
        self,
        iterations: int,
        lr: float = 1e-2,
        loss: str = "mse",
        seed: int = 0,
        batch_points: int = BATCH_POINTS,
        progress: bool = False,
    ) -> list[float]:
        """Kernel learning with Adam (paper: 800 iterations from scratch, 200 to fine-tune).

        Each iteration evaluates the loss on ``batch_points`` points (random 4-hour blocks):
        the cubic cost of an exact GP makes full-data iterations ~20× slower for nearly the
        same hyperparameters; the posterior itself always conditions on every point.

        Returns:
            The loss of every iteration.
        """
        from tqdm.auto import tqdm

        gen = torch.Generator().manual_seed(seed)
        opt = torch.optim.Adam(self.hyper.parameters(), lr=lr)
        history = []
        for _ in tqdm(range(iterations), desc="kernel learning", disable=not progress):
            x, y = minibatch(self.x, self.y, batch_points, gen)
            holdout = holdout_blocks(x.shape[1], gen) if loss == "mse" else None
            opt.zero_grad()
            value = self.hyper(x, y, holdout, loss)
            value.backward()
            opt.step()
            history.append(float(value.detach()))
        return history

    @torch.no_grad()
    def predict_exact(self, x_raw: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Posterior mean and latent variance (Eqs. 4–5) of the target, °C.

        Args:
            x_raw: ``(5, m, 8)`` raw inputs.

        Returns:
            ``mean (5, m)`` and ``variance (5, m)`` in °C and °C².
        """
        model = self.gpytorch_model()
        with gpytorch.settings.fast_pred_var(False), gpytorch.settings.max_cholesky_size(10**6):
            f = model(self.standardizer.inputs(x_raw.double()))
            mean, var = f.mean, f.variance
        s = self.standardizer
        return (mean * s.y_std[:, None] + s.y_mean[:, None], var * s.y_std[:, None] ** 2)

    def gpytorch_model(self) -> _BatchedExactGP:
        """The same GP as a GPyTorch ``ExactGP`` in eval mode (the straightforward path)."""
        model = _BatchedExactGP(self.x, self.y, self.hyper)
        model.eval()
        return model
