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

**Learning online.** An agent that learns from each executed transition would learn a faulty
sensor's readings until the check catches it, and the check compares the readings with that
model. Online CLUE (:meth:`agents.clue.agent.CLUEAgent.learn`) therefore holds each
transition back :data:`DETECTION_STEPS` steps and adds it only if no zone was distrusted
meanwhile; a distrust drops the held transitions. What it does not cover: a fault caught later
than that, and a still-faulty sensor whose zone regains trust (its readings agreeing with the
model under the schedule) is learned again.

**The knobs** (r, k, h of the one-step test; r_s, k_s, h_s of the shadow test) were chosen by
``python -m agents.sensor_tuning --config default --faults stuck drift --window 32
--max-false 0.02 --r 0.5 --k 1.5 2.0 --h 5 --rs 1.0 1.5 --ks 1.0 1.5 --hs 5 8``
(:mod:`agents.sensor_tuning`), on April and October of Pittsburgh, Tucson and New York (never
January or July, the reported months), with the paper-sized online CLUE agent
(``CLUEConfig()``: learning online, its filter σ with the one-step error model), a small grid
on a busy machine. The false-distrust rate on clean runs (share of zone-steps, 6 runs × 192
steps × 5 zones) against the steps to detect a stuck sensor and a 1 °C/h drift (``det``:
detected within 32 steps of the start, of 30; ``med``/``max``: delay in steps; ``miss°C``: the
largest gap between reading and truth a missed fault reached). Its output:

    clean one-step residual RMS per zone (°C): [0.398, 0.436, 0.304, 0.238, 0.282]
    clean 8-step shadow residual RMS per zone (°C): [1.022, 0.831, 0.649, 0.698, 0.619]

    detected within 32 steps of the start
                                               | stuck              | drift              |
       r    k    h   rs   ks   hs false% | det  med max  miss | det  med max  miss |
     0.5  1.5  5.0  1.0  1.0  5.0   6.58 | 23/30  10  28  6.10 | 30/30  10  13  0.00 |
     0.5  1.5  5.0  1.0  1.0  8.0   4.91 | 22/30  12  30  6.10 | 30/30  12  16  0.00 |
     0.5  1.5  5.0  1.0  1.5  5.0   3.26 | 20/30  11  30  6.10 | 29/30  12  14  8.00 |
     0.5  1.5  5.0  1.0  1.5  8.0   2.20 | 17/30  12  32  6.10 | 29/30  14  15  8.00 |
     0.5  1.5  5.0  1.5  1.0  5.0   2.20 | 18/30  14  32  6.10 | 29/30  14  15  8.00 |
     0.5  1.5  5.0  1.5  1.0  8.0   2.47 | 16/30  14  30  6.10 | 29/30  16  17  8.00 |
     0.5  1.5  5.0  1.5  1.5  5.0   1.79 | 12/30  12  27  6.10 | 29/30  17  21  8.00 |
     0.5  1.5  5.0  1.5  1.5  8.0   1.82 | 12/30  14  30  6.10 | 28/30  19  23  8.00 |
     0.5  2.0  5.0  1.0  1.0  5.0   5.99 | 23/30  11  28  6.10 | 30/30  10  13  0.00 |
     0.5  2.0  5.0  1.0  1.0  8.0   4.32 | 22/30  12  30  6.10 | 30/30  12  16  0.00 |
     0.5  2.0  5.0  1.0  1.5  5.0   2.67 | 20/30  11  30  6.10 | 29/30  12  14  8.00 |
     0.5  2.0  5.0  1.0  1.5  8.0   1.61 | 17/30  12  32  6.10 | 29/30  14  15  8.00 |
     0.5  2.0  5.0  1.5  1.0  5.0   1.61 | 18/30  14  32  6.10 | 29/30  14  15  8.00 |
     0.5  2.0  5.0  1.5  1.0  8.0   1.88 | 16/30  14  30  6.10 | 29/30  16  17  8.00 |
     0.5  2.0  5.0  1.5  1.5  5.0   1.20 | 12/30  12  27  6.10 | 29/30  17  21  8.00 |
     0.5  2.0  5.0  1.5  1.5  8.0   1.23 | 12/30  14  30  6.10 | 28/30  19  23  8.00 |

    chosen: Knobs(r=0.5, k=2.0, h=5.0, rs=1.5, ks=1.0, hs=5.0) (offline false-distrust 1.61 %)
    closed loop, clean runs (6 x 192 steps x 5 zones): false-distrust 2.52 % of zone-steps

(its last line, the run's wall time, is left out here.) The same recorded runs replayed within
16 steps (``--load``, a wider grid, the bias fault included) give the chosen row stuck 11/30
(median 11, max 16), drift 29/30 (median 14, max 15), bias (+3 °C) 29/30 (median 4); the
committed bounds are :data:`DETECTION_STEPS` (drifts) and :data:`STUCK_DETECTION_STEPS`.

What it shows. **The target is not met**: at a false-distrust rate of 1.6 % offline (2.5 %
measured in closed loop, where a falsely distrusted zone runs the schedule and its readings
must agree again before trust returns) the check catches 60 % of stuck sensors within 32
steps (37 % within 16) and 97 % of 1 °C/h drifts within 16; the rows that catch 77 % of stuck
sensors distrust 6 % of clean zone-steps. The row with
the fewest misses at ≤ 1 % offline (r_s 1.5, k_s 1.5, h_s 12, one-step k 2) catches 6/30 stuck
and 2/30 drifts within 16 steps, so the bound was relaxed to 2 % (``--max-false 0.02``), and the
closed-loop rate of the choice is the one reported above. The shadow residuals of a clean
sensor are heavy-tailed (8-step RMS 0.6–1.0 °C, 99th percentile up to 6.8 °C in Pittsburgh
April): the clean runs' false alarms come in bursts at the night setback's end and in the
morning warm-up (03:00–06:00, 21:30–01:30), the hours whose dynamics the history covers
least; a chain σ (the links' predicted variances summed into the scale) was tried and was
worse at every false-alarm rate (it is largest exactly when a fault would show). A stuck
sensor shows in the shadow residual as the change the truth makes while the chain still starts
from a true reading, and then as the change the model expects from the stuck value under the
applied setpoints; where the truth barely moves in the first hours the test cannot see it.
The one-step test alone (the check before the shadow test, r 0.5, k 1.5, h 5; ``--load`` with
r_s = 10⁹) catches, with this online CLUE, 2/30 stuck sensors, 1/30 drifts and 1/30 biases
within 16 steps at 0.76 % false distrust: its residual is standardised by the filter's σ,
which now includes the error model, and the planner acts on the faulty reading.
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
    "STUCK_DETECTION_STEPS",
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
DEFAULT_SHADOW_SCALE = 1.5
#: the shadow CUSUM's slack and threshold, chosen by :mod:`agents.sensor_tuning`
DEFAULT_SHADOW_K = 1.0
DEFAULT_SHADOW_H = 5.0
#: the steps within which the tuned check caught 29 of 30 1 °C/h drifts (the largest delay
#: 15; see the module docstring); an online learner holds a transition back this long
#: before adding it
DETECTION_STEPS = 16
#: the steps within which it caught 18 of 30 stuck sensors (the largest delay 32)
STUCK_DETECTION_STEPS = 32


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
