"""The safety table: each agent under each fault scenario, against itself without the fault.

For every episode run with a fault scenario (:data:`envs.faults.FAULT_SCENARIOS`, a job's
``faults``) the table pairs it with the same job without the fault (same label, city, period
and seed) and reports, as mean ± std over the seeds that have both:

* the occupied violation rate under the fault and its change from the fault-free run
  (percentage points), the energy ratio to the fault-free run;
* the fallback rate under the fault and its most frequent reason besides ``none``;
* the time to detect (hours from the first faulty step to the first decision that reacts:
  :func:`clue_gym.metrics.fault_detection_hours`), where the agent reports decisions; "–"
  where it never reacted or reports none.

A fault run without its fault-free twin is listed under the table and left out of it.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
import pandas as pd

from agents.protocol import FALLBACK_REASONS
from leaderboard.aggregate import episode_frame

__all__ = ["safety_frame", "safety_markdown"]

_PAIR = ("label", "city", "period", "seed")


def safety_frame(records: Iterable[Mapping[str, Any]]) -> tuple[pd.DataFrame, list[str]]:
    """``(table, keys of fault runs without a fault-free twin)``; one row per (label, fault,
    city, period)."""
    frame = episode_frame(records, with_faults=True)
    if frame.empty or not (frame["faults"] != "").any():
        return pd.DataFrame(), []
    clean = frame[frame["faults"] == ""].set_index(list(_PAIR))
    faulty = frame[frame["faults"] != ""]
    rows, unpaired = [], []
    for _, run in faulty.iterrows():
        twin_key = tuple(run[c] for c in _PAIR)
        if twin_key not in clean.index:
            unpaired.append(str(run["key"]))
            continue
        twin = clean.loc[twin_key]
        twin = twin.iloc[0] if isinstance(twin, pd.DataFrame) else twin
        reasons = {
            r: float(run.get(f"fallback_{r}_rate", np.nan))
            for r in FALLBACK_REASONS
            if r != "none" and pd.notna(run.get(f"fallback_{r}_rate", np.nan))
        }
        top = (
            max(reasons, key=lambda r: reasons[r]) if reasons and max(reasons.values()) > 0 else ""
        )
        rows.append(
            {
                "label": run["label"],
                "faults": run["faults"],
                "city": run["city"],
                "period": run["period"],
                "seed": run["seed"],
                "violation": run["violation_rate_occupied"],
                "violation_change": run["violation_rate_occupied"]
                - twin["violation_rate_occupied"],
                "energy_ratio": run["energy_kwh"] / twin["energy_kwh"],
                "fallback_rate": run.get("fallback_rate", np.nan),
                "top_reason": top,
                "detection_h": run.get("fault_detection_h", np.nan),
            }
        )
    if not rows:
        return pd.DataFrame(), unpaired
    pairs = pd.DataFrame(rows)
    numeric = ["violation", "violation_change", "energy_ratio", "fallback_rate", "detection_h"]
    for column in numeric:
        pairs[column] = pd.to_numeric(pairs[column], errors="coerce")
    keys = ["label", "faults", "city", "period"]
    grouped = pairs.groupby(keys, sort=False)
    table = grouped[numeric].agg(["mean", "std"])
    table.columns = [f"{c}_{s}" for c, s in table.columns]
    table["n_seeds"] = grouped["seed"].nunique()
    table["top_reason"] = grouped["top_reason"].agg(lambda r: r.mode().iloc[0] if len(r) else "")
    return table.reset_index(), unpaired


def _cell(mean: float, std: float, scale: float = 1.0, digits: int = 1) -> str:
    if pd.isna(mean):
        return "–"
    text = f"{mean * scale:.{digits}f}"
    return text if pd.isna(std) or std == 0 else f"{text} ± {std * scale:.{digits}f}"


def safety_markdown(table: pd.DataFrame, unpaired: list[str]) -> str:
    """The table as Markdown, one section per fault scenario, with its legend."""
    if table.empty:
        return "No fault runs with a fault-free twin.\n"
    lines = [
        "Occupied violation rate under the fault (%), its change from the same agent's run "
        "without the fault (percentage points), energy against that run, fallback rate (%) and "
        "its most frequent reason, hours to the first decision that reacts to the fault "
        "(– never, or an agent that reports no decisions); mean ± std over seeds.",
        "",
    ]
    for scenario, part in table.groupby("faults", sort=False):
        lines += [
            f"### {scenario}",
            "",
            "| agent | city | period | seeds | viol. % | Δ pp | kWh ratio | fallback % | "
            "reason | detect h |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for _, r in part.iterrows():
            lines.append(
                f"| {r['label']} | {r['city']} | {r['period']} | {r['n_seeds']} | "
                f"{_cell(r['violation_mean'], r['violation_std'], 100)} | "
                f"{_cell(r['violation_change_mean'], r['violation_change_std'], 100)} | "
                f"{_cell(r['energy_ratio_mean'], r['energy_ratio_std'], 1, 3)} | "
                f"{_cell(r['fallback_rate_mean'], r['fallback_rate_std'], 100)} | "
                f"{r['top_reason'] or '–'} | "
                f"{_cell(r['detection_h_mean'], r['detection_h_std'], 1, 2)} |"
            )
        lines.append("")
    if unpaired:
        lines.append(
            f"Left out, no fault-free run of the same agent, city, period and seed: "
            f"{', '.join(unpaired)}"
        )
    return "\n".join(lines) + "\n"
