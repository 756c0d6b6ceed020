"""Summary metrics of an evaluation, as pure functions of the per-step log.

The log is the :class:`pandas.DataFrame` that :func:`clue_gym.harness.evaluate` records, one row
per step. The columns read here are:

===========================  ================================================================
column                       meaning
===========================  ================================================================
``episode``                  episode index (0, 1, ...)
``reward``                   the env's reward of the step
``energy_kwh``               HVAC electric energy of the step, kWh
``comfort_violation_<z>``    K outside the comfort band in zone z at the step's end (≥ 0)
``occupied_<z>``             zone z occupied during the step (bool)
``decision_ms``              (optional) wall time of the agent's ``predict`` call, ms
``decision_learn_ms``        (optional) the part of it spent learning from the last step, ms
``decision_fallback``        (optional) the agent fell back to its safe controller (bool)
``clipped_actions``          (optional) action elements the env clipped into range
``setpoint_conflicts``       (optional) zones where the env resolved heating ≥ cooling
``zone_temperature_<z>``     (optional) zone z's air temperature at the step's end, °C
``decision_predicted_``      (optional) the agent's one-step prediction, made when deciding
``temperature_<z>``          the step, of ``zone_temperature_<z>`` of the same row, °C (NaN:
                             none; :class:`agents.planning.agent.PlanningAgent`)
``decision_flagged_<z>``     (optional) the agent's confidence filter flagged zone z (bool)
``decision_e_star``          (optional) e*, the model error (°C) the agent accepts
``decision_fallback_``       (optional) why the agent fell back (one of
``reason``                   :data:`agents.protocol.FALLBACK_REASONS`, ``"none"``)
===========================  ================================================================

Conventions (stated once, used everywhere):

* A zone-step *violates* comfort when ``comfort_violation > tolerance`` (K). The default,
  :data:`DEFAULT_TOLERANCE_K` = 0.01 K, counts every physically meaningful excursion (room
  thermostats resolve 0.1 K) but not the floating-point residue (~1e-14 K) of an ideal
  thermostat that holds a zone exactly on a band edge: with 0.0 K, a controller whose heating
  setpoint equals the band's lower bound (Sinergym's RBC in winter) would show ~16 % spurious
  violations. The tolerance changes only the violation *rates*, never the K·h integrals.
* Thermal discomfort is BOPTEST's ``tdis``: ∫ |deviation from the band| dt summed over zones,
  in K·h, by the rectangle rule (each step's end-of-step violation times the step length).
* Extensive quantities (reward, energy, K·h, clipped actions, conflicts) are per-episode means;
  rates pool all zone-steps of all episodes.
* The flag's quality (issue #15, the filter "σ > ε" judged on the episode itself): a zone-step
  counts where both the prediction and the realised temperature are finite (a zone whose
  sensor failed has no prediction). Its one-step error is |predicted − realised|; it is
  *large* when the error exceeds e* strictly, e* being ``decision_e_star`` of that step, or
  :data:`DEFAULT_FLAG_E_STAR` = 0.5 °C (the paper's smallest e*) for an agent that reports
  none. Precision is NaN when nothing is flagged, recall NaN when no error is large, as in
  :mod:`agents.clue.threshold`; an agent without a filter flags nothing, so its precision is
  NaN and its recall 0. The counts behind them (``flag_n``, ``flag_count``,
  ``flag_positives``) are totals over all episodes, the denominators of the pooled rates.
  Without the prediction columns (rule-based agents, logs written before them) every flag
  field is NaN.
* Fallback reasons: ``fallback_<reason>_rate`` is the fraction of steps whose
  ``decision_fallback_reason`` is ``<reason>``, one per reason of
  :data:`agents.protocol.FALLBACK_REASONS` but ``"none"`` (so they sum with the
  no-fallback share to 1). They exist only for an agent that reports reasons: for others,
  and for records written before them, :meth:`Metrics.fallback_reason_rate` is NaN.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields

import numpy as np
import pandas as pd

from agents.protocol import FALLBACK_REASONS

__all__ = [
    "DEFAULT_FLAG_E_STAR",
    "DEFAULT_TOLERANCE_K",
    "Comparison",
    "Metrics",
    "compare",
    "check_tolerance",
    "column_legend",
    "compute_metrics",
    "fault_detection_hours",
    "metrics_from_dict",
    "paper_violation_rate",
]

_REQUIRED = ("episode", "reward", "energy_kwh")

DEFAULT_TOLERANCE_K = 0.01
"""Default violation tolerance, K (see the module docstring for why not 0.0)."""

#: What each metric a table shows means, in one line (the legend printed under the tables).
METRIC_MEANINGS: dict[str, str] = {
    "cumulative_reward": "the env's reward summed over the period (paper Eq. 2; higher is better)",
    "violation_rate_occupied": (
        "share of occupied zone-steps more than the tolerance (default 0.01 K) outside the "
        "comfort band"
    ),
    "violation_rate": (
        "the same over all zone-steps, unoccupied included (mostly the planned night setback)"
    ),
    "violation_rate_paper": (
        "the paper's metric: occupied zone-steps outside the band over all zone-steps"
    ),
    "discomfort_kh": "kelvin-hours outside the band over all hours (mostly the night setback)",
    "discomfort_occupied_kh": "kelvin-hours outside the band while occupied",
    "energy_kwh": "HVAC electricity over the period",
    "energy_kwh_per_m2": "the same per m² of conditioned floor",
    "energy_ratio_vs_default": "energy over the building's default schedule's, same period",
    "decision_ms_mean": "mean wall time of one decision (this machine)",
    "decision_ms_median": "median wall time of one decision (this machine)",
    "fallback_rate": "share of steps on which some zone was handed to the fallback controller",
}


def paper_violation_rate(rate_occupied: float, occupied_share: float) -> float:
    """The paper's violation metric from ours: ``rate_occupied`` (violating occupied
    zone-steps over occupied ones) times ``occupied_share`` (occupied zone-steps over all).

    The paper defines it as the ratio of time steps where the zone temperature violates the
    comfort constraints to all time steps. Its group's public EnergyPlus results for
    Pittsburgh January (the default controller: 0.1035 over all steps, 0.258 over occupied
    steps) fit violations counted on occupied steps only and divided by all steps: January's
    occupied share here is 0.4019, and 0.258 × 0.4019 = 0.1037 (0.1035 / 0.4019 = 0.2575,
    which rounds to their 0.258). So the unoccupied night setback, which the paper's reward
    does not penalise while empty, is not a violation; a never-occupied period gives 0.
    """
    if occupied_share == 0:
        return 0.0
    return float(rate_occupied * occupied_share)


def column_legend(columns: Sequence[tuple[str, str]]) -> str:
    """``header: meaning; ...`` for ``(metric, header)`` pairs with a known meaning, one line
    starting with ``columns:`` (the legend under a table)."""
    parts = [f"{header}: {METRIC_MEANINGS[m]}" for m, header in columns if m in METRIC_MEANINGS]
    return "columns: " + "; ".join(parts) if parts else ""


def check_tolerance(tolerance: float) -> float:
    """``tolerance`` as a float if it is a finite number of kelvin ≥ 0.

    A NaN would count no violation at all (every comparison with NaN is false) and +inf none
    either, so both are refused rather than reported as 0 %.

    Raises:
        ValueError: not a number, not finite, or negative (the message names the fix).
    """
    try:
        value = float(tolerance)
    except (TypeError, ValueError):
        raise ValueError(f"tolerance must be a number of kelvin >= 0, got {tolerance!r}") from None
    if not math.isfinite(value) or value < 0:
        raise ValueError(
            f"tolerance must be a finite number of kelvin >= 0 (e.g. the default "
            f"{DEFAULT_TOLERANCE_K}), got {tolerance!r}"
        )
    return value


def fault_detection_hours(
    log: pd.DataFrame, start: int, zone: int | None, step_hours: float
) -> float:
    """Hours from a fault's first faulty step ``start`` to the first decision that reacts to
    it: the zone distrusted (``decision_distrusted_<zone>``) or a fallback for a bad reading
    (``decision_fallback_reason`` ``sensor`` or ``observation``); NaN if no decision does, or
    the agent reports no such columns (rule-based and model-free agents).

    Args:
        log: one episode's per-step log (row t: the decision on observation t).
        start: the first faulty observation's step.
        zone: the faulty zone (1..5), or None for a building-wide sensor.
        step_hours: Δt.
    """
    after = log.iloc[start:]
    reacted = pd.Series(False, index=after.index)
    column = f"decision_distrusted_{zone}"
    if zone is not None and column in after:
        reacted |= after[column].astype(bool)
    if "decision_fallback_reason" in after:
        reacted |= after["decision_fallback_reason"].astype(str).isin(("sensor", "observation"))
    if not reacted.any():
        return math.nan
    return float(int(np.argmax(reacted.to_numpy())) * step_hours)


DEFAULT_FLAG_E_STAR = 0.5
"""e* (°C) the flag is judged against when the log has no ``decision_e_star``: the smallest
model error of the paper's Table III (:data:`agents.clue.threshold.PAPER_E_STARS`)."""

