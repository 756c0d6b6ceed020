"""The tuning suite's verdict: ``python -m leaderboard.tuning``.

Reads the job files of ``leaderboard/suites/tuning.yaml`` (``leaderboard/results/tuning/``),
averages each setting over its weeks (February and August working weeks of Pittsburgh, Tucson
and New York, seed 0) and applies the rule the suite file states, fixed before the run: the
lowest mean occupied violation rate among the settings whose mean energy is at most 0.95x the
building schedule's. Prints one row per setting and the chosen one.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from leaderboard.aggregate import episode_frame
from leaderboard.jobs import read_record

ROOT = Path(__file__).resolve().parents[1]
TUNING_DIR = ROOT / "leaderboard" / "results" / "tuning"
MAX_ENERGY_RATIO = 0.95


def tuning_table(directory: Path = TUNING_DIR) -> pd.DataFrame:
    """Per setting (label): weeks, mean occupied violation rate, energy ratio (mean and
    largest), reward and fallback rate, sorted by the rule's order."""
    records = [r for p in sorted(directory.glob("*.json")) if (r := read_record(p))]
    frame = episode_frame(r for r in records if r.get("kind", "episode") == "episode")
    if frame.empty:
        raise ValueError(f"no finished tuning jobs in {directory}; run the tuning suite first")
    table = frame.groupby("label").agg(
        weeks=("seed", "size"),
        violation_rate_occupied=("violation_rate_occupied", "mean"),
        energy_ratio=("energy_ratio_vs_default", "mean"),
        energy_ratio_max=("energy_ratio_vs_default", "max"),
        cumulative_reward=("cumulative_reward", "mean"),
        fallback_rate=("fallback_rate", "mean"),
    )
    table["eligible"] = table["energy_ratio"] <= MAX_ENERGY_RATIO
    return table.sort_values(["eligible", "violation_rate_occupied"], ascending=[False, True])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dir", type=Path, default=TUNING_DIR)
    args = parser.parse_args(argv)
    table = tuning_table(args.dir)
    print(table.to_string(float_format=lambda v: f"{v:.3f}"))
    chosen = table[table["eligible"] & table.index.str.startswith("clue ")]
    print(
        "chosen: " + (chosen.index[0] if len(chosen) else "none (no setting within the energy cap)")
    )


if __name__ == "__main__":
    main()
