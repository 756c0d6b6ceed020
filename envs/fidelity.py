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
from typing import TypedDict

import numpy as np
from tqdm.auto import tqdm

from envs.building import DEFAULT_BUILDING, Building, load_building
from envs.calibrate import CALIBRATION_CASES, Case, with_calibration
from envs.weather import TARGET_CITIES

NOTES = """\
## What the model does and what limits it

* Structure fixed in issue #4 (before calibration): the supply air follows EnergyPlus's
  SetpointManager:Warmest (12–18 °C) instead of a fixed 18 °C, so cooling zones get colder air
  and lower flows (fan energy under randomised setpoints was 3.3× EnergyPlus's); the fan's heat
  enters the air after the coils; the DX coil got the evaporative condenser's temperature
  and a latent load (both since replaced by the coil model below); the slab-to-ground link
  no longer drains the interior walls' heat into the ground (it carried 2–3× EnergyPlus's
  floor heat loss, about 2 kW all year).
* The fitted scales that sit far from 1 say where one node per zone is too coarse: the zone
  mass (slab, interior walls, inner wall layers in one node) is fitted to a fraction of the
  epJSON capacity and coupling, as the fast surface response and the slow slab cannot share one
  node; the zone air capacity is fitted at a few times the air's (EnergyPlus's surfaces respond
  within a step); wall and interior-wall conductances are lowered, compensating the missing
  radiant exchange between surfaces (EnergyPlus's air sees only convection, 3.1 W/m²K on walls,
  where the ISO films used here combine it with radiation).
* Monthly HVAC electricity (diagnosed per component against EnergyPlus's coil, fan and heating
  outputs): the DX coil's electricity carried the error, not its load. EnergyPlus's coil COP
  runs from 4.3 (winter: dry entering air, short low-speed cycles) to 5.4 (humid summer) and
  4.5 (Tucson: more high-speed running); one COP and a load factor could not follow that. The
  RC plant now has an indoor humidity state (moisture balance of outdoor air, infiltration,
  occupants and the coil's dehumidification; monthly means within ~0.3 g/kg of EnergyPlus's)
  and the epJSON's two-speed coil (capacity and EIR at the mix's wet bulb and the condenser
  temperature, ADP/bypass-factor SHR, low-speed cycling on its PLF curve, speed blending);
  the zones' cooling capacity scales with their cooling setpoint (the terminal's maximum flow
  can only pull a zone towards the coldest supply air), which had let low random setpoints
  draw 18 % more coil load than EnergyPlus. Low-speed steps match EnergyPlus's coil input to
  0.1 %; blended steps sit below the interpolation of its curves, hence a fitted factor on
  the high-speed input.
* Return air and roof (diagnosed per component against EnergyPlus's node temperatures and
  flows, plenum heat balance and roof surface outputs): the return air had been the lumped
  plenum node (surfaces and air in one) fed by the minimum flows, 0.5–1.0 K below
  EnergyPlus's plenum air all year (Pittsburgh: 17.1 vs 18.1 °C in January, 22.7 vs 23.4 °C in
  June), so the mix was cooler and the AHU coil heated 96 kWh more in January; and the roof's
  sol-air carried an ASHRAE sky correction and the ISO outside film, while the epJSON's
  SimpleCombined outside coefficient (D + E V + F V² at the local wind) has no sky exchange:
  the RC roof sat 4–6 K below EnergyPlus's roof surface (January −2.6 vs 1.6 °C, July 23.2 vs
  29.5 °C) and gave the plenum 37 W in July against EnergyPlus's 699 W. Now the return air is
  the plenum air, in steady state between the terminals' actual flows, the lights'
  return-air heat and convection to the plenum's surfaces (the epJSON's Simple inside
  convection, 2481 W/K), and the sol-air temperatures use SimpleCombined's coefficient at each
  step's wind. Before the refit that put the roof surface at 1.7 / 29.9 °C (January / July),
  the roof's heat at −1864 / +721 W (EnergyPlus −2064 / +699 W), and the return and mixed air
  within 0.2 K and 0.05 K of EnergyPlus's in every month.
* Terminal outdoor air and fan density (diagnosed on Tucson under Sinergym's 23–26 °C summer
  band, where the supply flow sat 9–11 % below EnergyPlus's, the fan 12–15 %, the coil load
  5–6 %: monthly electricity −7.7 %). The supply air is 18.00 °C in both models every hour;
  the missing flow was at night, in zones 1, 3 and 5 while they reheat (EnergyPlus 0.096,
  0.094, 0.177 kg/s against minimums of 0.074, 0.081, 0.079). Each epJSON VAV terminal names
  an outdoor-air requirement (ZoneMinOARequirements: 0.00472 m³/s a person + 0.000508 m³/s
  per m², times Min OARequirements Sched), and EnergyPlus holds the terminal's flow at least at
  that outdoor air over the loop's outdoor-air fraction, which at night (Min OA Sched 0.02) is
  0.003: zone 5's floor becomes 0.18 kg/s, as EnergyPlus runs it. The RC terminals now take
  that floor (the loop's fraction from the proportional minimum or the economizer), the extra
  air entering the zone at the supply temperature. And the fan's flow fraction now uses the
  site's standard air density, as EnergyPlus's does (1.093 kg/m³ in Tucson at 809 m, 1.151 in
  Pittsburgh, against 1.204 before): with EnergyPlus's own flows the fan formula then gives
  its annual fan energy exactly in Pittsburgh (2668 kWh). The refit (cost 13829 -> 476; the
  previous structure's fit ended at 694) moved the DX coil's high-speed factor to 0.838 and
  the ceiling and roof conductance scales back near 1 (1.20, 1.04).
* Sizing at the site (diagnosed on the hold-out cities under Sinergym's summer band, 3–5 %
  above EnergyPlus from June to September, Chicago June +5.2 %): EnergyPlus autosizes the
  terminals, coils and fan on the epJSON's Chicago design days but at the weather file's site
  (latitude, elevation), so its zone-1 terminal is 0.591 m³/s in New York, 0.608 in Chicago,
  0.613 in Pittsburgh and 0.635 in Tucson, while the RC building was sized once, from the
  Pittsburgh run, and turned every volume into mass at 1.204 kg/m³ (EnergyPlus: the site's
  standard density, 1.093 in Tucson). The RC building now takes EnergyPlus's sizing of each
  shipped city (`envs/buildings/site_sizing.toml`, `python -m envs.derive.derive_sizing`) and
  converts the terminals' and outdoor air's volumes at the site's density. With the previous
  calibration that alone brought Chicago's June to +1.9 % and Sterling's to +1.9 %, and put
  Tucson's default schedule at −5.4 % until the refit (cost 13705 -> 528 in 15 steps, 343 s;
  the high-speed DX factor moved to 0.96).
* What is left: every case meets both targets; the largest monthly errors are +3.7 %
  (Pittsburgh, Sinergym's band, June) and −3.8 % (New York, random setpoints), the largest
  occupied-hour MAE 0.38 °C (Tucson zone 1, random setpoints: the perimeter zones' fast
  surface response that one mass node per zone cannot follow). The DX coil's rated flows
  stay EnergyPlus's volumes (its curves and bypass factor were fitted that way).
"""
HOLDOUT_CITIES = ("Chicago", "Sterling")
SCHEDULES = ("default", "random-holdout", "sinergym-rbc")
TARGETS = {"default": 0.3, "random-holdout": 0.6, "sinergym-rbc": 0.3}
ENERGY_TARGET = 0.05


