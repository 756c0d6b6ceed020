"""``clue-gym report``: a suite's tables and the paper's figures, regenerated from its job files.

:func:`write_report` reads the suite's records in ``<results>/<suite>/`` (only the suite's
own jobs, in its order) and writes, beside them:

* ``leaderboard.csv`` / ``leaderboard.md`` (:mod:`leaderboard.aggregate`);
* ``table2.csv`` / ``.md`` from ``uncertainty`` jobs: per city-month and model, mean ± std
  over seeds (``ddof=0``) of MAE, accuracy, precision, recall (the paper's Table 2);
* ``table3.csv`` / ``.md`` from ``threshold`` jobs: per city-period and e*, mean ± std over
  seeds of ε, accuracy, precision, recall (the paper's Table 3);
* ``sim2real.csv`` / ``.md`` where the suite has EnergyPlus episodes: each beside the same
  job on the RC world (:mod:`leaderboard.sim2real`);
* ``figures/``: ``fig10_violations.png``, ``fig11_energy.png``, ``fig14_decision_time.png``,
  ``fig13_trajectory.png``, and ``fig12_knob_sweep.png`` / ``fig09_data_efficiency.png`` when
  the suite has an ``e_star`` / ``days`` sweep (:mod:`leaderboard.figures`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from leaderboard import figures
from leaderboard.aggregate import cell, episode_frame, write_tables
from leaderboard.jobs import LOG_SUFFIX
from leaderboard.runner import left_out_text, suite_records
from leaderboard.suite import Suite

__all__ = ["read_log", "table_frame", "write_report"]

_BOOL_COLUMNS = re.compile(r"^decision_(fallback|(flagged|distrusted)_\d+)$")
"""The compact log's bool columns."""
_TABLE_METRICS = {
    "uncertainty": ("model", ("mae", "accuracy", "precision", "recall")),
    "threshold": ("e_star", ("epsilon", "accuracy", "precision", "recall")),
}


def write_report(suite: Suite, directory: str | Path) -> list[Path]:
    """Write every table and figure the suite's records support; returns the paths."""
    folder = Path(directory)
    left_out: list[str] = []
    records = suite_records(suite, folder, left_out)
    if left_out:
        print(left_out_text(left_out, suite.name))
    _, _, paths = write_tables(records, folder, f"Leaderboard: suite {suite.name}")
    written = [paths["csv"], paths["md"]]
    for kind, name in (("uncertainty", "table2"), ("threshold", "table3")):
        table = table_frame(records, kind)
        if not table.empty:
            table.to_csv(folder / f"{name}.csv", index=False)
            (folder / f"{name}.md").write_text(table_markdown(table, kind))
            written += [folder / f"{name}.csv", folder / f"{name}.md"]
    from leaderboard.safety import safety_frame, safety_markdown
    from leaderboard.sim2real import sim2real_frame, sim2real_markdown

    for name, title, (table, apart), markdown in (
        ("safety", "Safety table", safety_frame(records), safety_markdown),
        ("sim2real", "Sim2real table", sim2real_frame(records), sim2real_markdown),
    ):
        if table.empty:
            continue
        table.to_csv(folder / f"{name}.csv", index=False)
        (folder / f"{name}.md").write_text(
            f"# {title}: suite {suite.name}\n\n" + markdown(table, apart)
        )
        written += [folder / f"{name}.csv", folder / f"{name}.md"]
    written += _figures(records, folder, suite.figure_labels)
    return written


def read_log(directory: str | Path, key: str) -> pd.DataFrame | None:
    """A job's compact per-step log, or None if it has none."""
    path = Path(directory) / f"{key}{LOG_SUFFIX}"
    if not path.is_file():
        return None
    log = pd.read_csv(path, parse_dates=["timestamp"])
    for column in log.columns:  # CSV text "True"/"False" (blank where not reported)
        if _BOOL_COLUMNS.match(str(column)):
            log[column] = log[column].astype(str).str.lower() == "true"
    return log