_REASON_KEY = re.compile(r"^fallback_(\w+)_rate$")


@dataclass(frozen=True)
class Metrics:
    """Summary metrics of one evaluation (see the module docstring for the conventions)."""

    n_episodes: int
    """Number of episodes in the log."""
    n_steps: int
    """Number of steps in the log, all episodes together."""
    cumulative_reward: float
    """Sum of rewards per episode (mean over episodes)."""
    energy_kwh: float
    """HVAC electric energy per episode, kWh."""
    energy_kwh_per_m2: float
    """``energy_kwh`` divided by the conditioned floor area, kWh/m²."""
    violation_rate_occupied: float
    """Fraction of occupied zone-steps with violation > tolerance (NaN if never occupied)."""
    violation_rate: float
    """Fraction of all zone-steps with violation > tolerance."""
    discomfort_kh: float
    """Thermal discomfort over all time, summed over zones, K·h per episode (BOPTEST tdis)."""
    discomfort_occupied_kh: float
    """Thermal discomfort over occupied zone-steps only, K·h per episode."""
    discomfort_kh_per_zone: tuple[float, ...]
    """Thermal discomfort over all time per zone, ``(n_zones,)`` K·h per episode."""
    decision_ms_mean: float
    """Mean wall time of ``predict`` per step, ms (NaN if not logged)."""
    decision_ms_median: float
    """Median wall time of ``predict`` per step, ms."""
    decision_ms_p95: float
    """95th percentile of the wall time of ``predict``, ms."""
    fallback_rate: float
    """Fraction of steps on which the agent reported ``fallback`` (NaN if it reports none)."""
    clipped_actions: float
    """Action elements the env clipped into [15, 30] °C, per episode."""
    setpoint_conflicts: float
    """Zone-steps where the env resolved heating ≥ cooling setpoints, per episode."""
    tolerance: float
    """The violation tolerance (K) the rates were computed with."""
    learn_ms_mean: float = math.nan
    """Mean ms per step of ``predict`` spent judging and learning from the last transition
    (online CLUE's updates and re-fine-tunes, the sensor check; NaN if not logged)."""
    flag_e_star: float = math.nan
    """e* (°C) the flag was judged against: mean ``decision_e_star``, else
    :data:`DEFAULT_FLAG_E_STAR` (NaN without predictions)."""
    one_step_mae: float = math.nan
    """Mean |predicted − realised| zone temperature one step ahead, °C (NaN: no prediction)."""
    flag_precision: float = math.nan
    """Flagged zone-steps whose error was large / flagged zone-steps (NaN if none flagged)."""
    flag_recall: float = math.nan
    """Flagged large errors / large errors (NaN if no error was large)."""
    flag_accuracy: float = math.nan
    """Zone-steps where the flag matched "error > e*" / zone-steps judged."""
    flag_positives: float = math.nan
    """Zone-steps with error > e*, total over episodes."""
    flag_count: float = math.nan
    """Flagged zone-steps, total over episodes."""
    flag_n: float = math.nan
    """Zone-steps judged (finite prediction and realised temperature), total over episodes."""
    violation_rate_paper: float = math.nan
    """The paper's violation metric (:func:`paper_violation_rate`): occupied zone-steps with
    violation > tolerance over all zone-steps."""
    fallback_reason_rates: tuple[tuple[str, float], ...] = ()
    """``(reason, fraction of steps)`` per fallback reason but ``"none"``; empty for an agent
    that reports no reasons (see the module docstring)."""

    def fallback_reason_rate(self, reason: str) -> float:
        """The fraction of steps that fell back for ``reason`` (NaN if it was not recorded)."""
        return dict(self.fallback_reason_rates).get(reason, math.nan)

    def to_dict(self) -> dict[str, float | int]:
        """Flat mapping; the per-zone tuple becomes ``discomfort_kh_zone<z>`` keys and the
        fallback reasons ``fallback_<reason>_rate`` keys."""
        out = asdict(self)
        per_zone = out.pop("discomfort_kh_per_zone")
        for z, value in enumerate(per_zone, start=1):
            out[f"discomfort_kh_zone{z}"] = value
        for reason, rate in out.pop("fallback_reason_rates"):
            out[f"fallback_{reason}_rate"] = rate
        return out