class ZoneMetrics(TypedDict):
    """One case's errors of the RC replay against EnergyPlus, and the replay itself."""

    mae_occupied: np.ndarray
    """``(5,)`` °C, per zone, over occupied hours."""
    mae_all: np.ndarray
    """``(5,)`` °C, per zone, over all hours."""
    rmse_occupied: np.ndarray
    """``(5,)`` °C, per zone, over occupied hours."""
    rmse_all: np.ndarray
    """``(5,)`` °C, per zone, over all hours."""
    month_error: np.ndarray
    """``(12,)`` relative error of the monthly HVAC electricity."""
    year_error: float
    """Relative error of the year's HVAC electricity."""
    sim: dict[str, np.ndarray]
    """The RC replay (:meth:`envs.calibrate.Case.simulate`)."""


def zone_metrics(case: Case, building: Building) -> ZoneMetrics:
    """Per-zone MAE/RMSE (occupied and all hours) and monthly electricity errors."""
    sim = case.simulate(building)
    err = sim["zone_temperature"] - case.ref["zone_temperature"]
    occ = case.ref["occupied"]
    e_ref = case.monthly(case.ref["hvac_kwh"])
    e_rc = case.monthly(sim["hvac_kwh"])
    return {
        "mae_occupied": np.abs(err[occ]).mean(axis=0),
        "mae_all": np.abs(err).mean(axis=0),
        "rmse_occupied": np.sqrt((err[occ] ** 2).mean(axis=0)),
        "rmse_all": np.sqrt((err**2).mean(axis=0)),
        "month_error": (e_rc - e_ref) / e_ref,
        "year_error": float(e_rc.sum() / e_ref.sum() - 1.0),
        "sim": sim,
    }


