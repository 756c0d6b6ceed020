"""Uncertainty threshold translation (CLUE paper, Eq. 11): a model error e* (°C) → a σ threshold ε.

An HVAC engineer states the largest model error e* they accept. The GP reports a predictive
standard deviation σ, not an error, so CLUE translates e* offline into the threshold ε for which
the flag "σ > ε" best detects "|y − μ| > e*" on historical data of the target building: ε
maximises the flag's accuracy, (true positives + true negatives) / n.

The search is exact. With u_1 < … < u_m the distinct σ values, the flag can only change at
them, so the candidates are

* ``u_1 / 2`` (midway between 0 and the smallest σ: every sample flagged; omitted when
  u_1 = 0, since no ε ≥ 0 flags σ = 0, and the paper has ε ∈ ℝ⁺),
* the midpoints ``(u_k + u_{k+1}) / 2``,
* ``u_m + (u_m − u_{m−1}) / 2`` (above the largest σ: nothing flagged; ``1.5 u_1``, or 0.5
  if every σ is 0, when there is a single distinct value).

Their confusion counts come from cumulative sums over the σ-sorted samples, O(n log n) in all.
Ties in accuracy go to the smallest ε, the more cautious flag.

Two rules pick among the candidates:

* ``"accuracy"`` — Eq. 11 as stated: the ε of largest accuracy.
* ``"recall@accuracy"`` (CLUE's default) — the smallest ε (so the largest recall) whose
  accuracy is at least ``min_accuracy`` (0.9); Eq. 11's ε if none reaches it. Why: large
  errors are rare (3–5 % of held-out 15-minute steps at e* = 0.5 °C), so "flag nothing" is
  already 95–97 % accurate and maximising accuracy picks an ε that flags almost nothing: the
  paper-suite histories gave recall 0.067 at e* = 0.5 °C and no flag at all from 1 °C. An
  engineer who states e* wants those errors caught; the accuracy floor bounds how many steps
  the flag may cost (misses and false alarms together at most 10 %).

Conventions: the error is *large* when ``abs_error > e_star`` (strictly); precision is NaN when
nothing is flagged and recall is NaN when no error is large (both are 0/0). Inputs of any shape
are flattened pairwise; pairs where either value is NaN or infinite are dropped and counted.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd

__all__ = [
    "PAPER_E_STARS",
    "RULES",
    "ThresholdResult",
    "threshold_table",
    "translate_threshold",
]

RULES = ("accuracy", "recall@accuracy")
DEFAULT_MIN_ACCURACY = 0.9

PAPER_E_STARS: tuple[float, ...] = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
"""The model error thresholds (°C) of the paper's Table III."""


