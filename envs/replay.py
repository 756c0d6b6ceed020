"""Replay a year of per-zone setpoints in the RC building (the counterpart of an EnergyPlus run).

Used by the calibration and the fidelity report: the same setpoint schedule goes through
``envs.energyplus.run_energyplus`` and :func:`replay`, and the two outputs are compared step
by step. Also defines the reference schedules both use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs.building import Building
from envs.energyplus.setpoints import SetpointSchedule, calendar_1991
from envs.layout import N_ZONES
from envs.rules import SETPOINT_HIGH, STEPS_PER_DAY, STEPS_PER_HOUR, YEAR_STEPS, is_summer
from envs.schema import RECORD
from envs.simulator import (
    BuildingSimulator,
    episode_arrays,
    initial_state,
    make_plant,
    year_inputs,
)
from envs.sizing import sized_for_site
from envs.solar import SolarGains
from envs.weather import StepWeather

WARMUP_DAYS = 7


@dataclass(frozen=True)
class Replay:
    """RC outputs for a year, one row per 15-minute step.

    Attributes:
        zone_temperature: ``(35040, 5)`` °C at each step's end.
        power_w: ``(35040,)`` HVAC electric power; heating_w, cooling_w, fan_w likewise.
    """

    zone_temperature: np.ndarray
    power_w: np.ndarray
    heating_w: np.ndarray
    cooling_w: np.ndarray
    fan_w: np.ndarray


def replay(
    building: Building,
    weather: StepWeather,
    heating: np.ndarray,
    cooling: np.ndarray,
    solar: SolarGains | None = None,
) -> Replay:
    """Run the RC building through a year of setpoints.

    Args:
        heating, cooling: ``(35040, 5)`` per-zone setpoints (°C), clipped to [15, 30].
        solar: precomputed solar gains for ``weather`` (optional, saves the pvlib call).

    The state is warmed up over the schedule's own last week (the year wraps around).
    """
    if heating.shape != (YEAR_STEPS, N_ZONES) or cooling.shape != (YEAR_STEPS, N_ZONES):
        raise ValueError(
            f"setpoints must be ({YEAR_STEPS}, {N_ZONES}) arrays, got "
            f"{heating.shape} and {cooling.shape}"
        )
    building = sized_for_site(
        building, weather.location.key, weather.location.elevation, weather.location.latitude
    )
    plant = make_plant(building)
    year = year_inputs(building, weather, (), solar=solar)
    warm = WARMUP_DAYS * STEPS_PER_DAY
    index = (np.arange(-warm, YEAR_STEPS + 1)) % YEAR_STEPS
    arrays = episode_arrays(building, plant, year, index, weather.dry_bulb[index], (0.1, 1.0))
    actions = np.ascontiguousarray(np.hstack([heating, cooling])[index], dtype=np.float32)
    sim = BuildingSimulator(plant, arrays, initial_state())
    for i in range(warm):
        sim.step(actions[i])
    rec = RECORD.zeros(YEAR_STEPS)
    for t in range(YEAR_STEPS):
        sim.step(actions[warm + t], rec[t])
    return Replay(
        zone_temperature=RECORD.get(rec, "temp").copy(),
        power_w=RECORD.get(rec, "power").copy(),
        heating_w=RECORD.get(rec, "heat").copy(),
        cooling_w=RECORD.get(rec, "cool").copy(),
        fan_w=RECORD.get(rec, "fan").copy(),
    )


def random_hourly_schedule(seed: int) -> SetpointSchedule:
    """Per-zone setpoints redrawn every hour: heating uniform in [15, 24] °C, cooling 1–6 K
    above it (capped at 30): excites the dynamics across the action range."""
    rng = np.random.default_rng(seed)
    hours = YEAR_STEPS // STEPS_PER_HOUR
    h = rng.uniform(15.0, 24.0, (hours, N_ZONES))
    c = np.minimum(h + rng.uniform(1.0, 6.0, (hours, N_ZONES)), SETPOINT_HIGH)
    return SetpointSchedule(
        np.repeat(h, STEPS_PER_HOUR, axis=0),
        np.repeat(c, STEPS_PER_HOUR, axis=0),
        label=f"random hourly (seed {seed})",
    )


def sinergym_schedule() -> SetpointSchedule:
    """Sinergym's RBC5Zone: (23, 26) °C Jun 1–Sep 30, (20, 23.5) °C otherwise."""
    summer = is_summer(calendar_1991()[0])[:, None]  # the comfort band's seasons
    return SetpointSchedule(
        np.repeat(np.where(summer, 23.0, 20.0), N_ZONES, 1),
        np.repeat(np.where(summer, 26.0, 23.5), N_ZONES, 1),
        label="Sinergym RBC5Zone",
    )


#: Schedules used to calibrate, and the ones held out for the fidelity report.
CALIBRATION_SCHEDULES = {
    "default": SetpointSchedule.building_default,
    "constant": lambda: SetpointSchedule.constant(20.0, 25.0),
    "random": lambda: random_hourly_schedule(0),
}
HOLDOUT_SCHEDULES = {
    "sinergym-rbc": sinergym_schedule,
    "random-holdout": lambda: random_hourly_schedule(1),
}
