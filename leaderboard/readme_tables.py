"""The README's two result tables, from a suite's ``leaderboard.csv``.

Usage::

    python -m leaderboard.readme_tables            # print both tables
    python -m leaderboard.readme_tables --write    # replace them in README.md

Each table sits in README.md right after its marker line (``<!-- headline-table -->``,
``<!-- clue-episodes -->``) and runs to the first blank line; ``--write`` replaces exactly that
block, so the prose around it is left alone. Cells: occupied violation rate / kWh / cumulative
reward, one row per city-month: means over the seeds the CSV holds (headline), mean ± std
(CLUE's table); the last column names the row's world (``envs.world_fingerprint``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
PAPER_CSV = ROOT / "leaderboard" / "results" / "paper" / "leaderboard.csv"
README = ROOT / "README.md"

#: Online CLUE and CLUE static at their defaults (D_B 28 days since tuning round 6, comfort
#: margin 0.4 °C since round 7): the headline's CLUE rows.
ONLINE_CLUE = "clue"
STATIC_CLUE = "clue-static"
#: Their rows at the margin before round 7 (0.1 °C), named so.
MARGIN_01_CLUE = "clue (margin 0.1)"
MARGIN_01_STATIC = "clue-static (margin 0.1)"
#: Online CLUE's rows at the D_B bound before (14 days), named so.
CLUE_14_DAYS = "clue (D_B 14 d)"

#: (column title, suite label) of the headline table, in order.
HEADLINE_AGENTS = (
    ("CLUE (7 d, online)", ONLINE_CLUE),
    ("CLUE static (7 d)", STATIC_CLUE),
    ("CLUE w/o CB (7 d)", "clue-no-cb"),
    ("DE-MBRL (7 d)", "de-mbrl-7d"),
    ("oracle MPC (upper bound)", "oracle-mpc (upper bound)"),
    ("DefaultSchedule", "default-schedule"),
    ("banded schedule (the fallback alone)", "banded-schedule"),
    ("SinergymRBC", "sinergym-rbc"),
)
MARKERS = {"headline": "<!-- headline-table -->", "clue": "<!-- clue-episodes -->"}


def _rows(frame: pd.DataFrame) -> list[tuple[str, str, str, dict[str, pd.Series]]]:
    """``(city, month, world, {label: row})`` per city-month, in the CSV's order.

    Raises:
        ValueError: the CSV has no ``world`` column, or two worlds in one city-month.
    """
    if "world" not in frame:
        raise ValueError(
            "the leaderboard CSV has no world column (written before World v1); regenerate it "
            "with `python -m leaderboard.stamp_world FOLDER` or rerun the suite"
        )
    out = []
    for (city, period), group in frame.groupby(["city", "period"], sort=False):
        worlds = sorted(set(group["world"]))
        if len(worlds) != 1:
            raise ValueError(f"{city} {period}: rows of two worlds {worlds}; rerun the suite")
        rows = {r["label"]: r for _, r in group.iterrows()}
        out.append((city, str(period).capitalize(), worlds[0], rows))
    return out


def _cell(row: pd.Series | None) -> str:
    """``violation % / kWh / reward`` (means) of one agent's row, ``–`` without one."""
    if row is None:
        return "–"
    v, kwh = 100 * row["violation_rate_occupied_mean"], row["energy_kwh_mean"]
    return f"{v:.1f} % / {kwh:.0f} / {row['cumulative_reward_mean']:.0f}"


def headline_table(frame: pd.DataFrame) -> str:
    """Occupied violation rate / kWh / reward of the headline agents per city-month."""
    lines = [
        "| city | month | " + " | ".join(t for t, _ in HEADLINE_AGENTS) + " | world |",
        "|---|---|" + "---|" * len(HEADLINE_AGENTS) + "---|",
    ]
    for city, month, world, by in _rows(frame):
        cells = [_cell(by.get(label)) for _, label in HEADLINE_AGENTS]
        lines.append(f"| {city} | {month} | " + " | ".join(cells) + f" | {world} |")
    return "\n".join(lines)