@dataclass(frozen=True)
class ThresholdResult:
    """The translated threshold for one e* and how well its flag detects large errors.

    Attributes:
        e_star: the model error threshold e*, °C.
        epsilon: the uncertainty threshold ε (same unit as σ); flag a prediction if σ > ε.
        accuracy: (true positives + true negatives) / n of the flag, in [0, 1].
        precision: true positives / flagged; NaN when nothing is flagged.
        recall: true positives / positives; NaN when there are no positives.
        positives: samples whose error is large, ``abs_error > e_star``.
        flagged: samples with ``sigma > epsilon``.
        n: samples used (after dropping non-finite pairs).
        dropped: pairs dropped because σ or the error was NaN or infinite.
    """

    e_star: float
    epsilon: float
    accuracy: float
    precision: float
    recall: float
    positives: int
    flagged: int
    n: int
    dropped: int

    def to_dict(self) -> dict[str, float | int]:
        """The fields as a plain dict (one row of :func:`threshold_table`)."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class _Sorted:
    """Finite (σ, error) pairs sorted by σ, with the distinct σ values and where they start."""

    sigma: np.ndarray  # (n,) ascending
    abs_error: np.ndarray  # (n,) in σ order
    unique: np.ndarray  # (m,) distinct σ, ascending
    first: np.ndarray  # (m,) index of each distinct value's first sample
    candidates: np.ndarray  # (m + 1,) ε of "flag from unique[k] on", k = 0..m (m: none)
    dropped: int


def _prepare(sigma: np.ndarray, abs_error: np.ndarray) -> _Sorted:
    s = np.asarray(sigma, dtype=np.float64)
    e = np.asarray(abs_error, dtype=np.float64)
    if s.shape != e.shape:
        raise ValueError(
            f"sigma has shape {s.shape} but abs_error has shape {e.shape}; pass one predicted "
            f"standard deviation per absolute error, in the same layout"
        )
    s, e = s.ravel(), e.ravel()
    keep = np.isfinite(s) & np.isfinite(e)
    dropped = int(keep.size - keep.sum())
    s, e = s[keep], e[keep]
    if s.size == 0:
        raise ValueError(
            f"no finite (sigma, abs_error) pairs to translate ({dropped} non-finite dropped); "
            f"pass the GP's σ and |y − μ| on historical data"
        )
    if np.any(s < 0):
        raise ValueError(f"sigma must be >= 0 (a standard deviation), min is {s.min():g}")
    if np.any(e < 0):
        raise ValueError(
            f"abs_error must be >= 0, min is {e.min():g}; pass the absolute error |y − μ|"
        )
    order = np.argsort(s, kind="stable")
    s, e = s[order], e[order]
    unique, first = np.unique(s, return_index=True)
    if unique.size > 1:
        top = unique[-1] + 0.5 * (unique[-1] - unique[-2])
    else:
        top = 1.5 * unique[0] if unique[0] > 0 else 0.5
    candidates = np.concatenate([[0.5 * unique[0]], 0.5 * (unique[:-1] + unique[1:]), [top]])
    return _Sorted(s, e, unique, first, candidates, dropped)


def _translate_sorted(
    data: _Sorted, e_star: float, rule: str, min_accuracy: float
) -> ThresholdResult:
    if not np.isfinite(e_star) or e_star < 0:
        raise ValueError(f"e_star must be a finite model error >= 0 °C, got {e_star!r}")
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    if not 0 <= min_accuracy <= 1:
        raise ValueError(f"min_accuracy must be in [0, 1], got {min_accuracy!r}")
    large = data.abs_error > e_star
    n = large.size
    positives_before = np.concatenate([[0], np.cumsum(large)])  # (n + 1,)
    unflagged = np.append(data.first, n)  # candidate k leaves the first unflagged[k] unflagged
    positives = int(positives_before[-1])
    true_pos = positives - positives_before[unflagged]
    true_neg = unflagged - positives_before[unflagged]
    correct = true_pos + true_neg
    if data.unique[0] == 0:
        correct[0] = -1  # flagging σ = 0 needs ε < 0
    k = int(np.argmax(correct))  # the first maximum: the smallest ε
    if rule == "recall@accuracy":
        enough = np.flatnonzero(correct >= min_accuracy * n)
        if enough.size:
            k = int(enough[0])  # the smallest such ε flags the most, so catches the most
    flagged = int(n - unflagged[k])
    tp = int(true_pos[k])
    return ThresholdResult(
        e_star=float(e_star),
        epsilon=float(data.candidates[k]),
        accuracy=float(correct[k] / n),
        precision=tp / flagged if flagged else float("nan"),
        recall=tp / positives if positives else float("nan"),
        positives=positives,
        flagged=flagged,
        n=int(n),
        dropped=data.dropped,
    )


def translate_threshold(
    sigma: np.ndarray,
    abs_error: np.ndarray,
    e_star: float,
    rule: str = "accuracy",
    min_accuracy: float = DEFAULT_MIN_ACCURACY,
) -> ThresholdResult:
    """The ε whose flag σ > ε best detects errors above e* (uncertainty threshold translation,
    CLUE paper Eq. 11; "best" by ``rule``, see the module docstring).

    Args:
        sigma: predicted standard deviations on historical data, any shape ``(...)``, ≥ 0.
        abs_error: the matching absolute errors |y − μ| (°C), same shape as ``sigma``.
        e_star: the acceptable model error e* (°C), ≥ 0.
        rule: ``"accuracy"`` (Eq. 11) or ``"recall@accuracy"``.
        min_accuracy: the accuracy floor of ``"recall@accuracy"``.

    Returns:
        The threshold with the flag's accuracy, precision and recall on these data.

    Raises:
        ValueError: the shapes differ, no finite pair is left, σ or the error is negative,
            or e* is not a finite number ≥ 0.
    """
    return _translate_sorted(_prepare(sigma, abs_error), float(e_star), rule, min_accuracy)


def threshold_table(
    sigma: np.ndarray,
    abs_error: np.ndarray,
    e_stars: Iterable[float] = PAPER_E_STARS,
    rule: str = "accuracy",
    min_accuracy: float = DEFAULT_MIN_ACCURACY,
) -> pd.DataFrame:
    """:func:`translate_threshold` for several e* at once: the paper's Table III.

    Args:
        sigma: predicted standard deviations, any shape ``(...)``.
        abs_error: absolute errors |y − μ| (°C), same shape.
        e_stars: the model error thresholds e* (°C); default 0.5 … 3.0 in steps of 0.5.
        rule, min_accuracy: as :func:`translate_threshold`.

    Returns:
        One row per e*, columns ``e_star, epsilon, accuracy, precision, recall, positives,
        flagged, n, dropped``.
    """
    data = _prepare(sigma, abs_error)
    rows = [_translate_sorted(data, float(e), rule, min_accuracy).to_dict() for e in e_stars]
    columns = [f.name for f in dataclasses.fields(ThresholdResult)]
    return pd.DataFrame(rows, columns=columns)
