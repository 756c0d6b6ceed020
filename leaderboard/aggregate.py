"""Aggregate episode job records: one row per (city, period, label), mean ± std over seeds.

:func:`episode_frame` flattens records (one row per job: identity, metrics, comparison);
:func:`aggregate` groups it; :func:`markdown_tables` prints one Markdown table per
city-period with the :data:`TABLE_COLUMNS`, then two suite-wide tables, one row per agent and
city-period: the flag's quality (:data:`FLAG_COLUMNS`: precision, recall, accuracy against e*,
one-step MAE) and the fallback reasons' rates (:func:`suite_tables`); every table is built by
:func:`table_lines` from a column list. :func:`write_tables` writes ``leaderboard.csv`` (every
metric's ``_mean`` and ``_std``) and ``leaderboard.md`` beside the job files.

Every table is of one world: :func:`check_one_world` refuses records of two worlds (two
fingerprints for one env id, or two buildings, sizing tables or versions across cities) and
records with no fingerprint; each row carries its ``world`` (label) and ``world_digest``, and
each Markdown table names its world under its heading.

Conventions: std is the population std over seeds (``ddof=0``, as the Table 2 function), a
cell shows ``mean ± std`` when there are two or more seeds and the mean alone for one; NaN
(e.g. no fallback reported) shows as ``–``. Rows keep the suite's order.
"""

from __future__ import annotations

import functools
import math
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from clue_gym.metrics import column_legend

__all__ = [
    "FLAG_COLUMNS",
    "TABLE_COLUMNS",
    "MixedWorldsError",
    "aggregate",
    "check_one_world",
    "episode_frame",
    "markdown_tables",
    "suite_tables",
    "table_lines",
    "write_tables",
]

GROUP = ("city", "period", "label")
_SHARED = ("world_version", "kernel_version", "building_sha256", "sizing_sha256")
"""The world's parts every city of one table shares (only the weather differs by city)."""
TABLE_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("cumulative_reward", "reward", "num"),
    ("violation_rate_occupied", "viol. occ. %", "pct"),
    ("violation_rate_paper", "viol. paper %", "pct"),
    ("violation_rate", "viol. all %", "pct"),
    ("discomfort_kh", "K·h", "num"),
    ("energy_kwh", "kWh", "num"),
    ("energy_ratio_vs_default", "kWh / default", "ratio"),
    ("decision_ms_mean", "decision ms", "num"),
    ("fallback_rate", "fallback %", "pct"),
)
"""(metric, header, format) of the Markdown tables."""
FLAG_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("flag_precision", "precision", "ratio"),
    ("flag_recall", "recall", "ratio"),
    ("flag_accuracy", "accuracy", "ratio"),
    ("one_step_mae", "one-step MAE °C", "ratio"),
    ("flag_e_star", "e* °C", "ratio"),
    ("flag_positives", "errors > e*", "num"),
    ("flag_count", "flagged", "num"),
    ("flag_n", "zone-steps", "num"),
)
"""(metric, header, format) of the flag-quality table (:mod:`clue_gym.metrics`)."""
_FORMATS = {"num": "{:.1f}", "pct": "{:.1f}", "ratio": "{:.3f}"}
_REASON_RATE = re.compile(r"^fallback_\w+_rate$")
_FLAG_HEADING = (
    "## Flag quality\n\n"
    "The confidence filter's flag (σ > ε) against the episode's own one-step errors: precision, "
    'recall and accuracy for "|predicted − realised| > e*" over the zone-steps with a '
    "prediction; the counts are each job's totals (all its episodes), e* is the one the "
    "agent reported (0.5 °C where it reports none).\n"
)
_REASONS_HEADING = (
    "## Fallback reasons\n\n"
    "Share of steps that fell back, in all and by reason (agents.protocol.FALLBACK_REASONS).\n"
)


class MixedWorldsError(ValueError):
    """Records of two worlds (or with none) given to one table; the message names both."""