@dataclass(frozen=True)
class Comparison:
    """An evaluation relative to a baseline (the building's ``DefaultSchedule``)."""

    energy_ratio_vs_default: float
    """``energy_kwh / baseline.energy_kwh`` (0.8 = 20 % less energy; NaN if baseline is 0)."""
    discomfort_ratio_vs_default: float
    """``discomfort_kh / baseline.discomfort_kh`` (NaN if the baseline has no discomfort)."""
    violation_rate_delta_vs_default: float
    """``violation_rate_occupied - baseline.violation_rate_occupied`` (fraction, signed)."""
    reward_delta_vs_default: float
    """``cumulative_reward - baseline.cumulative_reward`` (positive = better)."""

    def to_dict(self) -> dict[str, float]:
        """Flat mapping of the fields."""
        return asdict(self)


def zone_columns(log: pd.DataFrame, prefix: str) -> list[str]:
    """The per-zone columns ``<prefix>_1, <prefix>_2, ...`` of ``log``, in zone order."""
    pattern = re.compile(rf"^{re.escape(prefix)}_(\d+)$")
    found = sorted((int(m.group(1)), c) for c in log.columns if (m := pattern.match(str(c))))
    return [c for _, c in found]


def compute_metrics(
    log: pd.DataFrame,
    *,
    step_hours: float,
    floor_area_m2: float,
    tolerance: float = DEFAULT_TOLERANCE_K,
) -> Metrics:
    """Summary metrics of a per-step log.

    Args:
        log: one row per step, the columns of the module docstring; ``comfort_violation_<z>``
            and ``occupied_<z>`` for each zone z = 1..n_zones.
        step_hours: the step length Δt in hours (the env's ``step_hours``,
            :data:`envs.rules.STEP_HOURS`).
        floor_area_m2: conditioned floor area for ``energy_kwh_per_m2``.
        tolerance: K; a zone-step violates when its violation exceeds this (≥ 0).

    Returns:
        The :class:`Metrics` of the log.
    """
    missing = [c for c in _REQUIRED if c not in log.columns]
    violation_cols = zone_columns(log, "comfort_violation")
    occupied_cols = zone_columns(log, "occupied")
    if missing or not violation_cols or len(occupied_cols) != len(violation_cols):
        raise ValueError(
            f"the log lacks columns {missing or ''} or per-zone comfort_violation_<z>/"
            f"occupied_<z> columns (found {violation_cols}, {occupied_cols}); build it with "
            f"clue_gym.harness.evaluate or give one column per zone for both"
        )
    tolerance = check_tolerance(tolerance)
    if step_hours <= 0 or floor_area_m2 <= 0:
        raise ValueError("step_hours and floor_area_m2 must be > 0")
    n_episodes = int(log["episode"].nunique())
    violation = log[violation_cols].to_numpy(dtype=float)  # (n_steps, n_zones)
    occupied = log[occupied_cols].to_numpy(dtype=bool)
    violating = violation > tolerance
    n_occupied = int(occupied.sum())
    kh_per_zone = violation.sum(axis=0) * step_hours / max(n_episodes, 1)
    energy = float(log["energy_kwh"].sum()) / max(n_episodes, 1)
    times = log["decision_ms"].to_numpy(float) if "decision_ms" in log else np.array([np.nan])
    return Metrics(
        n_episodes=n_episodes,
        n_steps=len(log),
        cumulative_reward=float(log["reward"].sum()) / max(n_episodes, 1),
        energy_kwh=energy,
        energy_kwh_per_m2=energy / floor_area_m2,
        violation_rate_occupied=(
            float((violating & occupied).sum()) / n_occupied if n_occupied else math.nan
        ),
        violation_rate=float(violating.mean()) if violating.size else math.nan,
        violation_rate_paper=paper_violation_rate(
            float((violating & occupied).sum()) / n_occupied if n_occupied else math.nan,
            n_occupied / violating.size if violating.size else math.nan,
        ),
        discomfort_kh=float(kh_per_zone.sum()),
        discomfort_occupied_kh=float((violation * occupied).sum())
        * step_hours
        / max(n_episodes, 1),
        discomfort_kh_per_zone=tuple(float(v) for v in kh_per_zone),
        decision_ms_mean=_stat(times, np.mean),
        decision_ms_median=_stat(times, np.median),
        decision_ms_p95=_stat(times, lambda t: np.percentile(t, 95)),
        fallback_rate=_mean_of(log, "decision_fallback"),
        clipped_actions=_per_episode(log, "clipped_actions", n_episodes),
        setpoint_conflicts=_per_episode(log, "setpoint_conflicts", n_episodes),
        tolerance=float(tolerance),
        learn_ms_mean=_stat(
            log["decision_learn_ms"].to_numpy(float) if "decision_learn_ms" in log else times[:0],
            np.mean,
        ),
        **_flag_quality(log),
        fallback_reason_rates=_reason_rates(log),
    )


