"""Calibrate the RC building against EnergyPlus: ``python -m envs.calibrate``.

Needs the ``energyplus`` extra (``pip install -e '.[energyplus]'``; the source EPW files ship
with the package, see ``envs.weather.city_epw``), unless the EnergyPlus reference runs are
already in ``envs/buildings/energyplus_reference/`` (shipped: hourly zone temperatures, HVAC
electricity and occupancy of each run, with provenance).

What is fitted (bounded multiplicative scales on the epJSON-derived values, log-parameterised,
with a weak prior towards 1, i.e. the epJSON): zone air capacity (furniture), zone mass
capacity and its coupling to the air, the slab-ground link, window, wall, interior-wall,
ceiling and roof conductance, infiltration, solar aperture, the share of radiant gains reaching
the mass, and a factor on the DX coil's high-speed electric input (EnergyPlus's blended
two-speed input sits below the interpolation of its own curves; see ``envs.dx_coil``).
Residuals (scipy least squares, trust-region reflective): hourly zone air temperature
errors (σ = 0.5 °C, every second hour) and monthly HVAC electricity errors (σ = 2 %) over every
(city, schedule) case in :data:`CALIBRATION_CASES`; the three target cities under the building
default, constant and randomised hourly setpoints. The hold-out cities and schedules of
``envs.fidelity`` are never seen here.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import re
import sys
import time
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from envs.building import DEFAULT_BUILDING, Building, Calibration, load_building, params_from
from envs.replay import CALIBRATION_SCHEDULES, HOLDOUT_SCHEDULES, replay
from envs.rules import STEPS_PER_HOUR, YEAR_STEPS
from envs.simulator import weather_solar
from envs.weather import TARGET_CITIES, load_city, to_steps

REFERENCE_DIR = DEFAULT_BUILDING.parent / "energyplus_reference"
CALIBRATION_CASES = tuple((c, s) for c in TARGET_CITIES for s in CALIBRATION_SCHEDULES)
#: name → (low, high) bounds of the multiplicative scale (or offset for *_offset).
PARAMETERS = {
    "air_capacity_scale": (0.5, 12.0),
    "mass_capacity_scale": (0.1, 3.0),
    "mass_coupling_scale": (0.15, 2.5),
    "ground_scale": (0.3, 3.0),
    "window_ua_scale": (0.6, 1.5),
    "wall_ua_scale": (0.3, 2.0),
    "interior_scale": (0.15, 3.0),
    "ceiling_scale": (0.3, 3.0),
    "roof_scale": (0.3, 3.0),
    "infiltration_scale": (0.3, 3.0),
    "solar_scale": (0.5, 1.5),
    "radiant_mass_scale": (0.2, 3.0),
    "dx_high_speed_eir_scale": (0.5, 1.5),
}
SIGMA_T = 0.5
SIGMA_E = 0.02
SIGMA_PRIOR = 1.0


# -- EnergyPlus references -------------------------------------------------------------------
def schedule_of(name: str):
    """A reference setpoint schedule by name (calibration or hold-out)."""
    table = {**CALIBRATION_SCHEDULES, **HOLDOUT_SCHEDULES}
    if name not in table:
        raise KeyError(f"unknown schedule {name!r}; known: {sorted(table)}")
    return table[name]()


def _hourly(x: np.ndarray) -> np.ndarray:
    return x.reshape(YEAR_STEPS // STEPS_PER_HOUR, STEPS_PER_HOUR, *x.shape[1:]).mean(axis=1)


def reference(city: str, schedule: str, directory: Path = REFERENCE_DIR) -> dict[str, np.ndarray]:
    """The EnergyPlus run of ``city`` under ``schedule`` (cached as a compact npz).

    Returns hourly ``zone_temperature`` (8760, 5), ``hvac_kwh`` (8760,), ``occupied`` (8760,).
    """
    path = directory / f"{city}__{schedule}.npz"
    if path.is_file():
        with np.load(path, allow_pickle=False) as f:
            return {k: f[k] for k in f.files}
    from envs.energyplus import energyplus_version, find_epw, run_energyplus

    epw = find_epw(city)
    df = run_energyplus(epw, schedule_of(schedule))
    temps = df[[f"zone_temperature_{z + 1}" for z in range(5)]].to_numpy()
    occ = df[[f"occupancy_{z + 1}" for z in range(5)]].to_numpy().sum(axis=1)
    out = {
        "zone_temperature": _hourly(temps).astype(np.float32),
        "hvac_kwh": _hourly(df["hvac_energy_kwh"].to_numpy() * STEPS_PER_HOUR).astype(np.float32),
        "occupied": _hourly(occ) > 0,
        "provenance": np.array(
            json.dumps(
                {
                    "energyplus": energyplus_version(),
                    "epw": epw.name,
                    "epw_sha256": hashlib.sha256(epw.read_bytes()).hexdigest(),
                    "schedule": schedule,
                    "command": "python -m envs.calibrate --refresh",
                }
            )
        ),
    }
    directory.mkdir(parents=True, exist_ok=True)
    # Plain arrays only: the cache is read with allow_pickle=False. Naming the keyword also
    # tells mypy that no key of ``out`` binds it.
    np.savez_compressed(path, allow_pickle=False, **out)
    return out


# -- the fit --------------------------------------------------------------------------------
def with_calibration(building: Building, values: Mapping[str, float]) -> Building:
    """A new building with its ``[calibration]`` table replaced by ``values`` (missing names
    take their defaults, :class:`envs.building.Calibration`); ``building`` is unchanged.

    Raises:
        ValueError: a name :class:`~envs.building.Calibration` does not know.
    """
    calibration = params_from(Calibration, values, "calibration", "envs.calibrate.with_calibration")
    return dataclasses.replace(building, calibration=calibration)


class Case:
    """One (city, schedule) case: its weather, cached solar gains and EnergyPlus reference."""

    def __init__(self, building: Building, city: str, schedule: str) -> None:
        self.city, self.schedule = city, schedule
        self.weather = to_steps(load_city(city))
        self.solar = weather_solar(building, self.weather)
        self.setpoints = schedule_of(schedule)
        self.ref = reference(city, schedule)
        month = self.weather.times.month.to_numpy()[::STEPS_PER_HOUR]
        self.month = month

    def simulate(self, building: Building) -> dict[str, np.ndarray]:
        r = replay(
            building, self.weather, self.setpoints.heating, self.setpoints.cooling, solar=self.solar
        )
        return {
            "zone_temperature": _hourly(r.zone_temperature),
            "hvac_kwh": _hourly(r.power_w) / 1000.0,
        }

    def monthly(self, hourly_kwh: np.ndarray) -> np.ndarray:
        return np.bincount(self.month - 1, weights=hourly_kwh, minlength=12)

    def residuals(self, building: Building) -> np.ndarray:
        sim = self.simulate(building)
        t = (sim["zone_temperature"] - self.ref["zone_temperature"])[::2].ravel() / SIGMA_T
        e_ref = self.monthly(self.ref["hvac_kwh"])
        e = (self.monthly(sim["hvac_kwh"]) - e_ref) / (SIGMA_E * e_ref)
        # Monthly energy weighs like a few days of hourly temperatures.
        return np.concatenate([t / np.sqrt(len(t) / 500.0), e])


def _unpack(theta: np.ndarray) -> dict[str, float]:
    out = {}
    for (name, (lo, hi)), v in zip(PARAMETERS.items(), theta, strict=True):
        out[name] = float(
            np.clip(v, lo, hi) if name.endswith("_offset") else np.clip(np.exp(v), lo, hi)
        )
    return out


def fit(base: Building, cases: list[Case], max_nfev: int = 60) -> tuple[dict[str, float], dict]:
    """Least-squares fit of :data:`PARAMETERS`; returns (values, report)."""
    from scipy.optimize import least_squares

    names = list(PARAMETERS)
    x0 = np.zeros(len(names))
    lo = np.array([b[0] if n.endswith("_offset") else np.log(b[0]) for n, b in PARAMETERS.items()])
    hi = np.array([b[1] if n.endswith("_offset") else np.log(b[1]) for n, b in PARAMETERS.items()])
    bar = tqdm(desc="calibration evaluations", unit="eval")

    def residuals(theta: np.ndarray) -> np.ndarray:
        b = with_calibration(base, _unpack(theta))
        prior = theta / SIGMA_PRIOR
        r = np.concatenate([c.residuals(b) for c in cases] + [prior])
        bar.update(1)
        bar.set_postfix(cost=f"{0.5 * r @ r:.0f}")
        return r

    start = residuals(x0)
    # x0 (the epJSON values) lies strictly inside every bound: TRF starts with the trust radius
    # ‖x0‖, or 1 when x0 = 0; a start on a bound is nudged inside, to a radius of ~1e-10, and
    # the fit then hardly moves (the earlier calibration's symptom). Log-scales are O(1)
    # (x_scale 1); a 5 % finite-difference step stays clear of the thermostat's active-set
    # switching noise, which a smaller step would differentiate.
    res = least_squares(
        residuals, x0, bounds=(lo, hi), x_scale=1.0, diff_step=0.05, max_nfev=max_nfev, method="trf"
    )
    bar.close()
    return _unpack(res.x), {
        "cost_start": float(0.5 * start @ start),
        "cost_end": float(res.cost),
        "nfev": int(res.nfev),
        "status": res.message,
    }


def case_errors(building: Building, case: Case) -> dict[str, float]:
    """MAE of zone temperature (all / occupied hours) and worst monthly electricity error."""
    sim = case.simulate(building)
    err = np.abs(sim["zone_temperature"] - case.ref["zone_temperature"])
    e_ref = case.monthly(case.ref["hvac_kwh"])
    rel = (case.monthly(sim["hvac_kwh"]) - e_ref) / e_ref
    return {
        "mae": float(err.mean()),
        "mae_occupied": float(err[case.ref["occupied"]].mean()),
        "max_month_energy_error": float(np.abs(rel).max()),
        "year_energy_error": float(sim["hvac_kwh"].sum() / case.ref["hvac_kwh"].sum() - 1),
    }


def write_calibration(
    values: dict[str, float],
    report: dict,
    path: Path,
    seconds: float,
    command: str = "python -m envs.calibrate",
) -> None:
    """Replace the ``[calibration]`` table of the building file."""
    text = path.read_text()
    text = re.sub(r"\n\[calibration\].*\Z", "\n", text, flags=re.S).rstrip("\n") + "\n"
    lines = [
        "",
        f"[calibration]  # fitted to EnergyPlus 25.2 by `{command}` "
        f"({seconds:.0f} s; cost {report['cost_start']:.0f} -> {report['cost_end']:.0f}, "
        f"{report['nfev']} steps; "
        "cases: " + ", ".join(f"{c}/{s}" for c, s in CALIBRATION_CASES) + ")",
    ]
    lines += [f"{k} = {v:.5g}" for k, v in values.items()]
    path.write_text(text + "\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description="Calibrate the RC building against EnergyPlus.")
    p.add_argument(
        "--building",
        type=Path,
        default=DEFAULT_BUILDING,
        help="building data file to calibrate (its [calibration] table is replaced)",
    )
    p.add_argument(
        "--max-evals",
        type=int,
        default=30,
        help="least-squares steps (each also costs one evaluation per parameter "
        "for the finite-difference Jacobian)",
    )
    p.add_argument("--dry-run", action="store_true", help="fit and print, write nothing")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    base = with_calibration(load_building(args.building), {})
    cases = [Case(base, c, s) for c, s in tqdm(CALIBRATION_CASES, desc="EnergyPlus references")]
    before = {f"{c.city}/{c.schedule}": case_errors(base, c) for c in cases}
    values, report = fit(base, cases, args.max_evals)
    calibrated = with_calibration(base, values)
    seconds = time.perf_counter() - t0
    print(json.dumps({"values": values, "report": report, "seconds": round(seconds)}, indent=1))
    for c in cases:
        key = f"{c.city}/{c.schedule}"
        a, b = before[key], case_errors(calibrated, c)
        print(
            f"{key:28s} MAE {a['mae']:.2f} -> {b['mae']:.2f} °C, occupied "
            f"{a['mae_occupied']:.2f} -> {b['mae_occupied']:.2f} °C, worst month energy "
            f"{a['max_month_energy_error']:+.1%} -> {b['max_month_energy_error']:+.1%}"
        )
    if not args.dry_run:
        cmd = " ".join(["python -m envs.calibrate", *(argv if argv is not None else sys.argv[1:])])
        write_calibration(values, report, args.building, seconds, cmd)
        print(f"wrote [calibration] to {args.building}")


if __name__ == "__main__":
    main()
