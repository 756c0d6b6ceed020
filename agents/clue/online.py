"""Online CLUE's data D_B: what is kept when it is trimmed to its bound.

The paper (§III, Overview) appends every new 15-minute transition to the building's data D_B
and conditions the next decision on it. An exact GP's decision cost grows with n (the first
planning step is a kernel row against every point), so D_B has a bound, ``max_points`` per
zone, kept by this rule:

* between re-fine-tunes (every ``refit_every`` steps) points are only added, each by an
  O(n²) update of the posterior (:meth:`agents.clue.posterior.PlanningPosterior.append`);
* at a re-fine-tune, if D_B holds more than ``max_points − refit_every`` points, it is
  trimmed to that many so the next ``refit_every`` additions cannot pass the bound: the
  newest points, plus ``keep_informative`` of the older ones chosen greedily by pivoted
  Cholesky on the kernel (largest residual variance given the points already chosen: the
  old points least explained by the rest, e.g. the rare hours of a cold snap), so recent
  dynamics dominate without forgetting the edges of what the building has shown.

The kernel used to pick is the five zones' correlation kernels summed (one D_B serves all
zones, since a transition is one row for every zone).
"""

from __future__ import annotations

import torch

from agents.clue.gp import KernelHyperparameters
from agents.clue.posterior import pivoted_cholesky_indices

__all__ = ["bounded_indices"]


def bounded_indices(
    hyper: KernelHyperparameters, x: torch.Tensor, keep: int, keep_informative: int
) -> torch.Tensor:
    """The indices (ascending, so time order is kept) of D_B after a trim to ``keep`` points.

    Args:
        hyper: the kernel that judges how informative an old point is.
        x: ``(5, n, 8)`` standardised inputs, oldest first.
        keep: the number of points to keep (all when ``n <= keep``).
        keep_informative: of them, the old points picked by pivoted Cholesky (the rest are the
            newest ``keep − keep_informative``).

    Returns:
        ``(min(n, keep),)`` long.
    """
    n = x.shape[1]
    if n <= keep:
        return torch.arange(n)
    if not 0 <= keep_informative < keep:
        raise ValueError(f"keep_informative must be in [0, keep), got {keep_informative}")
    recent = keep - keep_informative
    newest = torch.arange(n - recent, n)
    if keep_informative == 0:
        return newest
    old = x[:, : n - recent]
    with torch.no_grad():
        k = hyper.covariance(old, old).detach() / hyper.outputscale.detach()[:, None, None]
    picked = pivoted_cholesky_indices(k.sum(0), keep_informative)
    return torch.cat([picked.sort().values, newest])
