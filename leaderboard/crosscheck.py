"""Our EnergyPlus figures beside the CLUE group's public ones: Pittsburgh, January.

``python -m leaderboard.crosscheck [--dir leaderboard/results/sim2real]``

The CLUE authors' public EnergyPlus results for Pittsburgh January (one zone; as quoted in
this project's issues #19 and #20): the building's default controller violates comfort on
0.1035 of all steps (0.258 of the occupied ones) at 1,263.7 kWh, CLUE on 0.0894 at 1,134 kWh.
This prints, from the ``sim2real`` suite's January jobs (the building's schedule and CLUE on
``CLUE-5Zone-Pittsburgh-EnergyPlus-v0`` and on the RC world), the same figures: the paper's
metric (occupied violating steps over all steps, :func:`clue_gym.metrics.
paper_violation_rate`) for each zone and for the building (zone-steps), the occupied rate, and
the month's HVAC kWh, beside theirs.

The setups differ, so the figures are a sanity check, not a reproduction: their building is
Sinergym's 5Zone (the same DOE 5ZoneAutoDXVAV, Sinergym's version of its HVAC and schedules;
which zone they report is not stated), their comfort band, tolerance and weather year may
differ, and their kWh may count other meters than our ``Electricity:HVAC``.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from leaderboard.aggregate import city_column
from leaderboard.jobs import LOG_SUFFIX, read_record

__all__ = ["PUBLISHED", "crosscheck_frame", "main"]

PUBLISHED = {
    "default-schedule": {"violation_all_steps": 0.1035, "violation_occupied": 0.258, "kwh": 1263.7},
    "clue": {"violation_all_steps": 0.0894, "violation_occupied": float("nan"), "kwh": 1134.0},
}
"""The CLUE group's EnergyPlus figures, Pittsburgh January, one zone (issues #19, #20)."""
_TOLERANCE = 0.01
"""°C outside the band before a step counts as violating (the harness's default)."""


def crosscheck_frame(directory: str | Path) -> pd.DataFrame:
    """One row per January job of ``directory`` (Pittsburgh, ``default-schedule`` or
    ``clue``): the paper's rate for the building (its record) and per zone (its per-step log,
    where there is one), the occupied rate and the kWh, and the published figures."""
    folder = Path(directory)
    rows = []
    for path in sorted(folder.glob("*.json")):
        record = read_record(path)
        job = (record or {}).get("job") or {}
        if (
            record is None
            or record.get("status") != "ok"
            or job.get("period") != "jan"
            or job.get("agent") not in PUBLISHED
            or "Pittsburgh" not in str(job.get("env_id"))
        ):
            continue
        metrics = record.get("metrics") or {}
        row = {"agent": job["agent"], "env": city_column(job["env_id"])}
        row.update(_zone_rates(folder / f"{path.stem}{LOG_SUFFIX}"))
        row["building all-step"] = float(metrics.get("violation_rate_paper", float("nan")))
        row["building occupied"] = float(metrics.get("violation_rate_occupied", float("nan")))
        row["kWh"] = float(metrics.get("energy_kwh", float("nan")))
        published = PUBLISHED[job["agent"]]
        row["theirs all-step"] = published["violation_all_steps"]
        row["theirs occupied"] = published["violation_occupied"]
        row["theirs kWh"] = published["kwh"]
        rows.append(row)
    return pd.DataFrame(rows)


def _zone_rates(log_path: Path) -> dict[str, float]:
    """Each zone's share of all steps that are occupied and violating, from a job's per-step
    log (NaN without one: logs are not committed; rerun the job to get it back)."""
    if not log_path.is_file():
        return {f"zone {z} all-step": float("nan") for z in range(1, 6)}
    log = pd.read_csv(log_path)
    return {
        f"zone {z} all-step": float(
            (
                (log[f"comfort_violation_{z}"] > _TOLERANCE) & log[f"occupied_{z}"].astype(bool)
            ).mean()
        )
        for z in range(1, 6)
    }


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m leaderboard.crosscheck", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument(
        "--dir", default="leaderboard/results/sim2real", help="The sim2real suite's results."
    )
    args = parser.parse_args(argv)
    frame = crosscheck_frame(args.dir)
    if frame.empty:
        raise SystemExit(
            f"no Pittsburgh January job in {args.dir}; run "
            "`clue-gym leaderboard --suite sim2real --only period=jan` first"
        )
    with pd.option_context("display.width", 200, "display.max_columns", 30):
        print(frame.round(4).to_string(index=False))


if __name__ == "__main__":
    main()
