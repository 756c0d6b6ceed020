"""How close the RC building is to EnergyPlus: ``python -m envs.fidelity``.

For the calibration cities and two reference cities never used in calibration (Chicago,
Sterling VA), under the building default, a randomised hourly schedule not used in
calibration (another seed) and Sinergym's RBC schedule (also held out), it compares the RC
replay with the EnergyPlus run of the same setpoints: per zone MAE and RMSE of the hourly zone
air temperature over occupied and all hours, and the monthly HVAC electricity error. Writes a
Markdown table (``envs/buildings/FIDELITY.md``) and a one-week overlay PNG. EnergyPlus runs are
cached in ``envs/buildings/energyplus_reference/`` (see ``envs.calibrate``).

Targets (hold-out cities and schedules): MAE ≤ 0.3 °C over occupied hours under the default
schedule, ≤ 0.6 °C under randomised setpoints, monthly HVAC electricity within 5 %.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from envs.building import DEFAULT_BUILDING, load_building
from envs.calibrate import CALIBRATION_CASES, Case, with_calibration
from envs.weather import TARGET_CITIES

HOLDOUT_CITIES = ("Chicago", "Sterling")
SCHEDULES = ("default", "random-holdout", "sinergym-rbc")
TARGETS = {"default": 0.3, "random-holdout": 0.6, "sinergym-rbc": 0.3}
ENERGY_TARGET = 0.05


def zone_metrics(case: Case, building) -> dict[str, np.ndarray | float]:
    """Per-zone MAE/RMSE (occupied and all hours) and monthly electricity errors."""
    sim = case.simulate(building)
    err = sim["zone_temperature"] - case.ref["zone_temperature"]
    occ = case.ref["occupied"]
    e_ref = case.monthly(case.ref["hvac_kwh"])
    e_rc = case.monthly(sim["hvac_kwh"])
    return {
        "mae_occupied": np.abs(err[occ]).mean(axis=0), "mae_all": np.abs(err).mean(axis=0),
        "rmse_occupied": np.sqrt((err[occ] ** 2).mean(axis=0)),
        "rmse_all": np.sqrt((err ** 2).mean(axis=0)),
        "month_error": (e_rc - e_ref) / e_ref, "year_error": e_rc.sum() / e_ref.sum() - 1.0,
        "sim": sim,
    }


def _fmt(v: np.ndarray) -> str:
    return " / ".join(f"{x:.2f}" for x in v)


def table(rows: list[tuple[str, str, str, dict]]) -> str:
    """The Markdown fidelity table."""
    out = ["| city | schedule | role | MAE occupied per zone 1–5 (°C) | MAE all hours (mean) | "
           "RMSE occupied (mean) | worst month HVAC kWh | year HVAC kWh | temperature target |",
           "|---|---|---|---|---|---|---|---|---|"]
    for city, sched, role, m in rows:
        target = TARGETS[sched] if sched in TARGETS else None
        worst = m["month_error"][np.argmax(np.abs(m["month_error"]))]
        ok = "—" if target is None else (
            f"≤ {target}: {'met' if m['mae_occupied'].max() <= target else 'not met'}")
        out.append(f"| {city} | {sched} | {role} | {_fmt(m['mae_occupied'])} | "
                   f"{m['mae_all'].mean():.2f} | {m['rmse_occupied'].mean():.2f} | {worst:+.1%} | "
                   f"{m['year_error']:+.1%} | {ok} |")
    return "\n".join(out)


def overlay_png(case: Case, sim: dict, path: Path, start_day: int = 7) -> None:
    """One week of E+ vs RC zone temperatures (hourly)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    hours = slice(start_day * 24, start_day * 24 + 7 * 24)
    fig, axes = plt.subplots(5, 1, figsize=(10, 11), sharex=True)
    x = np.arange(hours.stop - hours.start) / 24.0 + start_day + 1
    for z, ax in enumerate(axes):
        ax.plot(x, case.ref["zone_temperature"][hours, z], "k-", lw=1.2, label="EnergyPlus 25.2")
        ax.plot(x, sim["zone_temperature"][hours, z], "tab:red", lw=1.0, label="RC (clue-gym)")
        ax.set_ylabel(f"zone {z + 1} °C")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"{case.city}, {case.schedule} schedule: one week of zone air temperature")
    axes[-1].set_xlabel("day of year")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description="RC vs EnergyPlus fidelity report.")
    p.add_argument("--out", type=Path, default=DEFAULT_BUILDING.parent / "FIDELITY.md")
    p.add_argument("--png", type=Path, default=DEFAULT_BUILDING.parent / "fidelity_week.png")
    args = p.parse_args(argv)
    building = load_building()
    uncalibrated = with_calibration(building, {})
    cal = {c for c, _ in CALIBRATION_CASES}
    rows = []
    plotted = False
    for city in tqdm(TARGET_CITIES + HOLDOUT_CITIES, desc="cities"):
        for sched in SCHEDULES:
            case = Case(building, city, sched)
            role = ("calibration city" if city in cal else "hold-out city") + (
                ", calibration schedule" if sched == "default" else ", hold-out schedule")
            m = zone_metrics(case, building)
            rows.append((city, sched, role, m))
            if city == HOLDOUT_CITIES[0] and sched == "default" and not plotted:
                overlay_png(case, m["sim"], args.png)
                plotted = True
                m0 = zone_metrics(case, uncalibrated)
                rows.append((city, sched + " (uncalibrated)", "hold-out city, epJSON values", m0))
    text = ("# RC building vs EnergyPlus 25.2\n\nGenerated by `python -m envs.fidelity` "
            f"(calibration: {building.calibration or 'none'}).\n\n" + table(rows) + "\n\n"
            f"![one week]({args.png.name})\n")
    args.out.write_text(text)
    print(table(rows))
    print(f"wrote {args.out} and {args.png}")


if __name__ == "__main__":
    main()