def compare(metrics: Metrics, baseline: Metrics) -> Comparison:
    """``metrics`` relative to ``baseline`` (ratios for energy and K·h, deltas otherwise)."""
    return Comparison(
        energy_ratio_vs_default=_ratio(metrics.energy_kwh, baseline.energy_kwh),
        discomfort_ratio_vs_default=_ratio(metrics.discomfort_kh, baseline.discomfort_kh),
        violation_rate_delta_vs_default=(
            metrics.violation_rate_occupied - baseline.violation_rate_occupied
        ),
        reward_delta_vs_default=metrics.cumulative_reward - baseline.cumulative_reward,
    )


def metrics_from_dict(values: Mapping[str, float | int]) -> Metrics:
    """Inverse of :meth:`Metrics.to_dict` (e.g. to read a result JSON back).

    None (a result JSON's NaN) reads as NaN; fields a record written before them lacks (the
    flag's quality, the fallback reasons) read as NaN and no reasons.

    Raises:
        ValueError: a key that is no metric (the message names it).
    """
    values = {k: (math.nan if v is None else v) for k, v in values.items()}
    zones = sorted(k for k in values if k.startswith("discomfort_kh_zone"))
    per_zone = tuple(float(values.pop(k)) for k in sorted(zones, key=lambda k: int(k[18:])))
    reasons = tuple(
        (m.group(1), float(values.pop(k))) for k in list(values) if (m := _REASON_KEY.match(k))
    )
    unknown = sorted(set(values) - {f.name for f in fields(Metrics)})
    if unknown:
        raise ValueError(
            f"not metrics of clue_gym.metrics.Metrics: {unknown}; pass the dict "
            f"Metrics.to_dict() wrote (a result JSON's 'metrics')"
        )
    return Metrics(
        discomfort_kh_per_zone=per_zone,
        fallback_reason_rates=reasons,
        **values,  # type: ignore[arg-type]
    )