def table_frame(records: Iterable[Mapping[str, Any]], kind: str) -> pd.DataFrame:
    """Table 2 (``kind="uncertainty"``) or Table 3 (``"threshold"``): mean and std over seeds.

    Returns:
        Columns ``city, period, label, <row key>, n_seeds, <metric>_mean, <metric>_std``.
    """
    from clue_gym.registration import CITY_OF_ID

    row_key, metrics = _TABLE_METRICS[kind]
    rows = []
    for record in records:
        job = record.get("job", {})
        if record.get("status") != "ok" or job.get("kind") != kind:
            continue
        for row in record.get("table") or []:
            rows.append(
                {
                    "city": CITY_OF_ID.get(job["env_id"], job["env_id"]),
                    "period": job["period"],
                    "label": record.get("label", kind),
                    "seed": job["seed"],
                    **row,
                }
            )
    if not rows:
        return pd.DataFrame()
    frame = pd.DataFrame(rows)
    keys = ["city", "period", "label", row_key]
    grouped = frame.groupby(keys, sort=False)
    out = grouped["seed"].nunique().rename("n_seeds").to_frame()
    for metric in metrics:
        out[f"{metric}_mean"] = grouped[metric].mean()
        out[f"{metric}_std"] = grouped[metric].std(ddof=0)
    return out.reset_index()


def table_markdown(table: pd.DataFrame, kind: str) -> str:
    """One Markdown table per (city, period) of a :func:`table_frame`."""
    row_key, metrics = _TABLE_METRICS[kind]
    title = (
        "Table 2: one-step error and uncertainty flag (σ > ε) for errors > e*"
        if kind == "uncertainty"
        else "Table 3: e* → ε translation, held-out days"
    )
    parts = [f"# {title}\n"]
    for (city, period, label), rows in table.groupby(["city", "period", "label"], sort=False):
        header = [row_key, "seeds", *metrics]
        lines = [
            f"## {city}, {period} ({label})\n",
            "| " + " | ".join(header) + " |",
            "|" + "|".join(["---"] + ["---:"] * (len(header) - 1)) + "|",
        ]
        for _, row in rows.iterrows():
            n = int(row["n_seeds"])
            cells = [str(row[row_key]), str(n)] + [
                cell(row[f"{m}_mean"], row[f"{m}_std"], n, "ratio") for m in metrics
            ]
            lines.append("| " + " | ".join(cells) + " |")
        parts.append("\n".join(lines) + "\n")
    return "\n".join(parts)


def _figures(
    records: Sequence[Mapping[str, Any]], folder: Path, labels: Sequence[str] = ()
) -> list[Path]:
    """The figures; Fig. 10 and 11 show ``labels`` in that order (``()``: every label)."""
    frame = episode_frame(records)
    if frame.empty:
        return []
    out = folder / "figures"
    out.mkdir(exist_ok=True)
    configs = {r["key"]: (r.get("config") or {}).get("agent_config", {}) for r in records}
    main = frame[~frame["in_sweep"]]  # Fig. 10 and 11 show the agents, not the sweep points
    if labels:
        main = main[main["label"].isin(labels)]
        main = main.iloc[np.argsort([labels.index(x) for x in main["label"]], kind="stable")]
    made = [
        figures.per_city_bars(
            main,
            "violation_rate_occupied",
            "occupied violation rate, %",
            out / "fig10_violations.png",
            scale=100.0,
        ),
        figures.per_city_bars(main, "energy_kwh", "HVAC energy, kWh", out / "fig11_energy.png"),
        figures.knob_sweep(frame, configs, out / "fig12_knob_sweep.png"),
        figures.data_efficiency(frame, configs, out / "fig09_data_efficiency.png"),
    ]
    logs = {key: read_log(folder, key) for key in frame["key"]}
    times: dict[str, list[np.ndarray]] = {}
    for key, label in zip(frame["key"], frame["label"], strict=True):
        log = logs[key]
        if log is not None and "decision_ms" in log:
            times.setdefault(label, []).append(log["decision_ms"].to_numpy(float))
    made.append(
        figures.decision_times(
            {k: np.concatenate(v) for k, v in times.items()}, out / "fig14_decision_time.png"
        )
    )
    made.append(_trajectory(frame, logs, records, out / "fig13_trajectory.png"))
    return [p for p in made if p is not None]


def _trajectory(
    frame: pd.DataFrame,
    logs: Mapping[str, pd.DataFrame | None],
    records: Sequence[Mapping[str, Any]],
    path: Path,
) -> Path | None:
    """Fig. 13 for the job whose log has the most fallback steps (CLUE's, typically)."""

    def fallbacks(key: str) -> float:
        log = logs.get(key)
        if log is None or "decision_fallback" not in log:
            return -1.0
        return float(log["decision_fallback"].sum())

    keys = [k for k in frame["key"] if logs.get(k) is not None]
    if not keys:
        return None
    best = max(keys, key=fallbacks)  # ties keep the suite's order
    step_hours = {r["key"]: (r.get("config") or {}).get("step_hours", 0.25) for r in records}
    label = frame.set_index("key").loc[best]
    return figures.trajectory(
        logs[best],
        float(step_hours[best]),
        f"{label['label']}: {label['city']} {label['period']}",
        path,
    )
