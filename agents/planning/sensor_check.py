"""The sensor check: a zone whose readings keep disagreeing with the model is distrusted.

The confidence filter (σ₁ > ε) asks whether the *model* can be trusted; nothing in the CLUE
paper asks whether the *sensor* can. A stuck, drifting or biased thermostat sensor gives
finite, in-range readings, so the NaN/range check of :class:`agents.planning.PlanningAgent`
passes them and the planner optimises a temperature that is not there. This check is a
departure from the paper.

Each executed step, for each zone z, the reading T_z the step ended at is compared with the
model's one-step prediction of it made at decision time (mean μ_z, σ_z):

    u_z = (T_z − μ_z) / s_z,    s_z = sqrt(σ_z² + r_z²)

where r_z (°C, the agent's ``residual_scale``) covers what σ leaves out (the model's error on
data it was fitted on, the sensor's own noise). A two-sided CUSUM (Page 1954) accumulates the
evidence of a persistent offset beyond a slack k:

    S⁺ ← max(0, S⁺ + u − k),    S⁻ ← max(0, S⁻ − u − k)

**The rule.** A zone becomes *distrusted* when S⁺ > h or S⁻ > h, and is trusted again only
when both are back at 0 (its readings have agreed with the model long enough to cancel the
evidence). Both sums are capped at ``cap · h`` (default 2h) so a long fault that ends is
forgiven in at most ``cap · h / k`` agreeing steps rather than in as many steps as it lasted.
A zone whose reading is NaN or outside the observation space, or whose prediction is missing
(NaN: the previous decision fell back as a whole, or the zone's reading was bad then), keeps
its sums unchanged that step. A new episode starts with every zone trusted and the sums at 0.

**The shadow test.** The one-step residual cannot see a stuck sensor whenever the planner,
believing the stuck reading, picks setpoints for which the model predicts no change: the
reading then agrees with the prediction every step, however far the truth has wandered. A
second test compares each reading with a *shadow* prediction: the zone temperature predicted
n_s steps ahead (:data:`DEFAULT_SHADOW_STEPS`, 2 h) open loop from the reading n_s steps ago,
the model's one-step means chained through the setpoints actually applied and the
disturbances actually observed (each step's from its own observation), never re-anchored on
the readings in between:

    v_z = (T_z − T̂_z^(n_s)) / r_s,z

with r_s (°C, the agent's ``shadow_scale``) the n_s-step residual of a clean sensor. A second
CUSUM of the same rule, with its own k_s and h_s, accumulates v; a zone is distrusted when
either test alarms, and trusted again when both have cleared. The chain runs over a ring
buffer of the last n_s (observation, applied action) pairs of the episode, K = 1 per link
(n_s model calls a step); a zone is skipped until its last n_s + 1 readings are all finite and
in range (a bad reading breaks its chain), and a new episode empties the buffer. An agent
whose model is made per decision (the oracle's simulator snapshot) has no model of past steps
and skips the shadow test.

A drift is what the shadow test sees best (its reading moves n_s · 0.25 h · rate away from a
prediction that does not follow it); a stuck sensor shows as the change the truth made over
the n_s steps after the fault started (while the chain still starts from a true reading), or
as any change the model expects from the stuck value under the applied setpoints.

A distrusted zone falls back to the building's schedule alone (``fallback_reason
"distrust"``); its model still predicts the schedule's action from its reading, so the check
keeps running and can restore trust.

**r, k and h** were chosen by ``python -m agents.sensor_tuning --config default --r 0.3 0.4 0.5
--k 0.75 1.0 1.25 1.5 --h 5 10 20`` (:mod:`agents.sensor_tuning`), on April and October of
Pittsburgh, Tucson and New York (never January or July, the reported months), with the
paper-sized CLUE agent (``CLUEConfig()``, fitted once on the 7 days before, no online
learning): the false-distrust rate on clean runs (target ≤ 1 % of zone-steps) against the
steps to detect a stuck sensor, a 1 °C/h drift and a +3 °C bias (``det``: detected within 48
steps of the start, of 30; ``med``/``max``: delay in steps; ``miss°C``: the largest gap between
reading and truth a missed fault reached). Its output when the defaults were set:

    clean one-step residual RMS per zone (°C): [0.399, 0.58, 0.471, 0.342, 0.29]

                          | stuck              | drift              | bias               |
       r    k    h false% | det  med max  miss | det  med max  miss | det  med max  miss |
     0.3 0.75  5.0  31.84 | 23/30   5  40  4.18 | 30/30   4  11  0.00 | 30/30   0   0  0.00 |
     0.3 0.75 10.0  30.47 | 22/30  10  44  4.49 | 30/30   6  15  0.00 | 30/30   1   9  0.00 |
     0.3 0.75 20.0  19.79 | 16/30  12  21  5.00 | 30/30   9  22  0.00 | 29/30   4  12  3.00 |
     0.3  1.0  5.0  21.15 | 23/30   7  41  4.18 | 30/30   5  12  0.00 | 30/30   0   0  0.00 |
     0.3  1.0 10.0  16.42 | 19/30  10  45  5.00 | 30/30   6  15  0.00 | 30/30   1  10  0.00 |
     0.3  1.0 20.0   9.91 | 14/30  12  24  6.93 | 29/30   9  21 12.00 | 29/30   4  14  3.00 |
     0.3 1.25  5.0  13.00 | 22/30   7  43  4.49 | 30/30   5  14  0.00 | 30/30   0   0  0.00 |
     0.3 1.25 10.0   9.05 | 17/30  10  48  5.00 | 30/30   7  15  0.00 | 30/30   1  10  0.00 |
     0.3 1.25 20.0   3.56 | 14/30  12  24  6.93 | 29/30  10  27 12.00 | 29/30   4  16  3.00 |
     0.3  1.5  5.0   7.03 | 19/30   7  45  5.00 | 30/30   6  15  0.00 | 30/30   0   0  0.00 |
     0.3  1.5 10.0   3.66 | 15/30   8  19  6.93 | 29/30   7  16 12.00 | 29/30   1  12  3.00 |
     0.3  1.5 20.0   2.22 | 14/30  12  26  6.93 | 29/30  10  32 12.00 | 29/30   5  16  3.00 |
     0.4 0.75  5.0  22.19 | 22/30   7  42  4.49 | 30/30   5  14  0.00 | 30/30   0   3  0.00 |
     0.4 0.75 10.0  17.92 | 17/30  10  47  5.00 | 30/30   7  15  0.00 | 29/30   1  10  3.00 |
     0.4 0.75 20.0   6.79 | 14/30  12  26  6.93 | 29/30  11  26 12.00 | 29/30   6  15  3.00 |
     0.4  1.0  5.0  11.89 | 20/30   7  48  4.49 | 30/30   6  14  0.00 | 30/30   0   4  0.00 |
     0.4  1.0 10.0   7.45 | 15/30  10  20  6.93 | 29/30   8  16 12.00 | 29/30   1  11  3.00 |
     0.4  1.0 20.0   3.11 | 14/30  14  26  6.93 | 29/30  11  32 12.00 | 28/30   6  16  3.00 |
     0.4 1.25  5.0   5.42 | 16/30   7  47  6.93 | 30/30   6  15  0.00 | 30/30   0   9  0.00 |
     0.4 1.25 10.0   2.66 | 15/30  10  20  6.93 | 29/30   8  29 12.00 | 29/30   1  12  3.00 |
     0.4 1.25 20.0   0.75 | 14/30  15  36  6.93 | 28/30  12  27 12.00 | 28/30   6  20  3.00 |
     0.4  1.5  5.0   2.83 | 15/30   7  12  6.93 | 29/30   7  15 12.00 | 30/30   0  12  0.00 |
     0.4  1.5 10.0   1.61 | 15/30  11  21  6.93 | 28/30   9  17 12.00 | 29/30   1  16  3.00 |
     0.4  1.5 20.0   0.45 | 13/30  16  44  6.93 | 26/30  12  21 12.00 | 28/30   7  26  3.00 |
     0.5 0.75  5.0  13.99 | 19/30   9  47  4.49 | 30/30   6  14  0.00 | 30/30   0   9  0.00 |
     0.5 0.75 10.0   7.45 | 15/30  11  20  6.93 | 29/30   8  16 12.00 | 29/30   2  11  3.00 |
     0.5 0.75 20.0   3.09 | 14/30  15  36  6.93 | 29/30  12  33 12.00 | 28/30   7  18  3.00 |
     0.5  1.0  5.0   5.68 | 15/30   8  18  6.93 | 29/30   7  15 12.00 | 30/30   0  10  0.00 |
     0.5  1.0 10.0   2.64 | 14/30  11  20  6.93 | 29/30   9  31 12.00 | 29/30   3  14  3.00 |
     0.5  1.0 20.0   0.69 | 14/30  16  46  6.93 | 26/30  13  21 12.00 | 28/30   8  24  3.00 |
     0.5 1.25  5.0   2.24 | 15/30   8  19  6.93 | 29/30   8  34 12.00 | 30/30   1  12  0.00 |
     0.5 1.25 10.0   0.97 | 14/30  12  24  6.93 | 28/30  10  20 12.00 | 29/30   3  16  3.00 |
     0.5 1.25 20.0   0.00 | 12/30  16  39  6.93 | 26/30  15  22 12.00 | 27/30  10  29  3.00 |
     0.5  1.5  5.0   0.97 | 15/30   9  21  6.93 | 28/30   8  17 12.00 | 30/30   1  16  0.00 |
     0.5  1.5 10.0   0.40 | 13/30  12  24  6.93 | 27/30  11  19 12.00 | 28/30   4  26  3.00 |
     0.5  1.5 20.0   0.00 | 11/30  17  29  6.93 | 26/30  16  23 12.00 | 26/30  10  34  3.00 |

    chosen: r=0.5 k=1.5 h=5.0 (offline false-distrust 0.97 %)
    closed loop, clean runs (6 x 192 steps x 5 zones): false-distrust 0.43 % of zone-steps

(its last line, the run's wall time, is left out here.)

What it shows. The closed-loop one-step residuals of that CLUE model are large (RMS 0.3–0.6 °C
against a median predicted σ of 0.06–0.26 °C in the city-months inspected: the model's errors
on the actions MPPI picks, which the history rarely holds), so r must be near them and k high
for clean runs to stay trusted. A
one-step residual sees a fault only through what the model expects to change in one step:
a bias is caught at once (the jump), a drift once the planner acts on the drifted reading, and
a stuck sensor only when the model expects the temperature to move (half of them, over 12 h,
missed, while the truth wanders several °C away). When the model improves (online learning),
rerun the command: a smaller r and k catch more.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from envs import N_ZONES

__all__ = [
    "DEFAULT_CUSUM_H",
    "DEFAULT_CUSUM_K",
    "DEFAULT_RESIDUAL_SCALE",
    "DEFAULT_SHADOW_H",
    "DEFAULT_SHADOW_K",
    "DEFAULT_SHADOW_SCALE",
    "DEFAULT_SHADOW_STEPS",
    "DETECTION_STEPS",
    "SensorCheck",
    "residual_scale_from_errors",
]

#: r_z default, °C: the one-step residual the model's σ does not cover (see the module
#: docstring; an agent with held-out one-step errors sets its own with
#: :func:`residual_scale_from_errors`).
DEFAULT_RESIDUAL_SCALE = 0.5
#: The CUSUM slack k (in units of s) and threshold h, chosen by :mod:`agents.sensor_tuning`.
DEFAULT_CUSUM_K = 2.0
DEFAULT_CUSUM_H = 5.0
#: n_s, the steps the shadow prediction runs open loop (2 h)
DEFAULT_SHADOW_STEPS = 8
#: r_s, °C: the n_s-step residual of a clean sensor (the shadow test's scale)
DEFAULT_SHADOW_SCALE = 1.0
#: the shadow CUSUM's slack and threshold, chosen by :mod:`agents.sensor_tuning`
DEFAULT_SHADOW_K = 1.5
DEFAULT_SHADOW_H = 8.0
#: the steps within which the tuned check catches most stuck sensors and 1 °C/h drifts (see
#: the module docstring); an online learner holds a transition back this long before adding it
DETECTION_STEPS = 16


def residual_scale_from_errors(errors: np.ndarray, floor: float = 0.02) -> np.ndarray:
    """r_z from held-out one-step errors: their root mean square per zone, at least ``floor``.

    Args:
        errors: ``(5, n)`` one-step errors °C (signed or absolute).
        floor: °C, the smallest scale returned (a sensor's resolution).
    """
    e = np.asarray(errors, dtype=np.float64)
    if e.ndim != 2 or e.shape[0] != N_ZONES or e.shape[1] == 0:
        raise ValueError(f"errors must be (5, n) with n >= 1, got shape {e.shape}")
    return np.maximum(np.sqrt(np.nanmean(e**2, axis=1)), floor)


@dataclass
class SensorCheck:
    """Two-sided CUSUM per zone over standardised one-step residuals; see the module docstring.

    Args:
        k: the slack, in units of s (> 0).
        h: the threshold (> 0; ``math.inf`` never distrusts).
        cap: the sums are capped at ``cap · h`` (≥ 1).
    """

    k: float = DEFAULT_CUSUM_K
    h: float = DEFAULT_CUSUM_H
    cap: float = 2.0

    def __post_init__(self) -> None:
        if not (isinstance(self.k, int | float) and math.isfinite(self.k) and self.k > 0):
            raise ValueError(f"SensorCheck k must be a finite number > 0, got {self.k!r}")
        if not (isinstance(self.h, int | float) and self.h > 0):
            raise ValueError(f"SensorCheck h must be a number > 0 (inf: never), got {self.h!r}")
        if not (isinstance(self.cap, int | float) and math.isfinite(self.cap) and self.cap >= 1):
            raise ValueError(f"SensorCheck cap must be a finite number >= 1, got {self.cap!r}")
        self.reset()

    def reset(self) -> None:
        """A new episode: every zone trusted, the sums at 0."""
        #: S⁺ and S⁻ per zone ``(5,)``
        self.upper = np.zeros(N_ZONES)
        self.lower = np.zeros(N_ZONES)
        #: ``(5,)`` bool, the zones distrusted now
        self.distrusted = np.zeros(N_ZONES, bool)
        #: ``(5,)`` the last standardised residuals (NaN where skipped)
        self.residual = np.full(N_ZONES, np.nan)

    def update(
        self,
        reading: np.ndarray,
        predicted: np.ndarray,
        predicted_sigma: np.ndarray,
        residual_scale: np.ndarray,
        valid: np.ndarray | None = None,
    ) -> np.ndarray:
        """One step's evidence; returns the distrusted zones ``(5,)`` bool (a copy).

        Args:
            reading: ``(5,)`` °C the zone temperatures read at the end of the step.
            predicted, predicted_sigma: ``(5,)`` °C the one-step mean and σ made at decision
                time (NaN: no prediction, the zone is skipped).
            residual_scale: ``(5,)`` °C, r_z.
            valid: ``(5,)`` bool, readings that may be used (default: the finite ones).
        """
        reading = np.asarray(reading, dtype=np.float64)
        scale = np.sqrt(np.asarray(predicted_sigma, np.float64) ** 2 + residual_scale**2)
        u = (reading - np.asarray(predicted, np.float64)) / scale
        use = np.isfinite(u) if valid is None else np.isfinite(u) & valid
        top = self.cap * self.h
        self.upper[use] = np.clip(self.upper[use] + u[use] - self.k, 0.0, top)
        self.lower[use] = np.clip(self.lower[use] - u[use] - self.k, 0.0, top)
        self.residual = np.where(use, u, np.nan)
        alarm = (self.upper > self.h) | (self.lower > self.h)
        cleared = (self.upper == 0) & (self.lower == 0)
        self.distrusted = alarm | (self.distrusted & ~cleared)
        return self.distrusted.copy()

    @staticmethod
    def first_alarm(residuals: np.ndarray, k: float, h: float) -> np.ndarray:
        """Offline: the first step (index into ``residuals``) the CUSUM exceeds h, per column.

        Args:
            residuals: ``(n_steps, m)`` standardised residuals (NaN: skipped).
            k, h: the slack and threshold.

        Returns:
            ``(m,)`` the index of the first alarm, or -1 where none.
        """
        r = np.asarray(residuals, dtype=np.float64)
        up, lo = np.zeros(r.shape[1]), np.zeros(r.shape[1])
        first = np.full(r.shape[1], -1)
        for t, u in enumerate(r):
            use = np.isfinite(u)
            up[use] = np.maximum(0.0, up[use] + u[use] - k)
            lo[use] = np.maximum(0.0, lo[use] - u[use] - k)
            new = (first < 0) & ((up > h) | (lo > h))
            first[new] = t
        return first
