"""The sim2real table: each agent on EnergyPlus beside the same agent on the RC world.

For every episode on a ``CLUE-5Zone-<City>-EnergyPlus-v0`` id the table pairs it with the
episode of the same agent, city, period and seed on the city's RC id
(``CLUE-5Zone-<City>-v0``), and reports both and the difference (EnergyPlus − RC): the
occupied violation rate, the paper's all-step rate (:func:`clue_gym.metrics.
paper_violation_rate`), kWh and the cumulative reward. A label's RC twin is the label
without its ``(RC history)`` suffix: a model fitted on the RC world's history and deployed on
EnergyPlus is compared with the same agent on the RC world, where its history is that world's
anyway. An EnergyPlus episode without an RC twin is listed under the table.

Written by ``clue-gym report`` (``sim2real.csv`` / ``sim2real.md``) for any suite with
EnergyPlus episodes (``leaderboard/suites/sim2real.yaml``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import pandas as pd

from leaderboard.aggregate import episode_frame

__all__ = ["RC_HISTORY", "sim2real_frame", "sim2real_markdown"]

RC_HISTORY = " (RC history)"
"""The label suffix of an agent fitted on the RC world's history, deployed on EnergyPlus."""
_METRICS = (
    ("violation_rate_occupied", "occupied viol. %", 100.0),
    ("violation_rate_paper", "all-step viol. %", 100.0),
    ("energy_kwh", "kWh", 1.0),
    ("cumulative_reward", "reward", 1.0),
)


def sim2real_frame(records: Iterable[Mapping[str, Any]]) -> tuple[pd.DataFrame, list[str]]:
    """``(table, keys of EnergyPlus episodes without an RC twin)``: one row per EnergyPlus
    episode with ``<metric>_rc``, ``<metric>_energyplus`` and ``<metric>_delta``."""
    from clue_gym.registration import CITY_OF_ID, ENERGYPLUS_IDS

    frame = episode_frame(records)
    if frame.empty:
        return pd.DataFrame(), []
    on_energyplus = frame["env_id"].isin(ENERGYPLUS_IDS)
    rc = frame[~on_energyplus].copy()
    rc["city_key"] = rc["env_id"].map(CITY_OF_ID)
    twins = rc.set_index(["label", "city_key", "period", "seed"])
    rows, unpaired = [], []
    for _, run in frame[on_energyplus].iterrows():
        label = str(run["label"])
        base = label.removesuffix(RC_HISTORY)
        key = (base, CITY_OF_ID[run["env_id"]], run["period"], run["seed"])
        if key not in twins.index:
            unpaired.append(str(run["key"]))
            continue
        twin = twins.loc[key]
        twin = twin.iloc[0] if isinstance(twin, pd.DataFrame) else twin
        row: dict[str, Any] = {
            "label": label,
            "city": key[1],
            "period": run["period"],
            "seed": run["seed"],
        }
        for metric, _, _ in _METRICS:
            ours, theirs = float(run[metric]), float(twin[metric])
            row[f"{metric}_rc"], row[f"{metric}_energyplus"] = theirs, ours
            row[f"{metric}_delta"] = ours - theirs
        rows.append(row)
    return pd.DataFrame(rows), unpaired


def sim2real_markdown(table: pd.DataFrame, unpaired: list[str]) -> str:
    """The table as markdown: per city and period, each agent's RC / EnergyPlus / Δ."""
    lines = [
        "Each cell: RC world / EnergyPlus / difference (EnergyPlus − RC); seed 0 unless "
        "several seeds are listed.",
        "",
    ]
    header = "| city | period | agent | seed | " + " | ".join(n for _, n, _ in _METRICS) + " |"
    lines += [header, "|" + "---|" * (4 + len(_METRICS))]
    for _, row in table.sort_values(["city", "period", "label", "seed"]).iterrows():
        cells = []
        for metric, _, scale in _METRICS:
            rc, ep, delta = (row[f"{metric}_{p}"] * scale for p in ("rc", "energyplus", "delta"))
            digits = 0 if metric == "energy_kwh" else 1
            cells.append(f"{rc:.{digits}f} / {ep:.{digits}f} / {delta:+.{digits}f}")
        lines.append(
            f"| {row['city']} | {row['period']} | {row['label']} | {row['seed']} | "
            + " | ".join(cells)
            + " |"
        )
    if unpaired:
        lines += ["", "EnergyPlus episodes without an RC twin (left out):", ""]
        lines += [f"- `{key}`" for key in unpaired]
    return "\n".join(lines) + "\n"
