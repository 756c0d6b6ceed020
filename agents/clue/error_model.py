"""The filter's error model: how large CLUE's one-step error tends to be, beyond the GP's σ.

Why. The paper's filter flags a first step when the GP's σ exceeds ε. The GP's σ says how far
an input lies from the data; it cannot see what makes a 15-minute prediction wrong in this
building: a transient the eight inputs do not show (the coil starting, walls still cold from
the night). On held-out days of the 7-day histories before April and October in Pittsburgh,
Tucson and New York (``python -m agents.clue.flag_bench``), the GP's σ alone catches 33–53 %
of the errors above e* = 0.5 °C at accuracy 0.9; large errors cluster right after another
large error (P = 0.35–0.57 against 0.03–0.05 overall) and where a setpoint is far from the
zone temperature (0.11–0.30).

What. The flag's σ is the predictive standard deviation of a GP with input-dependent noise
(heteroscedastic, as in Kersting et al. 2007, "Most likely heteroscedastic GP regression"):

    σ_f² = σ_GP² + r²(φ),   log r² = φ·w_z   (one weight vector per zone)

with φ = [1, (h − T)⁺, (T − c)⁺, log(e_prev² + 10⁻³)]: the heating and cooling gaps (capped
at 4 K) and the zone's last realised one-step error. A setpoint-jump feature raised recall on
the histories (whose jumps are the operator overrides) but, in closed loop, flagged MPPI's own
sampling noise (σ = 1.5 °C per element): a static CLUE week in August fell back on 76 % of
steps with it, so it is not used. w is ridge least squares (10⁻²) of
``log(e² + 10⁻⁴)`` on φ over held-out errors of D_B. The translation of e* into ε
(:mod:`agents.clue.threshold`) sees r² *cross-fitted* (each day's r² from weights fitted on
the other days), so ε is chosen on errors the error model has not seen.

The GP's σ alone stays available (``CLUEConfig.flag_sigma = "gp"``); the planning score's
λσ term after the first step uses the GP's σ either way.
"""

from __future__ import annotations

import torch

from agents.features import N_FEATURES
from envs import N_ZONES

__all__ = ["ERROR_FEATURES", "OneStepErrorModel", "data_features", "error_features"]

ERROR_FEATURES = ("bias", "heating_gap", "cooling_gap", "log_previous_error")
GAP_CAP = 4.0  # K: beyond it the error does not keep growing (the plant saturates)
RIDGE = 1e-2
_ERROR_FLOOR = 1e-4  # °C², so exact predictions do not dominate the log fit
_PREVIOUS_FLOOR = 1e-3  # °C²
_T, _H, _C = N_FEATURES - 3, N_FEATURES - 2, N_FEATURES - 1  # GP input columns


def error_features(
    temperature: torch.Tensor,
    heating: torch.Tensor,
    cooling: torch.Tensor,
    previous_error: torch.Tensor,
) -> torch.Tensor:
    """φ ``(..., 5 features)`` from same-shaped zone quantities (°C, K)."""
    return torch.stack(
        [
            torch.ones_like(temperature),
            (heating - temperature).clamp(0.0, GAP_CAP),
            (temperature - cooling).clamp(0.0, GAP_CAP),
            torch.log(previous_error.square() + _PREVIOUS_FLOOR),
        ],
        dim=-1,
    )


def data_features(x_raw: torch.Tensor, errors: torch.Tensor) -> torch.Tensor:
    """φ ``(5, n, 4)`` of D_B: GP inputs ``x_raw (5, n, 8)`` and the held-out errors
    ``(5, n)``, whose previous entry is each point's "last error" (D_B is in time order; 0
    before the first point; after a trim, the informative old points' predecessors are the
    points kept before them, an approximation for 96 of ~1,250 points)."""
    previous = torch.cat([torch.zeros_like(errors[:, :1]), errors[:, :-1]], dim=1)
    return error_features(x_raw[..., _T], x_raw[..., _H], x_raw[..., _C], previous)


class OneStepErrorModel:
    """``r²(φ) = exp(φ·w_z)`` per zone: the expected squared one-step error beyond the GP's.

    Args:
        weights: ``(5, len(ERROR_FEATURES))``.
    """

    def __init__(self, weights: torch.Tensor) -> None:
        self.weights = weights.double()

    @classmethod
    def fit(cls, features: torch.Tensor, abs_error: torch.Tensor) -> OneStepErrorModel:
        """Ridge least squares of ``log(e² + 10⁻⁴)`` on φ, per zone (``features (5, n, F)``,
        ``abs_error (5, n)``)."""
        f, e = features.double(), abs_error.double()
        target = torch.log(e.square() + _ERROR_FLOOR).unsqueeze(-1)
        gram = f.transpose(-1, -2) @ f + RIDGE * torch.eye(f.shape[-1], dtype=f.dtype)
        return cls(torch.linalg.solve(gram, f.transpose(-1, -2) @ target).squeeze(-1))

    @classmethod
    def cross_fitted(
        cls, features: torch.Tensor, abs_error: torch.Tensor, block: int
    ) -> torch.Tensor:
        """r² ``(5, n)`` of each block of ``block`` points from weights fitted on the others."""
        n = features.shape[1]
        out = torch.empty(abs_error.shape, dtype=torch.float64)
        for start in range(0, n, block):
            test = torch.zeros(n, dtype=torch.bool)
            test[start : start + block] = True
            model = cls.fit(features[:, ~test], abs_error[:, ~test])
            out[:, test] = model.variance(features[:, test])
        return out

    def variance(self, features: torch.Tensor) -> torch.Tensor:
        """r² ``(5, ...)`` °C² for φ ``(5, ..., F)``."""
        w = self.weights.to(features.dtype).to(features.device)
        shape = (N_ZONES,) + (1,) * (features.dim() - 2) + (w.shape[-1],)
        return torch.exp((features * w.view(shape)).sum(-1))
