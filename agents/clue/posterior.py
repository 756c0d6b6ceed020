"""The GP posterior precomputed for planning: exact at the first step, sparse after it.

A decision scores K = 1000 action sequences over H = 20 steps for five zones. Evaluating the
exact posterior (Eqs. 4–5) at every step costs ``5·K·n`` kernel values plus a ``K·n²`` product
per zone for the variance: seconds per decision through GPyTorch's ``model(x)`` (the bench,
``python -m agents.clue.bench``, times both paths in one run). So:

* **Step 1 (exact).** The mean of every sequence's first step is exact (cross-covariances
  against all n training points, ``α = (K + σ_n²I)⁻¹(y − m)``), and so is the filter's
  decision ``σ > ε``. With a threshold set (:attr:`PlanningPosterior.certify`, CLUE with
  confidence), the variance is first bounded from above by the exact GP on the first 128
  pivot inputs (conditioning on a subset never gives less variance); rows whose bound is
  within ε keep the bound, the rest get ``σ² = θ_scale − ‖L⁻¹k‖²`` over all n points (``L⁻¹``
  precomputed once per fit). Without a threshold every row gets the exact variance.
* **Steps 2..H (sparse).** The deterministic training conditional (DTC, Quiñonero-Candela &
  Rasmussen 2005) on m inducing inputs chosen from the training inputs by pivoted Cholesky
  (greedy largest residual variance): mean ``k_*u Σ K_uf (y − m)/σ_n²``, variance
  ``θ_scale − k_*u (K_uu⁻¹ − Σ) k_u*`` with ``Σ = (K_uu + K_uf K_fu/σ_n²)⁻¹``. DTC keeps the
  prior variance far from the inducing inputs (unlike subset-of-regressors, which would report
  certainty off the data). The mean uses the first m = 128 pivots, the variance only the first
  m_v = 32 (it enters the objective only through λσ with λ = 1e-2). Their error against the
  exact posterior along real rollouts is printed by the benchmark.

Each zone's training points are stored pivots first, so the inducing inputs and the bound's
subset are prefixes of one array. Inputs are standardised and mapped by the kernel factor L in
one affine map per zone (only temperature and setpoints vary over the K rows), and augmented
with their squared norms, so a kernel row is one batched product and one ``exp2``. Planning
runs in float32 (the precomputation in float64). Where the time goes, measured: batched
matrix-vector products run 3–5x slower than multiply-and-sum, ``exp`` 4x slower than
``exp2``, and a triangular solve slower than a dense product with a precomputed ``L⁻ᵀ`` for
the row counts here; the bench went from 71 to 43–46 ms per decision with these choices.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import torch

from agents.clue.gp import GPDynamics
from agents.features import WEATHER
from envs import N_ZONES

DEFAULT_INDUCING = 128
CERTIFY_SUBSET = 128
CERTIFY_BLOCK = 256
"""Columns of ``k L⁻ᵀ`` per product in the exact variance (:meth:`certified_variance`): a
block of 128-512 measured the same within noise at n = 1,344 (256 chosen)."""
DEFAULT_VARIANCE_INDUCING = 32
EXACT_ROWS = 64
"""Rows of the exact first step per block (:meth:`PlanningPosterior._certified_step`), so its
kernel block (5 × 64 × n floats) is reused from cache through exp2, the mean and the bound
instead of a (5, 1000, n) kernel passing through memory (54 MB at n = 2,688). 32-128
measured the same within noise at n = 2,688 (64 chosen). ``python -m agents.clue.bench
--points 672 2688`` on the idle machine: decision median 79.7 against 90.6 ms unblocked at
2,688 points, the same within noise at 672."""


def pivoted_cholesky_indices(k: torch.Tensor, rank: int, tol: float = 1e-6) -> torch.Tensor:
    """Greedy pivots of a PSD matrix ``k (n, n)``: at most ``rank`` indices, stopping when the
    largest residual diagonal falls below ``tol`` times the largest diagonal."""
    n = k.shape[0]
    rank = min(rank, n)
    diag = k.diagonal().clone()
    rows = torch.zeros(rank, n, dtype=k.dtype)
    picked = []
    limit = tol * float(diag.max())
    for i in range(rank):
        j = int(torch.argmax(diag))
        if float(diag[j]) <= limit:
            break
        picked.append(j)
        row = (k[j] - rows[:i, j] @ rows[:i]) / diag[j].sqrt()
        rows[i] = row
        diag = (diag - row**2).clamp_min(0.0)
        diag[j] = 0.0
    return torch.tensor(picked, dtype=torch.long)


def _pivots_first(k: torch.Tensor, rank: int) -> torch.Tensor:
    """A permutation of ``range(n)`` starting with the pivoted-Cholesky pivots of ``k``."""
    pivots = pivoted_cholesky_indices(k, rank)
    rest = torch.ones(k.shape[0], dtype=torch.bool)
    rest[pivots] = False
    return torch.cat([pivots, torch.nonzero(rest).squeeze(-1)])


def _inverse_transpose(chol: torch.Tensor) -> torch.Tensor:
    """``L⁻ᵀ`` of lower Cholesky factors ``(..., n, n)`` (a triangular solve, no LU)."""
    eye = torch.eye(chol.shape[-1], dtype=chol.dtype).expand_as(chol)
    return torch.linalg.solve_triangular(chol, eye, upper=False).transpose(-1, -2)


def _augmented(z: torch.Tensor) -> torch.Tensor:
    """``log₂e·[z, 1, −½‖z‖²]ᵀ`` ``(5, d + 2, n)`` of mapped inputs ``z (5, n, d)``: log₂e
    folded in, so the kernel is exp2 of one product (exp2 runs 4x faster than exp in this
    torch build, at the same accuracy)."""
    return math.log2(math.e) * torch.cat(
        [z, torch.ones_like(z[..., :1]), -0.5 * (z**2).sum(-1, keepdim=True)], dim=-1
    ).transpose(-1, -2)


def _psd_root(a: torch.Tensor) -> torch.Tensor:
    """A factor R with ``R Rᵀ = a`` for symmetric PSD ``a (..., m, m)`` (negative rounding
    eigenvalues clipped to 0)."""
    evals, evecs = torch.linalg.eigh(a)
    return evecs * evals.clamp_min(0.0).sqrt().unsqueeze(-2)


def _reduction(k: torch.Tensor, chol_t: torch.Tensor) -> torch.Tensor:
    """``k (K + σ_n²I)⁻¹ kᵀ = ‖k L⁻ᵀ‖²`` per row (the exact Eq. 5 term), for kernel rows
    ``k (..., K, n)`` and the upper factor ``chol_t = Lᵀ (..., n, n)``."""
    return torch.linalg.vector_norm(
        torch.linalg.solve_triangular(chol_t, k, upper=True, left=False), dim=-1
    ).square()


class PlanningPosterior:
    """The planner's view of a fitted :class:`GPDynamics` (the ``DynamicsModel`` protocol).

    Args:
        gp: the fitted model.
        inducing: m for the sparse steps.
        variance_inducing: m_v ≤ m, the first pivots, for the sparse steps' variance.
        exact_steps: steps computed exactly (1 = only the first; H or more = all).
        device, dtype: where and in what precision planning runs.
    """

    def __init__(
        self,
        gp: GPDynamics,
        inducing: int = DEFAULT_INDUCING,
        variance_inducing: int = DEFAULT_VARIANCE_INDUCING,
        exact_steps: int = 1,
        device: torch.device | str = "cpu",
        dtype: torch.dtype = torch.float32,
        capacity: int | None = None,
    ) -> None:
        self.exact_steps = exact_steps
        self.device, self.dtype = torch.device(device), dtype
        self.capacity = max(gp.n, capacity or gp.n)
        with torch.no_grad():
            self._precompute(gp, inducing, variance_inducing)

    def _precompute(self, gp: GPDynamics, inducing: int, variance_inducing: int) -> None:
        h, s = gp.hyper, gp.standardizer
        f = h.covar_module.base_kernel.factor.detach()  # (5, d, d)
        scale = h.outputscale.detach()  # (5,)
        noise = h.noise.detach()
        mean0 = h.prior_mean().detach()
        # z = ((x - μ)/σ) L  =  x W + b
        w = f / s.x_std.unsqueeze(-1)
        b = -(s.x_mean.unsqueeze(-2) @ w).squeeze(-2)
        k = h.covariance(gp.x, gp.x).detach()
        # Each zone's training points reordered pivots first (pivoted Cholesky, greedy largest
        # residual variance), so the inducing inputs, the variance-bound subset and the first
        # m columns of an exact kernel row are one slice, shared by all zones. The exact GP
        # does not depend on the order of its training points.
        rank = max(inducing, CERTIFY_SUBSET)
        perm = torch.stack([_pivots_first(k[zi], rank) for zi in range(k.shape[0])])
        k = torch.stack([k[zi][perm[zi]][:, perm[zi]] for zi in range(k.shape[0])])
        x = torch.stack([gp.x[zi, perm[zi]] for zi in range(k.shape[0])])
        y = torch.stack([gp.y[zi, perm[zi]] for zi in range(k.shape[0])])
        n = k.shape[-1]
        m, mv = min(inducing, n), min(variance_inducing, inducing, n)
        mc = min(CERTIFY_SUBSET, n)
        z = x @ f  # standardised training inputs mapped by L, (5, n, d)
        eye = torch.eye(n, dtype=k.dtype)
        chol = torch.linalg.cholesky(k + noise[:, None, None] * eye)
        resid = (y - mean0[:, None]).unsqueeze(-1)
        alpha = torch.cholesky_solve(resid, chol).squeeze(-1)
        # The exact GP on the first m points (the variance bound of certified_variance).
        subset_chol = torch.linalg.cholesky(k[:, :mc, :mc] + noise[:, None, None] * eye[:mc, :mc])
        # DTC (sparse steps) on the first m points: the mean weights β, and a factor R of the
        # variance term on the first m_v (it only enters λσ); both read one m-point kernel row.
        beta = self._dtc_mean(k[:, :m], resid, noise, scale)
        var_root = self._dtc_variance(k[:, :mv], noise, scale)
        self.w, self.b = w.to(self.device, self.dtype), b.to(self.device, self.dtype)
        # θ_scale folded into the weights: k = θ_scale·e, so mean = e·(θ α) and the variance
        # reduction is ‖e·(θ L⁻ᵀ)‖², a triangular solve against Lᵀ/θ (half a dense product).
        sc = scale[:, None, None]
        self.zu_aug = _augmented(z[:, :m]).contiguous().to(self.device, self.dtype)
        self.scale = scale.to(self.device, self.dtype)
        self.subset_chol_inv_t = (sc * _inverse_transpose(subset_chol)).to(self.device, self.dtype)
        self.var_root = (sc * var_root).to(self.device, self.dtype)  # (5, m_v, m_v)
        # The exact part lives in buffers of `capacity` points, filled to n, so that
        # :meth:`append` extends it in place (the planning tensors are views of the first n).
        zones, cap, dt = k.shape[0], self.capacity, self.dtype
        self._z = torch.zeros(zones, cap, z.shape[-1], dtype=k.dtype)
        self._resid = torch.zeros(zones, cap, dtype=k.dtype)
        # L⁻¹ and L⁻ᵀ both kept row-major: each product of append is then a vector times a
        # matrix read along its rows, 3-5x faster here than a batched matrix times a vector.
        self._chol_inv = torch.zeros(zones, cap, cap, dtype=k.dtype)  # L⁻¹, lower
        self._chol_inv_t = torch.zeros(zones, cap, cap, dtype=k.dtype)  # L⁻ᵀ, upper
        self._z[:, :n], self._resid[:, :n] = z, resid.squeeze(-1)
        inv_t = _inverse_transpose(chol)
        self._chol_inv_t[:, :n, :n] = inv_t
        self._chol_inv[:, :n, :n] = inv_t.transpose(-1, -2)
        # v = L⁻¹(y − m) and α = L⁻ᵀv, updated in place by append (no full re-solve).
        self._v = torch.zeros(zones, cap, dtype=k.dtype)
        self._v[:, :n] = (self._chol_inv[:, :n, :n] @ resid).squeeze(-1)
        self._alpha = torch.zeros(zones, cap, dtype=k.dtype)
        self._alpha[:, :n] = alpha
        self._z_aug_buf = torch.zeros(zones, z.shape[-1] + 2, cap, dtype=dt, device=self.device)
        self._z_aug_buf[..., :n] = _augmented(z).to(self.device, dt)
        self._alpha_buf = torch.zeros(zones, cap, dtype=dt, device=self.device)
        self._alpha_buf[:, :n] = (scale[:, None] * alpha).to(self.device, dt)
        self._chol_t_buf = torch.zeros(zones, cap, cap, dtype=dt, device=self.device)
        self._chol_t_buf[:, :n, :n] = (chol.transpose(-1, -2) / sc).to(self.device, dt)
        # Rows the bound cannot clear are a few hundred per zone, where a dense product with
        # L⁻ᵀ beats the triangular solve on two threads; all rows (no filter) use the solve.
        self._chol_inv_t_buf = torch.zeros(zones, cap, cap, dtype=dt, device=self.device)
        self._chol_inv_t_buf[:, :n, :n] = (sc * inv_t).to(self.device, dt)
        # DTC's sufficient statistics over the m inducing inputs, which a new point only adds
        # to: A = K_uu + K_uf K_fu/σ_n² and c = K_uf (y − m).
        k_uf = k[:, :m]
        self._k_uu = k_uf[..., :m] + 1e-8 * sc * torch.eye(m, dtype=k.dtype)
        self._dtc_a = self._k_uu + k_uf @ k_uf.transpose(-1, -2) / noise[:, None, None]
        self._dtc_c = (k_uf @ resid).squeeze(-1)
        self._k_vv_inv = torch.cholesky_inverse(torch.linalg.cholesky(self._k_uu[:, :mv, :mv]))
        self.beta = (scale[:, None] * beta).to(self.device, self.dtype)  # (5, m)
        self._f, self._noise, self._scale64, self._mean0 = f, noise, scale, mean0
        self._standardizer = s
        self.n = n
        self._publish()
        self.prior_mean = mean0.to(self.device, self.dtype)
        self.y_mean, self.y_std = (
            s.y_mean.to(self.device, self.dtype),
            s.y_std.to(self.device, self.dtype),
        )
        self.n_inducing, self.n_variance_inducing, self.n_certify = m, mv, mc
        self.certify: torch.Tensor | None = None
        #: input-dependent variance ``(state (K, 5), action (K, 10)) -> (5, K)`` °C² added to
        #: the exact steps' (CLUE's error model, :mod:`agents.clue.error_model`); None: none
        self.first_step_noise: Callable[[torch.Tensor, torch.Tensor], torch.Tensor] | None = None
        self.change = gp.target == "change"

    def _publish(self) -> None:
        """The planning tensors: views of the first n points of the buffers."""
        n = self.n
        self.z_aug = self._z_aug_buf[..., :n]
        self.alpha = self._alpha_buf[:, :n]
        self.chol_t = self._chol_t_buf[:, :n, :n]
        self.chol_inv_t = self._chol_inv_t_buf[:, :n, :n]

    @torch.no_grad()
    def append(self, x_raw: torch.Tensor, y_raw: torch.Tensor) -> None:
        """Condition on one more transition per zone, in O(n²): the exact posterior of the
        first step grows by a rank-one Cholesky extension; the sparse steps keep their
        inducing inputs and add the point to DTC's sufficient statistics.

        With ``L`` the Cholesky factor of ``K + σ_n²I`` and ``k`` the new point's covariances,
        the extended factor is ``[[L, 0], [lᵀ, d]]`` with ``l = L⁻¹k`` and
        ``d = √(θ_scale + σ_n² − ‖l‖²)``, and its inverse gains the row ``[−uᵀ/d, 1/d]`` with
        ``u = L⁻ᵀl = (K + σ_n²I)⁻¹k``. With ``v = L⁻¹(y − m)`` the new entry is
        ``v_n = (r_n − l·v)/d``, and ``α = L⁻ᵀv`` becomes ``[α − u·v_n/d, v_n/d]`` (the
        Schur-complement update): two O(n²) products in all, ``l`` and ``u``. Equal to a
        refit on the same points up to rounding (tested); the pivot order of the first
        points, and so the inducing inputs and the certify subset, stay those of the fit.

        Args:
            x_raw: ``(5, 8)`` raw inputs (:func:`agents.features.transitions` layout).
            y_raw: ``(5,)`` raw targets.

        Raises:
            ValueError: the buffers are full (``capacity`` points); refit to trim.
        """
        n = self.n
        if n >= self.capacity:
            raise ValueError(
                f"the posterior holds its capacity of {self.capacity} points; refit on a "
                f"trimmed dataset (a new PlanningPosterior) before appending more"
            )
        s = self._standardizer
        x = s.inputs(x_raw.double().unsqueeze(1)).squeeze(1)  # (5, d)
        y = s.targets(y_raw.double().unsqueeze(1)).squeeze(1)  # (5,)
        z_new = (x.unsqueeze(1) @ self._f).squeeze(1)  # (5, d)
        scale, noise = self._scale64, self._noise
        sq = (self._z[:, :n] - z_new[:, None]).square().sum(-1)
        k_new = scale[:, None] * torch.exp(-0.5 * sq)  # (5, n)
        chol_inv, chol_inv_t = self._chol_inv[:, :n, :n], self._chol_inv_t[:, :n, :n]
        l_row = (k_new.unsqueeze(1) @ chol_inv_t).squeeze(1)  # L⁻¹k, (5, n)
        u = (l_row.unsqueeze(1) @ chol_inv).squeeze(1)  # L⁻ᵀL⁻¹k, (5, n)
        d = (scale + noise - l_row.square().sum(-1)).clamp_min(1e-12 * scale).sqrt()  # (5,)
        r_new = y - self._mean0
        v_new = (r_new - (l_row * self._v[:, :n]).sum(-1)) / d
        self._z[:, n], self._resid[:, n], self._v[:, n] = z_new, r_new, v_new
        self._chol_inv[:, n, :n], self._chol_inv[:, n, n] = -u / d[:, None], 1.0 / d
        self._chol_inv_t[:, :n, n], self._chol_inv_t[:, n, n] = -u / d[:, None], 1.0 / d
        self._alpha[:, :n] -= u * (v_new / d)[:, None]
        self._alpha[:, n] = v_new / d
        dev, dt = self.device, self.dtype
        sc = scale[:, None]
        self._z_aug_buf[..., n] = _augmented(z_new.unsqueeze(1)).squeeze(-1).to(dev, dt)
        self._alpha_buf[:, : n + 1] = (sc * self._alpha[:, : n + 1]).to(dev, dt)
        self._chol_t_buf[:, :n, n] = (l_row / sc).to(dev, dt)
        self._chol_t_buf[:, n, n] = (d / scale).to(dev, dt)
        self._chol_inv_t_buf[:, : n + 1, n] = (sc * self._chol_inv[:, n, : n + 1]).to(dev, dt)
        m, mv = self.n_inducing, self.n_variance_inducing
        k_u = k_new[:, :m]
        self._dtc_a += k_u.unsqueeze(-1) * k_u.unsqueeze(-2) / noise[:, None, None]
        self._dtc_c += k_u * (y - self._mean0)[:, None]
        sigma = torch.cholesky_inverse(torch.linalg.cholesky(self._dtc_a))
        beta = (sigma @ self._dtc_c.unsqueeze(-1)).squeeze(-1) / noise[:, None]
        self.beta = (sc * beta).to(dev, dt)
        # The variance's first m_v inducing inputs: A's leading block is theirs.
        sigma_v = torch.cholesky_inverse(torch.linalg.cholesky(self._dtc_a[:, :mv, :mv]))
        root = _psd_root(self._k_vv_inv - sigma_v)
        self.var_root = (scale[:, None, None] * root).to(dev, dt)
        self.n = n + 1
        self._publish()

    def certified_variance(self, k: torch.Tensor, threshold: torch.Tensor) -> torch.Tensor:
        """Latent variance ``(5, K)`` that decides ``σ > threshold`` exactly, cheaply.

        The posterior variance given a subset J of the training data (here the first
        ``CERTIFY_SUBSET`` points, the pivots) bounds the full one from above (conditioning
        on more data never adds variance). Rows whose bound is already within ``threshold``
        (standardised σ, per zone ``(5,)`` or per zone and row ``(5, K)``) keep the bound;
        the others get the exact variance. So ``σ ≤ threshold`` is decided exactly, and the
        reported σ is exact wherever it exceeds the threshold and an upper bound elsewhere.

        Args:
            k: the kernel rows ``(5, K, n)`` against every training point.
            threshold: standardised σ, ``(5,)`` or ``(5, K)``.
        """
        bound = self._subset_bound(k)
        for zi, rows in self._uncleared(bound, threshold):
            bound[zi, rows] = self._exact_variance(zi, k[zi, rows], bound[zi, rows])
        return bound

    def _subset_bound(self, k: torch.Tensor) -> torch.Tensor:
        """The variance ``(5, K)`` given the first ``n_certify`` points (an upper bound)."""
        first = k[..., : self.n_certify] @ self.subset_chol_inv_t  # L_J⁻ᵀ = L⁻ᵀ's block
        return self.scale[:, None] - first.square().sum(-1)

    @staticmethod
    def _uncleared(bound: torch.Tensor, threshold: torch.Tensor) -> list:
        """``(zone, rows)`` for each zone with rows whose bound exceeds ``threshold²``."""
        limit = threshold if threshold.dim() == 2 else threshold[:, None]
        uncleared = bound > limit**2
        return [
            (zi, torch.nonzero(uncleared[zi]).squeeze(-1))
            for zi in torch.nonzero(uncleared.any(dim=-1)).squeeze(-1).tolist()
        ]

    def _exact_variance(self, zi: int, k_rows: torch.Tensor, bound: torch.Tensor) -> torch.Tensor:
        """Zone ``zi``'s exact variance of rows ``k_rows (r, n)``, continuing their ``bound``.

        With ``c = k L⁻ᵀ`` the reduction is ``Σ_j c_j²``, and since ``L⁻ᵀ`` is upper
        triangular, column j of c reads only the first j entries of k, so the bound's product
        is c's first columns and the rest comes in blocks of :data:`CERTIFY_BLOCK` columns,
        each reading only the leading entries it needs: about half the dense product's work
        (the same sums, so equal to it up to float rounding, tested)."""
        inv_t, n, variance = self.chol_inv_t[zi], self.n, bound
        for a in range(self.n_certify, n, CERTIFY_BLOCK):
            b = min(a + CERTIFY_BLOCK, n)
            variance = variance - (k_rows[:, :b] @ inv_t[:b, a:b]).square().sum(-1)
        return variance

    def _certified_step(
        self, zx: torch.Tensor, threshold: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The exact step's latent mean and certified variance ``(5, K)`` each, as
        ``certified_variance`` decides it, for mapped inputs ``zx (5, K, d + 2)``.

        The kernel rows against all n points are made, used and dropped in blocks of
        :data:`EXACT_ROWS` rows, so a block stays in cache from its product through exp2, the
        mean and the bound; the few rows the bound cannot clear get their kernel rows again
        for the exact variance."""
        zones, rows = zx.shape[0], zx.shape[1]
        mean, bound = zx.new_empty(zones, rows), zx.new_empty(zones, rows)
        for a in range(0, rows, EXACT_ROWS):
            b = min(a + EXACT_ROWS, rows)
            k = self._kernel(zx[:, a:b], self.z_aug)
            mean[:, a:b] = (k * self.alpha.unsqueeze(1)).sum(-1)
            bound[:, a:b] = self._subset_bound(k)
        for zi, picked in self._uncleared(bound, threshold):
            k_rows = self._kernel(zx[zi : zi + 1, picked], self.z_aug[zi : zi + 1])[0]
            bound[zi, picked] = self._exact_variance(zi, k_rows, bound[zi, picked])
        return mean, bound

    @staticmethod
    def _dtc_sigma(k_uf, noise, scale):
        """``Σ = (K_uu + K_uf K_fu/σ_n²)⁻¹`` and ``K_uu`` (jittered) for ``K_uf (5, m, n)``."""
        m = k_uf.shape[-2]
        k_uu = k_uf[..., :m] + 1e-8 * scale[:, None, None] * torch.eye(m, dtype=k_uf.dtype)
        # Cholesky inverses: batched LU inverse is broken in this MKL build (DLASWP errors).
        sigma = torch.cholesky_inverse(
            torch.linalg.cholesky(k_uu + k_uf @ k_uf.transpose(-1, -2) / noise[:, None, None])
        )
        return sigma, k_uu

    def _dtc_mean(self, k_uf, resid, noise, scale):
        """DTC mean weights ``β = Σ K_uf (y − m)/σ_n²``, ``(5, m)``."""
        sigma, _ = self._dtc_sigma(k_uf, noise, scale)
        return (sigma @ (k_uf @ resid)).squeeze(-1) / noise[:, None]

    def _dtc_variance(self, k_uf, noise, scale):
        """A factor R ``(5, m_v, m_v)`` with ``R Rᵀ = K_uu⁻¹ − Σ`` (the DTC variance term)."""
        sigma, k_uu = self._dtc_sigma(k_uf, noise, scale)
        return _psd_root(torch.cholesky_inverse(torch.linalg.cholesky(k_uu)) - sigma)

    def _mapped(
        self, disturbance: torch.Tensor, state: torch.Tensor, action: torch.Tensor
    ) -> torch.Tensor:
        """``[z, −½‖z‖², 1]`` ``(5, K, d + 2)`` with ``z = x W + b`` the mapped inputs.

        The weather and occupancy (inputs 0–4, :func:`~agents.features.zone_inputs`'
        order) are the same for every sequence, so they enter a per-zone offset; only the
        zone temperature and the two setpoints (inputs 5–7) vary over the K rows.
        """
        base = (
            self.b
            + disturbance[:WEATHER] @ self.w[:, :WEATHER]
            + disturbance[WEATHER:, None] * self.w[:, WEATHER]
        )  # (5, d)
        varying = torch.stack([state.T, action[:, :N_ZONES].T, action[:, N_ZONES:].T], -1)
        z = torch.baddbmm(base.unsqueeze(1), varying, self.w[:, WEATHER + 1 :])  # (5, K, d)
        return torch.cat(
            [z, -0.5 * (z * z).sum(-1, keepdim=True), torch.ones_like(z[..., :1])], dim=-1
        )

    @staticmethod
    def _kernel(zx: torch.Tensor, zt: torch.Tensor) -> torch.Tensor:
        """``exp(−½‖z_x − z_t‖²)`` ``(5, K, n)`` in one product of the augmented inputs
        (:meth:`_mapped`, ``zt = log₂e·[z_t, 1, −½‖z_t‖²]ᵀ`` ``(5, d + 2, n)``) and one
        ``exp2``: no separate pass for the squared norms. θ_scale is folded into the weights;
        rounding can leave the exponent a few ulps above 0 at a training input (harmless)."""
        return torch.bmm(zx, zt).exp2_()

    def predict(
        self, state: torch.Tensor, action: torch.Tensor, disturbance: torch.Tensor, step: int
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Next zone temperatures and their latent variance.

        Args:
            state: ``(K, 5)`` zone temperatures, °C.
            action: ``(K, 10)`` setpoints, °C.
            disturbance: ``(9,)`` this step's weather and occupancy.
            step: 0-based step of the horizon (exact while ``step < exact_steps``).

        Returns:
            ``mean (K, 5)`` °C and ``variance (K, 5)`` °C².
        """
        zx = self._mapped(disturbance.to(self.dtype), state, action)
        extra: torch.Tensor | None = None
        if step < self.exact_steps:
            if self.first_step_noise is not None:
                extra = self.first_step_noise(state, action)
            if self.certify is None:
                k = self._kernel(zx, self.z_aug)  # (5, K, n)
                # Matrix-vector products as multiply-and-sum: batched bmm with one column runs
                # 3-5x slower here.
                mean = (k * self.alpha.unsqueeze(1)).sum(-1)
                var = self.scale[:, None] - _reduction(k, self.chol_t)
            elif extra is None:
                mean, var = self._certified_step(zx, self.certify / self.y_std)
            else:  # σ_f² = σ² + r² > ε² ⟺ σ² > ε² − r²; rows with r ≥ ε are flagged anyway
                room = self.certify[:, None] ** 2 - extra
                limit = torch.where(room > 0, room.clamp_min(0.0).sqrt(), torch.inf)
                mean, var = self._certified_step(zx, limit / self.y_std[:, None])
        else:
            k = self._kernel(zx, self.zu_aug)  # (5, K, m)
            mean = (k * self.beta.unsqueeze(1)).sum(-1)
            v = k[..., : self.n_variance_inducing] @ self.var_root
            var = self.scale[:, None] - torch.linalg.vector_norm(v, dim=-1).square()
        mean = mean + self.prior_mean[:, None]
        out = (mean * self.y_std[:, None] + self.y_mean[:, None]).T
        var = var.clamp_min(0.0) * self.y_std[:, None] ** 2
        if extra is not None:
            var = var + extra
        return (state + out if self.change else out), var.T
