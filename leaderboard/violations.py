"""When and which way agents leave the comfort band: ``python -m leaderboard.violations``.

``python -m leaderboard.violations --suite paper --city Pittsburgh --period jul`` prints, for
each agent of that city-period with a per-step log (the job's ``.log.csv.gz``, written by the
run but not committed: a fresh checkout reruns the jobs to get them back), the occupied
zone-steps too cold and too warm by hour of the day, as a percentage of that hour's occupied
zone-steps, over every seed it has. The building's schedule has no stored log (a rule-based
job keeps none); it is rerun here, which takes a second. A diagnosis, not a tuning tool: the
months it reads are the ones the leaderboard reports.

``--by week`` groups by week of the period instead (days 1-7 are week 1), and adds for each
planning agent the share of steps on which some zone fell back, and the mean outdoor
temperature from 05:00 to 08:00 (the night before the first occupied hour): whether a trend
over the month follows the weather or the agent.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import pandas as pd

from envs import N_ZONES

__all__ = ["hourly_violations", "main", "violations_by", "weekly_context"]


BY = ("hour", "week")
MORNING_HOURS = (5, 8)
"""The hours before the first occupied one whose outdoor temperature ``--by week`` prints."""


def _groups(log: pd.DataFrame, by: str) -> pd.Series:
    """Each step's hour of the day, or week of the period (1 for its first 7 days)."""
    stamps = pd.to_datetime(log["timestamp"])
    if by == "hour":
        return stamps.dt.hour
    if by == "week":
        days = (stamps.dt.normalize() - stamps.dt.normalize().iloc[0]).dt.days
        return days // 7 + 1
    raise ValueError(f"by must be one of {BY}, got {by!r}")


def hourly_violations(log: pd.DataFrame, tolerance: float = 0.01) -> pd.DataFrame:
    """Occupied zone-steps below and above the band per hour of the day
    (:func:`violations_by` by hour)."""
    return violations_by(log, "hour", tolerance)


def violations_by(log: pd.DataFrame, by: str, tolerance: float = 0.01) -> pd.DataFrame:
    """Occupied zone-steps below and above the band per hour of the day or week of the period.

    Args:
        log: a per-step log with ``timestamp``, ``zone_temperature_<z>``, ``occupied_<z>``,
            ``comfort_low`` and ``comfort_high``.
        by: ``"hour"`` or ``"week"``.
        tolerance: K beyond the band that counts (the leaderboard's 0.01 K).

    Returns:
        Rows per group with occupied zone-steps: ``occupied``, ``cold``, ``warm`` (counts).
    """
    zones = range(1, N_ZONES + 1)
    temps = log[[f"zone_temperature_{z}" for z in zones]].to_numpy(float)
    occupied = log[[f"occupied_{z}" for z in zones]].to_numpy(bool)
    low = log["comfort_low"].to_numpy(float)[:, None]
    high = log["comfort_high"].to_numpy(float)[:, None]
    frame = pd.DataFrame(
        {
            by: _groups(log, by).to_numpy(),
            "occupied": occupied.sum(1),
            "cold": ((temps < low - tolerance) & occupied).sum(1),
            "warm": ((temps > high + tolerance) & occupied).sum(1),
        }
    )
    table = frame.groupby(by).sum()
    return table[table["occupied"] > 0]


def weekly_context(log: pd.DataFrame) -> pd.DataFrame:
    """Per week of the period: ``fallback`` (% of steps on which some zone fell back; absent
    for an agent without a filter record) and ``outdoor`` (mean °C over the
    :data:`MORNING_HOURS`)."""
    week = _groups(log, "week")
    hour = pd.to_datetime(log["timestamp"]).dt.hour
    morning = (hour >= MORNING_HOURS[0]) & (hour < MORNING_HOURS[1])
    out = pd.DataFrame({"outdoor": log["outdoor_temperature"][morning].groupby(week).mean()})
    if "decision_fallback" in log:
        out["fallback"] = 100.0 * log["decision_fallback"].astype(bool).groupby(week).mean()
    return out


def _schedule_log(env_id: str, period: str) -> pd.DataFrame:
    from clue_gym.harness import evaluate, parse_period

    return evaluate(
        "default-schedule", env_id, period=parse_period(period), baseline=False, progress=False
    ).log


def _table(labels: dict[str, list[pd.DataFrame]], by: str = "hour") -> str:
    """One row per label and direction: % of each group's occupied zone-steps, and of all;
    by week, also each planning agent's fallback share and the early mornings' outdoor
    temperature."""
    rows = {}
    for label, logs in labels.items():
        total = pd.concat([violations_by(log, by) for log in logs]).groupby(level=0).sum()
        for kind in ("cold", "warm"):
            share = 100.0 * total[kind] / total["occupied"]
            share.index = [f"{h:02d}" for h in share.index]
            share["all"] = 100.0 * total[kind].sum() / total["occupied"].sum()
            rows[f"{label} ({len(logs)}) {kind}"] = share
        if by != "week":
            continue
        context = pd.concat([weekly_context(log) for log in logs]).groupby(level=0).mean()
        if "fallback" in context:
            share = context["fallback"]
            share.index = [f"{h:02d}" for h in share.index]
            rows[f"{label} ({len(logs)}) fallback % of steps"] = share
    if by == "week":
        outdoor = weekly_context(next(iter(labels.values()))[0])["outdoor"]
        outdoor.index = [f"{h:02d}" for h in outdoor.index]
        rows[f"outdoor °C, {MORNING_HOURS[0]:02d}-{MORNING_HOURS[1]:02d} h"] = outdoor
    return pd.DataFrame(rows).T.to_string(float_format=lambda v: f"{v:.1f}", na_rep="")


def main(argv: Sequence[str] | None = None) -> None:
    from leaderboard import episode_logs

    parser = argparse.ArgumentParser(
        prog="python -m leaderboard.violations", description=__doc__.split("\n\n")[0]
    )
    episode_logs.add_arguments(parser)
    parser.add_argument("--labels", nargs="*", help="Only these labels (default: all with logs).")
    parser.add_argument(
        "--by", choices=BY, default="hour", help="Group by hour of the day or week of the period."
    )
    args = parser.parse_args(argv)
    found = episode_logs.city_period_logs(args.suite, args.out, args.city, args.period, args.labels)
    if found.env_id is None:
        parser.error(f"no finished episode of {args.city}, {args.period} in {found.directory}")
    logs = found.logs
    if not args.labels or "default-schedule" in args.labels:
        logs = {"default-schedule": [_schedule_log(found.env_id, args.period)], **logs}
    group = "hour of the day" if args.by == "hour" else "week of the period"
    print(
        f"occupied zone-steps outside the band by {group}, % of that {args.by}'s occupied "
        f"zone-steps: {args.city}, {args.period} ({found.directory})"
    )
    print(_table(logs, args.by))
    missing = sorted(found.without - set(logs) - {"default-schedule"})
    if missing:
        print(
            f"no per-step logs for: {', '.join(missing)} (logs are not committed; rerun those "
            f"jobs, e.g. `clue-gym leaderboard --suite {found.directory.name} --no-resume "
            f"--only ...`)"
        )


if __name__ == "__main__":
    main()
