"""When and which way agents leave the comfort band: ``python -m leaderboard.violations``.

``python -m leaderboard.violations --suite paper --city Pittsburgh --period jul`` prints, for
each agent of that city-period with a per-step log (the job's ``.log.csv.gz``, written by the
run but not committed: a fresh checkout reruns the jobs to get them back), the occupied
zone-steps too cold and too warm by hour of the day, as a percentage of that hour's occupied
zone-steps, over every seed it has. The building's schedule has no stored log (a rule-based
job keeps none); it is rerun here, which takes a second. A diagnosis, not a tuning tool: the
months it reads are the ones the leaderboard reports.
"""

from __future__ import annotations

import argparse
import gzip
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from envs import N_ZONES

__all__ = ["hourly_violations", "main"]


def hourly_violations(log: pd.DataFrame, tolerance: float = 0.01) -> pd.DataFrame:
    """Occupied zone-steps below and above the band per hour of the day.

    Args:
        log: a per-step log with ``timestamp``, ``zone_temperature_<z>``, ``occupied_<z>``,
            ``comfort_low`` and ``comfort_high``.
        tolerance: K beyond the band that counts (the leaderboard's 0.01 K).

    Returns:
        Rows per hour with occupied zone-steps: ``occupied``, ``cold``, ``warm`` (counts).
    """
    zones = range(1, N_ZONES + 1)
    temps = log[[f"zone_temperature_{z}" for z in zones]].to_numpy(float)
    occupied = log[[f"occupied_{z}" for z in zones]].to_numpy(bool)
    low = log["comfort_low"].to_numpy(float)[:, None]
    high = log["comfort_high"].to_numpy(float)[:, None]
    hour = pd.to_datetime(log["timestamp"]).dt.hour.to_numpy()
    frame = pd.DataFrame(
        {
            "hour": hour,
            "occupied": occupied.sum(1),
            "cold": ((temps < low - tolerance) & occupied).sum(1),
            "warm": ((temps > high + tolerance) & occupied).sum(1),
        }
    )
    table = frame.groupby("hour").sum()
    return table[table["occupied"] > 0]


def _schedule_log(env_id: str, period: str) -> pd.DataFrame:
    from clue_gym.harness import evaluate, parse_period

    return evaluate(
        "default-schedule", env_id, period=parse_period(period), baseline=False, progress=False
    ).log


def _table(labels: dict[str, list[pd.DataFrame]]) -> str:
    """One row per label and direction: % of each hour's occupied zone-steps, and of all."""
    rows = {}
    for label, logs in labels.items():
        total = pd.concat([hourly_violations(log) for log in logs]).groupby(level=0).sum()
        for kind in ("cold", "warm"):
            share = 100.0 * total[kind] / total["occupied"]
            share.index = [f"{h:02d}" for h in share.index]
            share["all"] = 100.0 * total[kind].sum() / total["occupied"].sum()
            rows[f"{label} ({len(logs)}) {kind}"] = share
    return pd.DataFrame(rows).T.to_string(float_format=lambda v: f"{v:.1f}")


def main(argv: Sequence[str] | None = None) -> None:
    from leaderboard.jobs import LOG_SUFFIX
    from leaderboard.runner import DEFAULT_OUT, suite_records
    from leaderboard.suite import load_suite

    parser = argparse.ArgumentParser(
        prog="python -m leaderboard.violations", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--suite", default="paper", help="Suite name or YAML (default: paper).")
    parser.add_argument("--city", default="Pittsburgh", help="City key (default: Pittsburgh).")
    parser.add_argument("--period", default="jul", help="The suite's period (default: jul).")
    parser.add_argument("--out", default=str(DEFAULT_OUT), help="Results root.")
    parser.add_argument("--labels", nargs="*", help="Only these labels (default: all with logs).")
    args = parser.parse_args(argv)
    suite = load_suite(args.suite)
    directory = Path(args.out) / suite.name
    logs: dict[str, list[pd.DataFrame]] = {}
    without: set[str] = set()
    env_id = None
    for record in suite_records(suite, directory):
        job = record.get("job", {})
        if record.get("status") != "ok" or job.get("kind") != "episode" or record.get("sweep"):
            continue
        if not job["env_id"].split("-")[2] == args.city or job["period"] != args.period:
            continue
        env_id = job["env_id"]
        label = str(record.get("label") or job["agent"])
        if args.labels and label not in args.labels:
            continue
        path = directory / f"{record['key']}{LOG_SUFFIX}"
        if path.is_file():
            with gzip.open(path, "rt") as handle:
                logs.setdefault(label, []).append(pd.read_csv(handle, comment="#"))
        else:
            without.add(label)
    if env_id is None:
        parser.error(f"no finished episode of {args.city}, {args.period} in {directory}")
    if not args.labels or "default-schedule" in args.labels:
        logs = {"default-schedule": [_schedule_log(env_id, args.period)], **logs}
    print(
        f"occupied zone-steps outside the band by hour of the day, % of that hour's occupied "
        f"zone-steps: {args.city}, {args.period} ({directory})"
    )
    print(_table(logs))
    missing = sorted(without - set(logs) - {"default-schedule"})
    if missing:
        print(
            f"no per-step logs for: {', '.join(missing)} (logs are not committed; rerun those "
            f"jobs, e.g. `clue-gym leaderboard --suite {suite.name} --no-resume --only ...`)"
        )


if __name__ == "__main__":
    main()
