"""The README tables stay true to the code (the one-way arrows: ``tests/test_layering.py``)."""

from __future__ import annotations

from pathlib import Path

from envs import observation_layout

ROOT = Path(__file__).resolve().parents[2]


def test_readme_observation_table_matches_the_layout():
    readme = (ROOT / "README.md").read_text()
    layout = observation_layout(20)
    for index, name, _unit, _low, _high in layout.table():
        if name.startswith("forecast_occupancy"):
            continue  # folded into one README row
        base = (
            name.split("_1..")[0]
            if "forecast" in name
            else name.rsplit("_", 1)[0]
            if name[-1].isdigit()
            else name
        )
        assert base in readme, f"README lacks observation field {name}"
        if not name[-1].isdigit() and "forecast" not in name:
            assert f"| {index} | {name}" in readme, f"README row for {name} at index {index}"
    assert "| 99-198 | forecast_occupancy_z_1..20" in readme


def test_readme_fidelity_table_is_the_reports():
    readme = (ROOT / "README.md").read_text()
    start, end = "<!-- fidelity-table -->\n", "<!-- /fidelity-table -->"
    assert start in readme and end in readme, "README lacks the fidelity-table markers"
    pasted = readme.split(start, 1)[1].split(end, 1)[0].strip().splitlines()
    report = (ROOT / "envs" / "buildings" / "FIDELITY.md").read_text().splitlines()
    assert pasted == [line for line in report if line.startswith("|")], (
        "README's fidelity table differs from envs/buildings/FIDELITY.md; paste the table "
        "that `python -m envs.fidelity` wrote"
    )
