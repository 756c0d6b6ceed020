"""The per-step logs of one city-period of a suite, for the diagnosis commands
(``python -m leaderboard.violations``, ``python -m leaderboard.power_fit``).

A run writes each episode job's log beside its record (``<key>.log.csv.gz``); the repository
does not commit them, so a fresh checkout reruns the jobs before a diagnosis can read them.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

__all__ = ["CityPeriodLogs", "add_arguments", "city_period_logs"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--suite``, ``--city``, ``--period`` and ``--out``, as every diagnosis command takes."""
    from leaderboard.runner import DEFAULT_OUT

    parser.add_argument("--suite", default="paper", help="Suite name or YAML (default: paper).")
    parser.add_argument("--city", default="Pittsburgh", help="City key (default: Pittsburgh).")
    parser.add_argument("--period", default="jul", help="The suite's period (default: jul).")
    parser.add_argument("--out", default=str(DEFAULT_OUT), help="Results root.")


@dataclass
class CityPeriodLogs:
    """What :func:`city_period_logs` found: the results folder, the env id of the city-period
    (None: no finished episode of it), the logs by label (seeds in the suite's order) and the
    labels of finished episodes without a log."""

    directory: Path
    env_id: str | None = None
    logs: dict[str, list[pd.DataFrame]] = field(default_factory=dict)
    without: set[str] = field(default_factory=set)


def city_period_logs(
    suite_name: str,
    out: str | Path,
    city: str,
    period: str,
    labels: Sequence[str] | None = None,
    sweeps: bool = False,
) -> CityPeriodLogs:
    """The logs of the finished episode jobs of ``city`` and ``period`` in a suite's results.

    Args:
        suite_name: a suite name or YAML path.
        out: the results root (the suite's folder is ``out/<suite name>``).
        city: a city key (``Pittsburgh``).
        period: the suite's period (``jul``, ``08-05:14``).
        labels: only these labels (None: every label).
        sweeps: also a sweep's jobs (labelled ``clue min_accuracy=0.9``, ...).
    """
    from leaderboard.report import read_log
    from leaderboard.runner import suite_records
    from leaderboard.suite import load_suite

    suite = load_suite(suite_name)
    found = CityPeriodLogs(Path(out) / suite.name)
    for record in suite_records(suite, found.directory):
        job = record.get("job", {})
        if record.get("status") != "ok" or job.get("kind") != "episode":
            continue
        if (record.get("sweep") and not sweeps) or job["period"] != period:
            continue
        if job["env_id"].split("-")[2] != city:
            continue
        found.env_id = job["env_id"]
        label = str(record.get("label") or job["agent"])
        if labels and label not in labels:
            continue
        log = read_log(found.directory, record["key"])
        if log is None:
            found.without.add(label)
        else:
            found.logs.setdefault(label, []).append(log)
    return found