def check_one_world(records: Iterable[Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """The world of each env id among the successful ``records``, checked to be one world.

    Returns:
        ``{env_id: record["world"]}``.

    Raises:
        MixedWorldsError: a record with no world fingerprint, two fingerprints for one env id,
            or two values of a part every city of one engine shares (building, sizing table,
            versions). The RC world and EnergyPlus's (``engine``) are two engines, each a
            world of its own env ids: a suite may hold both (the sim2real suite), its tables
            keep them apart (:func:`episode_frame`'s ``city``).
    """
    worlds: dict[str, dict[str, Any]] = {}
    keys: dict[str, str] = {}
    firsts: dict[str, str] = {}  # engine -> its first env id
    fix = "rerun the stale jobs (clue-gym leaderboard resumes them) or move their files away"
    for record in records:
        if record.get("status") != "ok":
            continue
        key, world = str(record.get("key", "?")), record.get("world")
        if not isinstance(world, Mapping) or not isinstance(world.get("digest"), str):
            raise MixedWorldsError(
                f"job file {key} records no world fingerprint (written before World v1): "
                f"{fix}, or stamp it with `python -m leaderboard.stamp_world FOLDER`"
            )
        env_id = str(record.get("job", {}).get("env_id", ""))
        same_env = env_id if env_id in worlds else None
        clash = same_env if same_env and worlds[same_env]["digest"] != world["digest"] else None
        first = firsts.get(str(world.get("engine", "rc")))
        if clash is None and first is not None:
            shared = worlds[first]
            clash = first if any(shared.get(p) != world.get(p) for p in _SHARED) else None
        if clash is not None:
            old = worlds[clash]
            raise MixedWorldsError(
                f"results of two worlds in one table: {key} is of {world.get('label')} "
                f"(sha256 {world['digest'][:16]}…), {keys[clash]} of {old.get('label')} "
                f"(sha256 {str(old.get('digest'))[:16]}…); {fix}"
            )
        worlds.setdefault(env_id, dict(world))
        keys.setdefault(env_id, key)
        firsts.setdefault(str(world.get("engine", "rc")), env_id)
    return worlds


def episode_frame(records: Iterable[Mapping[str, Any]], with_faults: bool = False) -> pd.DataFrame:
    """One row per successful episode record: ``key, label, agent, city, period, seed,
    env_id, world, world_digest, in_sweep, sweep_keys`` (the swept fields, comma-joined),
    ``faults`` (the fault scenario, "" for none) and the metrics and comparison fields.
    Episodes run with a fault scenario are left out unless ``with_faults`` (they belong to the
    safety table, :mod:`leaderboard.safety`, not beside the fault-free ones).

    Raises:
        MixedWorldsError: the records are not of one world (:func:`check_one_world`).
    """

    records = list(records)
    check_one_world(records)
    rows = []
    for record in records:
        job = record.get("job", {})
        if record.get("status") != "ok" or job.get("kind") != "episode":
            continue
        if job.get("faults") and not with_faults:
            continue
        row = {
            "key": record["key"],
            "label": record.get("label") or job["agent"],
            "agent": job["agent"],
            "city": city_column(job["env_id"]),
            "period": job["period"],
            "seed": job["seed"],
            "env_id": job["env_id"],
            "world": record["world"]["label"],
            "world_digest": record["world"]["digest"],
            "in_sweep": bool(record.get("sweep")),
            "sweep_keys": ",".join(sorted(record.get("sweep") or {})),
            "faults": job.get("faults") or "",
        }
        row.update(record.get("metrics") or {})
        row.update(record.get("comparison") or {})
        if not np.isfinite(float(row.get("violation_rate_paper", math.nan))):
            row["violation_rate_paper"] = _paper_rate(row, job)
        rows.append(row)
    return pd.DataFrame(rows)


def city_column(env_id: str) -> str:
    """The ``city`` of an env id's rows: the city key, with " (EnergyPlus)" for an
    EnergyPlus-backed id, so that a table never pools two engines' episodes."""
    from clue_gym.registration import CITY_OF_ID, ENERGYPLUS_IDS

    city = CITY_OF_ID.get(env_id, env_id)
    return f"{city} (EnergyPlus)" if env_id in ENERGYPLUS_IDS else city


def _paper_rate(row: Mapping[str, Any], job: Mapping[str, Any]) -> float:
    """The paper's violation metric of a record written before it was measured: exact from
    the occupied rate and the period's occupied share, which is the building's schedule and
    the same for every agent (:func:`clue_gym.metrics.paper_violation_rate`)."""
    from clue_gym.metrics import paper_violation_rate

    rate = float(row.get("violation_rate_occupied", math.nan))
    share = _occupied_share(str(job["env_id"]), str(job["period"]))
    return paper_violation_rate(rate, share)


@functools.lru_cache(maxsize=64)
def _occupied_share(env_id: str, period: str) -> float:
    import gymnasium as gym

    from clue_gym.harness import parse_period

    env = gym.make(env_id, period=parse_period(period))
    try:
        return env.unwrapped.occupied_share()  # type: ignore[attr-defined]
    finally:
        env.close()


def aggregate(frame: pd.DataFrame) -> pd.DataFrame:
    """Mean and std (``ddof=0``) over seeds of every numeric column, per (city, period, label).

    Returns:
        Columns ``city, period, label, agent, world, world_digest, n_seeds`` then
        ``<metric>_mean, <metric>_std``.
    """
    if frame.empty:
        return pd.DataFrame(columns=[*GROUP, "agent", "world", "world_digest", "n_seeds"])
    numeric = [
        c
        for c in frame.columns
        if c not in (*GROUP, "seed", "in_sweep") and pd.api.types.is_numeric_dtype(frame[c])
    ]
    grouped = frame.groupby(list(GROUP), sort=False)
    out = grouped[["agent", "world", "world_digest"]].first()
    out["n_seeds"] = grouped["seed"].nunique()
    for column in numeric:
        values = frame[column].astype(float)
        out[f"{column}_mean"] = values.groupby([frame[g] for g in GROUP], sort=False).mean()
        out[f"{column}_std"] = values.groupby([frame[g] for g in GROUP], sort=False).std(ddof=0)
    return out.reset_index()


def cell(mean: float, std: float, n: int, kind: str) -> str:
    """``mean ± std`` (the mean alone for one seed; ``–`` for NaN); ``pct`` scales by 100."""
    if mean is None or not np.isfinite(mean):
        return "–"
    scale = 100.0 if kind == "pct" else 1.0
    fmt = _FORMATS[kind]
    text = fmt.format(mean * scale)
    if n > 1 and std is not None and np.isfinite(std):
        text += " ± " + fmt.format(std * scale)
    return text


def markdown_tables(table: pd.DataFrame, title: str = "") -> str:
    """One Markdown table per (city, period) of an :func:`aggregate` frame, then the suite's
    flag-quality and fallback-reasons tables (:func:`suite_tables`)."""
    parts = [f"# {title}\n"] if title else []
    for (city, period), rows in table.groupby(["city", "period"], sort=False):
        world, digest = rows["world"].iloc[0], rows["world_digest"].iloc[0]
        lines = [
            f"## {city}, {period}\n",
            f"World: {world} (sha256 `{digest}`)\n",
            *table_lines(rows, (("label", "agent"),), TABLE_COLUMNS),
            "",
            column_legend([(m, h) for m, h, _ in TABLE_COLUMNS]) + "; seeds: how many runs "
            "the mean ± std is over (population std)",
        ]
        parts.append("\n".join(lines) + "\n")
    parts += suite_tables(table)
    return "\n".join(parts)


def suite_tables(table: pd.DataFrame) -> list[str]:
    """The suite-wide tables of an :func:`aggregate` frame, one row per agent and city-period
    (grouped by agent): the flag's quality (:data:`FLAG_COLUMNS`) and the fallback reasons
    (``fallback_rate`` and every ``fallback_<reason>_rate`` the records carry, in their
    order). A row whose cells would all be ``–`` (an agent without predictions or reasons, a
    record written before them) is left out, and so is a table with no rows."""
    reasons = tuple(
        (metric, f"{metric[len('fallback_') : -len('_rate')]} %", "pct")
        for metric in (c.removesuffix("_mean") for c in table.columns)
        if _REASON_RATE.match(metric)
    )
    keys = (("label", "agent"), ("city", "city"), ("period", "period"))
    by_agent = table.iloc[np.argsort(pd.factorize(table["label"])[0], kind="stable")]
    parts = []
    for heading, columns, shown in (
        (_FLAG_HEADING, FLAG_COLUMNS, FLAG_COLUMNS),
        (_REASONS_HEADING, (("fallback_rate", "fallback %", "pct"), *reasons), reasons),
    ):
        reported = [f"{metric}_mean" for metric, _, _ in shown if f"{metric}_mean" in table]
        rows = by_agent[by_agent[reported].notna().any(axis=1)] if reported else by_agent[:0]
        if len(rows):
            parts.append("\n".join([heading, *table_lines(rows, keys, columns)]) + "\n")
    return parts


def table_lines(
    rows: pd.DataFrame,
    keys: Sequence[tuple[str, str]],
    columns: Sequence[tuple[str, str, str]],
) -> list[str]:
    """A Markdown table of :func:`aggregate` rows: header, rule and one line per row.

    Args:
        rows: rows of an :func:`aggregate` frame.
        keys: ``(column, header)`` of the rows' identity, shown as text (left-aligned).
        columns: ``(metric, header, format)`` of the cells, :func:`cell` of ``<metric>_mean``
            and ``<metric>_std`` (``–`` where the frame has no such metric).
    """
    header = [h for _, h in keys] + ["seeds"] + [h for _, h, _ in columns]
    lines = [
        "| " + " | ".join(header) + " |",
        "|" + "|".join(["---"] * len(keys) + ["---:"] * (len(header) - len(keys))) + "|",
    ]
    for _, row in rows.iterrows():
        n = int(row["n_seeds"])
        cells = [str(row[k]) for k, _ in keys] + [str(n)]
        cells += [
            cell(row.get(f"{m}_mean", np.nan), row.get(f"{m}_std", np.nan), n, kind)
            for m, _, kind in columns
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def write_tables(
    records: Iterable[Mapping[str, Any]], directory: str | os.PathLike[str], title: str = ""
) -> tuple[pd.DataFrame, str, dict[str, Path]]:
    """Write ``leaderboard.csv`` and ``leaderboard.md`` into ``directory``.

    Returns:
        ``(aggregated frame, markdown text, {"csv": path, "md": path})``.
    """
    records = list(records)
    table = aggregate(episode_frame(records))
    failed = [r for r in records if r.get("status") != "ok"]
    text = markdown_tables(table, title)
    if failed:
        text += "\nFailed jobs (tracebacks in their files):\n\n" + "".join(
            f"- `{r['key']}`: {r.get('error')}\n" for r in failed
        )
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    paths = {"csv": folder / "leaderboard.csv", "md": folder / "leaderboard.md"}
    table.to_csv(paths["csv"], index=False)
    paths["md"].write_text(text)
    return table, text, paths