#: (column title, suite label) of CLUE's table, in order.
CLUE_AGENTS = (
    ("CLUE (online)", ONLINE_CLUE),
    ("CLUE static", STATIC_CLUE),
    ("CLUE (online, margin 0.1)", MARGIN_01_CLUE),
    ("CLUE (online, margin 0.1, D_B 14 d)", CLUE_14_DAYS),
    ("CLUE static (margin 0.1)", MARGIN_01_STATIC),
    ("CLUE w/o CB", "clue-no-cb"),
    ("CLUE, η 0.05", "clue (η 0.05)"),
    ("CLUE static, η 0.05", "clue-static (η 0.05)"),
    ("DE-MBRL (7 d)", "de-mbrl-7d"),
    ("DE-MBRL (7 d, η 0.05)", "de-mbrl-7d (η 0.05)"),
    ("DefaultSchedule", "default-schedule"),
    ("banded schedule", "banded-schedule"),
)


def _spread(row: pd.Series, column: str, scale: float, digits: int) -> str:
    """``mean ± std`` of a column (``mean`` alone for one seed)."""
    mean, std, n = row[f"{column}_mean"], row[f"{column}_std"], int(row["n_seeds"])
    text = f"{scale * mean:.{digits}f}"
    return text if n < 2 or pd.isna(std) else f"{text} ± {scale * std:.{digits}f}"


#: Columns whose seeds may not be the table's yet: their cells say how many.
SEEDS_SHOWN: tuple[str, ...] = ()


def _clue_cell(row: pd.Series | None, seeds: bool = False) -> str:
    if row is None:
        return "–"
    text = (
        f"{_spread(row, 'violation_rate_occupied', 100, 1)} % / "
        f"{_spread(row, 'energy_kwh', 1, 0)} / {_spread(row, 'cumulative_reward', 1, 0)}"
    )
    return f"{text} ({int(row['n_seeds'])})" if seeds else text


def clue_table(frame: pd.DataFrame) -> str:
    """CLUE (online), static, w/o CB, DE-MBRL (7 d) and the schedule per city-month: occupied
    violation rate / kWh / cumulative reward, mean ± std over the seeds, with the seed count
    and CLUE's energy against the schedule's."""
    lines = [
        "| city | month | seeds | "
        + " | ".join(t for t, _ in CLUE_AGENTS)
        + " | CLUE kWh vs schedule | world |",
        "|---|---|---|" + "---|" * len(CLUE_AGENTS) + "---|---|",
    ]
    for city, month, world, by in _rows(frame):
        clue = by.get(ONLINE_CLUE)
        seeds = "–" if clue is None else str(int(clue["n_seeds"]))
        ratio = "–" if clue is None else _spread(clue, "energy_ratio_vs_default", 1, 3)
        cells = [_clue_cell(by.get(label), label in SEEDS_SHOWN) for _, label in CLUE_AGENTS]
        lines.append(
            f"| {city} | {month} | {seeds} | " + " | ".join(cells) + f" | {ratio} | {world} |"
        )
    return "\n".join(lines)


def replace_block(text: str, marker: str, table: str) -> str:
    """``text`` with the block after ``marker`` (up to the first blank line) set to ``table``."""
    head, sep, rest = text.partition(marker + "\n")
    if not sep:
        raise ValueError(f"README has no line {marker!r}; add it where the table goes")
    _, _, tail = rest.partition("\n\n")
    return head + sep + table + "\n\n" + tail


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--csv", type=Path, default=PAPER_CSV, help="a suite's leaderboard.csv")
    p.add_argument("--write", action="store_true", help=f"replace the tables in {README.name}")
    p.add_argument("--readme", type=Path, default=README)
    args = p.parse_args(argv)
    frame = pd.read_csv(args.csv)
    tables = {"headline": headline_table(frame), "clue": clue_table(frame)}
    if not args.write:
        print("\n\n".join(tables.values()))
        return
    text = args.readme.read_text()
    for key, table in tables.items():
        text = replace_block(text, MARKERS[key], table)
    args.readme.write_text(text)
    print(f"wrote both tables into {args.readme}")


if __name__ == "__main__":
    main()