def _stat(values: np.ndarray, fn) -> float:
    finite = values[np.isfinite(values)]
    return float(fn(finite)) if finite.size else math.nan


def _mean_of(log: pd.DataFrame, column: str) -> float:
    if column not in log:
        return math.nan
    values = pd.to_numeric(log[column], errors="coerce").astype(float)
    return float(values.mean()) if values.notna().any() else math.nan


def _per_episode(log: pd.DataFrame, column: str, n_episodes: int) -> float:
    if column not in log:
        return math.nan
    return float(log[column].sum()) / max(n_episodes, 1)


def _ratio(value: float, reference: float) -> float:
    return value / reference if reference and math.isfinite(reference) else math.nan


def _flag_quality(log: pd.DataFrame) -> dict[str, float]:
    """The flag fields of :class:`Metrics` (all NaN without prediction columns)."""
    predicted_cols = zone_columns(log, "decision_predicted_temperature")
    realised_cols = zone_columns(log, "zone_temperature")
    flagged_cols = zone_columns(log, "decision_flagged")
    if not predicted_cols:
        return {}
    if len(realised_cols) != len(predicted_cols) or len(flagged_cols) != len(predicted_cols):
        raise ValueError(
            f"the log has {len(predicted_cols)} decision_predicted_temperature_<z> columns but "
            f"{len(realised_cols)} zone_temperature_<z> and {len(flagged_cols)} "
            f"decision_flagged_<z>; log one of each per zone (clue_gym.harness.evaluate does)"
        )
    predicted = log[predicted_cols].apply(pd.to_numeric, errors="coerce").to_numpy(float)
    realised = log[realised_cols].to_numpy(float)
    flagged = _bools(log[flagged_cols])  # (n_steps, n_zones)
    e_star = (
        pd.to_numeric(log["decision_e_star"], errors="coerce").to_numpy(float)
        if "decision_e_star" in log
        else np.full(len(log), DEFAULT_FLAG_E_STAR)
    )
    e_star = np.where(np.isfinite(e_star), e_star, DEFAULT_FLAG_E_STAR)
    judged = np.isfinite(predicted) & np.isfinite(realised)
    error = np.abs(predicted - realised)[judged]
    large = error > np.broadcast_to(e_star[:, None], judged.shape)[judged]
    flag = flagged[judged]
    n, count, positives = int(judged.sum()), int(flag.sum()), int(large.sum())
    hits = int((flag & large).sum())
    return {
        "flag_e_star": float(e_star.mean()) if len(e_star) else math.nan,
        "one_step_mae": float(error.mean()) if n else math.nan,
        "flag_precision": hits / count if count else math.nan,
        "flag_recall": hits / positives if positives else math.nan,
        "flag_accuracy": float((flag == large).mean()) if n else math.nan,
        "flag_positives": float(positives),
        "flag_count": float(count),
        "flag_n": float(n),
    }


def _bools(frame: pd.DataFrame) -> np.ndarray:
    """Bool columns as ``(n_rows, n_cols)`` bool, also as read back from CSV text ("True",
    "False"); blanks and anything else are False."""
    if all(dtype.kind == "b" for dtype in frame.dtypes):
        return frame.to_numpy(bool)
    text = frame.astype(str).apply(lambda column: column.str.lower())
    return text.isin(("true", "1", "1.0")).to_numpy(bool)


def _reason_rates(log: pd.DataFrame) -> tuple[tuple[str, float], ...]:
    """``(reason, fraction of steps)`` per fallback reason but ``"none"``; ``()`` without a
    ``decision_fallback_reason`` column."""
    if "decision_fallback_reason" not in log:
        return ()
    reasons = log["decision_fallback_reason"].astype(str)
    return tuple(
        (reason, float((reasons == reason).mean()) if len(log) else math.nan)
        for reason in FALLBACK_REASONS
        if reason != "none"
    )