def _fmt(v: np.ndarray) -> str:
    return " / ".join(f"{x:.2f}" for x in v)


def table(rows: list[tuple[str, str, str, ZoneMetrics]]) -> str:
    """The Markdown fidelity table."""
    out = [
        "| city | schedule | role | MAE occupied per zone 1–5 (°C) | MAE all hours (mean) | "
        "RMSE occupied (mean) | worst month HVAC kWh | year HVAC kWh | temperature target | "
        "energy target |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for city, sched, role, m in rows:
        target = TARGETS[sched] if sched in TARGETS else None
        worst = m["month_error"][np.argmax(np.abs(m["month_error"]))]
        ok = (
            "—"
            if target is None
            else (f"≤ {target}: {'met' if m['mae_occupied'].max() <= target else 'not met'}")
        )
        ok_e = (
            "—"
            if target is None
            else (f"≤ {ENERGY_TARGET:.0%}: {'met' if abs(worst) <= ENERGY_TARGET else 'not met'}")
        )
        out.append(
            f"| {city} | {sched} | {role} | {_fmt(m['mae_occupied'])} | "
            f"{m['mae_all'].mean():.2f} | {m['rmse_occupied'].mean():.2f} | {worst:+.1%} | "
            f"{m['year_error']:+.1%} | {ok} | {ok_e} |"
        )
    return "\n".join(out)


def overlay_png(case: Case, sim: dict[str, np.ndarray], path: Path, start_day: int = 7) -> None:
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
                ", calibration schedule" if sched == "default" else ", hold-out schedule"
            )
            m = zone_metrics(case, building)
            rows.append((city, sched, role, m))
            if city == HOLDOUT_CITIES[0] and sched == "default" and not plotted:
                overlay_png(case, m["sim"], args.png)
                plotted = True
                m0 = zone_metrics(case, uncalibrated)
                rows.append((city, sched + " (uncalibrated)", "hold-out city, epJSON values", m0))
    header = next(
        (
            line.split("#", 1)[1].strip()
            for line in DEFAULT_BUILDING.read_text().splitlines()
            if line.startswith("[calibration]") and "#" in line
        ),
        "",
    )
    changed = building.calibration.changed()
    values = ", ".join(f"{k} {v:.3g}" for k, v in changed.items()) or "none"
    text = (
        "# RC building vs EnergyPlus 25.2\n\nGenerated by `python -m envs.fidelity`. "
        f"Calibration ({header or 'none'}): {values}.\n\n" + table(rows) + "\n\n"
        f"![one week]({args.png.name})\n\n" + NOTES
    )
    args.out.write_text(text)
    print(table(rows))
    print(f"wrote {args.out} and {args.png}")


if __name__ == "__main__":
    main()
