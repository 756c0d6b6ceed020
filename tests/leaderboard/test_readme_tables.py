"""The README's result tables are the committed paper results, rendered by one command."""

from __future__ import annotations

import pandas as pd
import pytest

from leaderboard.readme_tables import (
    MARGIN_01_CLUE,
    MARKERS,
    ONLINE_CLUE,
    PAPER_CSV,
    README,
    clue_table,
    headline_table,
    replace_block,
)


def test_readme_tables_are_the_committed_paper_results():
    frame = pd.read_csv(PAPER_CSV)
    text = README.read_text()
    for key, table in (("headline", headline_table(frame)), ("clue", clue_table(frame))):
        assert replace_block(text, MARKERS[key], table) == text, (
            f"README's {key} table is not leaderboard/results/paper/leaderboard.csv's; run "
            "`python -m leaderboard.readme_tables --write`"
        )


def _row(label: str, viol: float, kwh: float, reward: float, seeds: int = 1) -> dict:
    return {
        "city": "Tucson",
        "period": "jul",
        "label": label,
        "n_seeds": seeds,
        "violation_rate_occupied_mean": viol,
        "violation_rate_occupied_std": 0.01,
        "energy_kwh_mean": kwh,
        "energy_kwh_std": 12.0,
        "cumulative_reward_mean": reward,
        "cumulative_reward_std": 3.0,
        "energy_ratio_vs_default_mean": kwh / 2244.0,
        "energy_ratio_vs_default_std": 0.004,
        "world": "world v1 · 0bfd4c4b",
    }


def test_cells_from_hand_made_rows():
    frame = pd.DataFrame(
        [
            _row(ONLINE_CLUE, 0.056, 1926.4, -288.2, 3),
            _row(MARGIN_01_CLUE, 0.041, 1900.0, -280.0, 2),
            _row("default-schedule", 0.053, 2244.0, -351.0),
        ]
    )
    headline = headline_table(frame).splitlines()
    assert headline[2].startswith("| Tucson | Jul | 5.6 % / 1926 / -288 | – |")
    assert headline[2].endswith("| 5.3 % / 2244 / -351 | – | – | world v1 · 0bfd4c4b |")
    assert headline[0].endswith("| SinergymRBC | world |")
    clue = clue_table(frame).splitlines()[2]
    assert clue == (
        "| Tucson | Jul | 3 | 5.6 ± 1.0 % / 1926 ± 12 / -288 ± 3 | – "
        "| 4.1 ± 1.0 % / 1900 ± 12 / -280 ± 3 | – | – | – | – | – | – | – "
        "| 5.3 % / 2244 / -351 | – | 0.858 ± 0.004 | world v1 · 0bfd4c4b |"
    )


def test_tables_refuse_a_csv_without_worlds_or_with_two() -> None:
    rows = [_row("clue", 0.05, 1.0, -1.0), _row("default-schedule", 0.05, 1.0, -1.0)]
    with pytest.raises(ValueError, match="no world column.*stamp_world"):
        headline_table(pd.DataFrame(rows).drop(columns="world"))
    rows[1]["world"] = "world v1 · 11111111"
    with pytest.raises(ValueError, match=r"Tucson jul: rows of two worlds"):
        clue_table(pd.DataFrame(rows))


def test_replace_block_keeps_the_prose_and_names_a_missing_marker():
    text = "intro\n<!-- m -->\n| old |\n| row |\n\nafter\n"
    assert replace_block(text, "<!-- m -->", "| new |") == "intro\n<!-- m -->\n| new |\n\nafter\n"
    with pytest.raises(ValueError, match="no line '<!-- x -->'"):
        replace_block(text, "<!-- x -->", "| new |")


def test_leaderboard_readme_pastes_the_paper_table():
    table = (PAPER_CSV.parent / "leaderboard.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith(("|", "World: "))]
    pasted = (README.parent / "leaderboard" / "README.md").read_text()
    missing = [line for line in rows if line not in pasted.splitlines()]
    assert not missing, (
        "leaderboard/README.md's Results differ from leaderboard/results/paper/leaderboard.md; "
        f"paste the new table (first missing row: {missing[:1]})"
    )
