"""The building simulator: a year of exogenous inputs, episodes over a period, the state.

:class:`YearInputs` folds one weather year into per-step arrays (calendar, schedules, solar,
sol-air temperatures, COP, comfort band, reward weight) once per weather file.
:class:`BuildingSimulator` holds the RC state and advances it with :func:`envs.kernel.
step_kernel`; it is also the public *model of this building* (``copy()``, ``step()``) that the
oracle MPC may use — no other agent may.

Episode indexing wraps around the TMY year, so a period may start anywhere and its forecast
and warm-up may reach across New Year.
"""

from __future__ import annotations

import copy as _copy
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from envs import kernel
from envs.building import Building, load_building
from envs.dx_coil import DX_COLS, rated_bypass_constant
from envs.schedules import day_type_of, default_setpoints
from envs.sizing import standard_air_density
from envs.solar import SolarGains, solar_gains
from envs.thermal import (
    AIR,
    N_INPUTS,
    N_NODES,
    N_ZONES,
    PLENUM,
    RHO_AIR,
    RHO_CP_AIR,
    U_GROUND,
    U_OUT,
    U_Q_AIR,
    U_Q_MASS,
    U_Q_PLENUM,
    U_SOLAIR_PLENUM,
    U_SOLAIR_ROOF,
    U_SOLAIR_WALL,
    U_SUPPLY,
    build_network,
    design_capacities,
    discretize,
    people_sensible_coefficients,
    radiant_to_mass_fraction,
    site_flow_factor,
    zone_max_flows,
)
from envs.weather import StepWeather

STEPS_PER_HOUR = 4
DT = 3600.0 / STEPS_PER_HOUR
YEAR_STEPS = 8760 * STEPS_PER_HOUR
WINTER_BAND = (20.0, 23.5)
SUMMER_BAND = (23.0, 26.0)
LAMBDA_E = 1e-4
LAMBDA_T = 1.0
H_FG = 2.45e6  # J/kg, latent heat of water near 20 °C
INITIAL_HUMIDITY = 0.008  # kg/kg at the start of the warm-up (it forgets it within days)


@dataclass(frozen=True)
class Plant:
    """Discretised network and HVAC constants shared by every episode of one building."""

    ad: np.ndarray  # (12, 12)
    bd: np.ndarray  # (12, 20)
    bq_air: np.ndarray  # (12, 5)
    bq_mass: np.ndarray  # (12, 5)
    gq: np.ndarray  # (5, 5)
    capacity: np.ndarray  # (12,) J/K
    cap_heating: np.ndarray  # (5,) W
    cap_cooling: np.ndarray  # (5,) W
    people_c: np.ndarray  # (3,)
    people_rad: np.ndarray  # (5,)
    area_frac: np.ndarray  # (5,)
    mats: np.ndarray  # (12, 24) [Ad | Bq_air | Bq_mass | Bd supply air | Bd plenum heat]
    consts: np.ndarray  # (kernel.CONST_COLS,) for the kernel


def make_plant(building: Building) -> Plant:
    """Discretise the building's network at the 15-minute step and size its HVAC."""
    net = build_network(building)
    a, b = net.continuous()
    ad, bd = discretize(a, b, DT)
    cap_h, cap_c = design_capacities(building, net)
    h, sz, cal = building.hvac, building.sizing, building.calibration
    v_max = zone_max_flows(building)
    v_min = v_max * sz["zone_min_flow_fraction"]
    area = np.array([z.floor_area for z in building.zones])
    bq_air = np.ascontiguousarray(bd[:, U_Q_AIR : U_Q_AIR + N_ZONES])
    bq_mass = np.ascontiguousarray(bd[:, U_Q_MASS : U_Q_MASS + N_ZONES])
    people_c = np.array(people_sensible_coefficients(building.activity_w_per_person))
    to_mass = radiant_to_mass_fraction(building)
    people_rad = np.array([z.people_radiant_fraction for z in building.zones]) * to_mass
    plant_scalars = [
        sz["supply_air_temperature"] + cal.get("supply_air_offset", 0.0),
        RHO_CP_AIR,
        h["economizer_min_dry_bulb"],
        h["economizer_max_dry_bulb"],
        sz["fan_design_w"] * cal.get("fan_scale", 1.0),
        sz["design_flow_m3s"],
        *h["fan_power_coefficients"],
        h["fan_minimum_flow_fraction"],
        h["heating_efficiency"],
        sz["main_heating_efficiency"],
        sz["basin_heater_w"],
        sz["basin_heater_setpoint"],
        cal.get("cooling_load_scale", 1.0),
        sz["supply_air_temperature_min"],
        h["fan_motor_in_airstream_fraction"],
    ]
    latent = [building.activity_w_per_person, RHO_AIR * H_FG]
    plenum = [building.plenum["air_convection_w_per_k"], net.capacity[PLENUM]]
    consts = np.concatenate(
        [
            people_c,
            people_rad,
            cap_h,
            cap_c,
            v_min,
            area / area.sum(),
            plant_scalars,
            v_max,
            latent,
            dx_constants(building),
            plenum,
            net.capacity[:N_ZONES],
        ]
    )
    assert consts.shape == (kernel.CONST_COLS,)
    return Plant(
        ad=ad,
        bd=bd,
        bq_air=bq_air,
        bq_mass=bq_mass,
        gq=np.ascontiguousarray(bd[AIR, U_Q_AIR : U_Q_AIR + N_ZONES]),
        capacity=net.capacity,
        cap_heating=cap_h,
        cap_cooling=cap_c,
        people_c=people_c,
        people_rad=people_rad,
        area_frac=area / area.sum(),
        mats=np.ascontiguousarray(
            np.hstack(
                [
                    ad,
                    bq_air,
                    bq_mass,
                    bd[:, U_SUPPLY : U_SUPPLY + 1],
                    bd[:, U_Q_PLENUM : U_Q_PLENUM + 1],
                ]
            )
        ),
        consts=consts,
    )


def dx_constants(building: Building) -> np.ndarray:
    """The DX coil's block of the kernel constants ``(dx_coil.DX_COLS,)`` (see
    :mod:`envs.dx_coil`): rated capacities, COPs, bypass constants, curves, the moisture mass."""
    h, sz = building.hvac, building.sizing
    volume = sum(z.volume for z in building.zones) + building.plenum["volume"]
    out = np.concatenate(
        [
            [
                sz["dx_capacity_w"],
                sz["dx_capacity_low_speed_w"],
                h["cooling_cop"],
                h["cooling_cop_low_speed"],
                sz["dx_rated_flow_m3s"],
                rated_bypass_constant(
                    sz["dx_capacity_w"], sz["dx_rated_shr"], sz["dx_rated_flow_m3s"]
                ),
                rated_bypass_constant(
                    sz["dx_capacity_low_speed_w"],
                    sz["dx_rated_shr_low_speed"],
                    sz["dx_rated_flow_low_speed_m3s"],
                ),
            ],
            h["cooling_cap_ft"],
            h["cooling_cap_ft_low_speed"],
            h["cooling_eir_ft"],
            h["cooling_eir_ft_low_speed"],
            h["cooling_ft_x_range"],
            h["cooling_eir_ft_y_range"],
            h["cooling_cap_fflow"],
            h["cooling_eir_fflow"],
            h["cooling_fflow_range"],
            h["cooling_plf"],
            [RHO_AIR * volume, RHO_AIR, building.calibration.get("dx_high_speed_eir_scale", 1.0)],
        ]
    )
    assert out.shape == (DX_COLS,)
    return out


@dataclass
class YearInputs:
    """Per-step exogenous arrays for one weather year, ``(35040, ...)`` each."""

    weather: StepWeather
    calendar: np.ndarray  # (n, 5) month, day, hour, day_of_week, holiday
    occupants: np.ndarray  # (n, 5)
    infiltration_sched: np.ndarray  # (n,)
    heat_air: np.ndarray  # (n, 5) solar + convective internal gains, W
    heat_mass: np.ndarray  # (n, 5) radiant internal gains + solar on the mass, W
    heat_plenum: np.ndarray  # (n,) lights' return-air share (into the plenum air), W
    solair_add_wall: np.ndarray  # (n, 5) sol-air minus outdoor temperature, K
    solair_add_plenum: np.ndarray  # (n,)
    solair_add_roof: np.ndarray  # (n,)
    ground: np.ndarray  # (n,)
    comfort: np.ndarray  # (n, 2)
    min_oa: np.ndarray  # (n,) Min OA Sched
    terminal_oa: np.ndarray  # (n, 5) the VAV terminals' outdoor-air requirement, m³/s


def _calendar(weather: StepWeather, holidays: tuple[str, ...]) -> np.ndarray:
    t = weather.times
    mmdd = np.array([f"{m:02d}-{d:02d}" for m, d in zip(t.month, t.day, strict=True)])
    hol = np.isin(mmdd, np.array(holidays, dtype=str)) if holidays else np.zeros(len(t), bool)
    return np.column_stack(
        [t.month, t.day, t.hour + t.minute / 60.0, t.day_of_week, hol.astype(float)]
    ).astype(float)


def year_inputs(
    building: Building,
    weather: StepWeather,
    holidays: tuple[str, ...],
    solar: SolarGains | None = None,
) -> YearInputs:
    """Fold a weather year and the building's schedules into per-step arrays.

    Args:
        solar: precomputed :func:`envs.solar.solar_gains` for this weather (they do not depend
            on the calibration), to skip pvlib when the same year is folded many times.
    """
    cal = _calendar(weather, holidays)
    doy = weather.times.day_of_year.to_numpy()
    mid_hour = cal[:, 2] + 0.5 / STEPS_PER_HOUR
    kind = day_type_of(cal[:, 3], cal[:, 4])
    sch = {k: s.evaluate(doy, mid_hour, kind) for k, s in building.schedules.items()}
    sol = solar if solar is not None else weather_solar(building, weather)
    window_gain = sol.window_gain * building.calibration.get("solar_scale", 1.0)
    to_mass = radiant_to_mass_fraction(building)
    zones = building.zones
    occ = np.column_stack([z.people * sch["occupy_1"] for z in zones])
    lights = np.column_stack([z.lights_w * sch["lights_1"] for z in zones])
    equip = np.column_stack([z.equipment_w * sch["equip_1"] for z in zones])
    ret = np.array([z.lights_return_air_fraction for z in zones])
    rad_l = np.array([z.lights_radiant_fraction + z.lights_visible_fraction for z in zones])
    rad_e = np.array([z.equipment_radiant_fraction for z in zones])
    c = building.constructions
    summer = (cal[:, 0] >= 6) & (cal[:, 0] <= 9)
    comfort = np.where(summer[:, None], SUMMER_BAND, WINTER_BAND)
    month = cal[:, 0].astype(int) - 1
    wind = np.asarray(weather.wind_speed, dtype=float)
    zone_wind = np.array([z.infiltration_wind_factor for z in zones])
    return YearInputs(
        weather=weather,
        calendar=cal,
        occupants=occ,
        infiltration_sched=sch["infil_sch"],
        heat_air=(
            (1 - to_mass) * (window_gain + lights * rad_l + equip * rad_e)
            + lights * (1 - ret - rad_l)
            + equip * (1 - rad_e)
        ),
        heat_mass=to_mass * (window_gain + lights * rad_l + equip * rad_e),
        heat_plenum=(lights * ret).sum(axis=1),
        solair_add_wall=(
            c["wall_solar_absorptance"]
            * sol.wall_irradiance
            / outside_h(c["wall_outside_h"], wind[:, None] * zone_wind[None, :])
        ),
        solair_add_plenum=c["wall_solar_absorptance"]
        * sol.plenum_wall_irradiance
        / outside_h(c["wall_outside_h"], wind * c["plenum_wall_wind_factor"]),
        solair_add_roof=(
            c["roof_solar_absorptance"]
            * sol.roof_irradiance
            / outside_h(c["roof_outside_h"], wind * c["roof_wind_factor"])
            - building.model["sky_temperature_correction"]
        ),
        ground=np.asarray(building.ground_monthly)[month],
        comfort=comfort,
        min_oa=sch["min_oa_sched"],
        terminal_oa=terminal_outdoor_air(building, occ),
    )


def terminal_outdoor_air(building: Building, occupants: np.ndarray) -> np.ndarray:
    """Each VAV terminal's outdoor-air requirement ``(n, 5)`` m³/s for the occupants ``(n, 5)``:
    the terminals' DesignSpecification:OutdoorAir (per person + per m² floor, times its
    schedule). EnergyPlus keeps each terminal's flow at least at this over the air loop's
    outdoor-air fraction, which at night (Min OA Sched 0.02) lifts the larger zones above their
    constant minimum flow (see :func:`envs.kernel._terminal_minimum`)."""
    h = building.hvac
    area = np.array([z.floor_area for z in building.zones])
    return h.get("terminal_oa_schedule", 0.0) * (
        h.get("terminal_oa_per_person", 0.0) * occupants
        + h.get("terminal_oa_per_area", 0.0) * area[None, :]
    )


def outside_h(coefficients: list[float], wind: np.ndarray) -> np.ndarray:
    """The outside surface's combined coefficient W/(m²K) at the local wind ``wind`` m/s (any
    shape): EnergyPlus's SimpleCombined ``D + E V + F V²``; the sol-air temperature rises
    by ``α I / h`` over the outdoor air."""
    d, e, f = coefficients
    return d + e * wind + f * wind * wind


def weather_solar(building: Building, weather: StepWeather) -> SolarGains:
    """Solar gains of the building's windows and facades for a weather year (pvlib)."""
    loc = weather.location
    return solar_gains(
        building,
        weather.midpoints,
        loc.latitude,
        loc.longitude,
        loc.tz_hours,
        loc.elevation,
        weather.dni,
        weather.dhi,
        weather.ghi,
    )


@dataclass
class EpisodeArrays:
    """What the kernel reads, for one episode (warm-up + period + forecast margin).

    Attributes:
        table: ``(n, kernel.EP_COLS)``; columns named by ``kernel.EP_*``.
        u: ``(n, 20)`` the exogenous inputs (for energy-balance checks).
    """

    table: np.ndarray
    u: np.ndarray

    @property
    def t_out(self) -> np.ndarray:
        return self.table[:, kernel.EP_TOUT]

    @property
    def comfort(self) -> np.ndarray:
        return self.table[:, kernel.EP_COMFORT : kernel.EP_COMFORT + 2]

    @property
    def weight(self) -> np.ndarray:
        return self.table[:, kernel.EP_WEIGHT : kernel.EP_WEIGHT + 3]

    @property
    def occ(self) -> np.ndarray:
        return self.table[:, kernel.EP_OCC : kernel.EP_OCC + N_ZONES]


def episode_arrays(
    building: Building,
    plant: Plant,
    year: YearInputs,
    index: np.ndarray,
    dry_bulb: np.ndarray,
    reward_weights: tuple[float, float],
) -> EpisodeArrays:
    """Kernel inputs for the steps ``index`` (year indices) with outdoor temperature ``dry_bulb``.

    Args:
        index: ``(n,)`` indices into the year arrays.
        dry_bulb: ``(n,)`` outdoor temperature for those steps (possibly with noise).
        reward_weights: energy weight ``w`` when occupied and when not.
    """
    w = year.weather
    n = len(index)
    u = np.zeros((n, N_INPUTS))
    u[:, U_OUT] = dry_bulb
    u[:, U_SOLAIR_WALL : U_SOLAIR_WALL + N_ZONES] = dry_bulb[:, None] + year.solair_add_wall[index]
    u[:, U_SOLAIR_PLENUM] = dry_bulb + year.solair_add_plenum[index]
    u[:, U_SOLAIR_ROOF] = dry_bulb + year.solair_add_roof[index]
    u[:, U_GROUND] = year.ground[index]
    u[:, U_Q_AIR : U_Q_AIR + N_ZONES] = year.heat_air[index]
    u[:, U_Q_MASS : U_Q_MASS + N_ZONES] = year.heat_mass[index]
    # The plenum node's heat input (u[:, U_Q_PLENUM]) is the return air's, which the kernel
    # computes from each step's flows and the lights' return-air heat (column EP_L_RETURN).
    u[:, U_SUPPLY] = building.sizing["supply_air_temperature"] + building.calibration.get(
        "supply_air_offset", 0.0
    )
    wind = w.wind_speed[index]
    g = np.column_stack(
        [
            RHO_CP_AIR
            * z.infiltration_m3s
            * z.infiltration_wind_coefficient
            * z.infiltration_wind_factor
            * wind
            * year.infiltration_sched[index]
            for z in building.zones
        ]
    )
    g = g * building.calibration.get("infiltration_scale", 1.0)
    air_c = plant.capacity[:N_ZONES]
    ratio = g * DT / air_c
    phi = np.where(ratio > 1e-12, -np.expm1(-ratio) / np.maximum(ratio, 1e-12), 1.0)
    h = building.hvac
    t_cond = condenser_inlet_temperature(building, dry_bulb, w.rel_humidity[index])
    occupied = year.occupants[index].sum(axis=1) > 0
    flow = site_flow_factor(building)  # outdoor-air volumes are EnergyPlus's, at the site
    wgt = np.where(occupied, reward_weights[0], reward_weights[1])
    table = np.column_stack(
        [
            u @ plant.bd.T,
            dry_bulb,
            g * phi,
            year.occupants[index],
            t_cond,
            h["outdoor_air_m3s"] * flow * year.min_oa[index],
            year.comfort[index],
            wgt,
            np.full(n, LAMBDA_E),
            np.full(n, LAMBDA_T),
            humidity_ratio(dry_bulb, w.rel_humidity[index], w.pressure[index]),
            w.pressure[index],
            year.heat_plenum[index],
            year.terminal_oa[index] * flow,
            np.full(n, RHO_AIR / standard_air_density(w.location.elevation)),
        ]
    )
    assert table.shape[1] == kernel.EP_COLS
    return EpisodeArrays(table=np.ascontiguousarray(table, dtype=float), u=u)


def humidity_ratio(
    dry_bulb: np.ndarray, rel_humidity: np.ndarray, pressure: np.ndarray
) -> np.ndarray:
    """Humidity ratio (kg/kg) from °C, % RH and Pa (Magnus saturation pressure)."""
    t = np.asarray(dry_bulb, dtype=float)
    p_w = np.clip(rel_humidity, 0.0, 100.0) / 100.0 * 610.94 * np.exp(17.625 * t / (t + 243.04))
    return 0.621945 * p_w / (np.asarray(pressure, dtype=float) - p_w)


def wet_bulb(dry_bulb: np.ndarray, rel_humidity: np.ndarray) -> np.ndarray:
    """Psychrometric wet-bulb temperature (°C) near sea level, Stull (2011) eq. 1 (±0.3 K)."""
    t, rh = np.asarray(dry_bulb, dtype=float), np.clip(rel_humidity, 5.0, 99.0)
    return (
        t * np.arctan(0.151977 * np.sqrt(rh + 8.313659))
        + np.arctan(t + rh)
        - np.arctan(rh - 1.676331)
        + 0.00391838 * rh**1.5 * np.arctan(0.023101 * rh)
        - 4.686035
    )


def condenser_inlet_temperature(
    building: Building, dry_bulb: np.ndarray, rel_humidity: np.ndarray
) -> np.ndarray:
    """The DX coil's condenser inlet temperature ``(n,)`` °C from the outdoor ``(n,)`` °C and
    % RH: for the building's evaporatively cooled condenser the outdoor wet bulb plus
    (1 − effectiveness) of the wet-bulb depression (EnergyPlus ``DXCoils``), else the dry bulb.
    It is the y of the coil's capacity and EIR curves (:mod:`envs.dx_coil`)."""
    h = building.hvac
    t = np.asarray(dry_bulb, dtype=float)
    if h.get("condenser_type") == "EvaporativelyCooled":
        wb = wet_bulb(t, rel_humidity)
        t = wb + (1.0 - h["evaporative_condenser_effectiveness"]) * (t - wb)
    return t


class BuildingSimulator:
    """The RC building over one episode's arrays: the documented model of this building.

    Attributes:
        x: ``(12,)`` node temperatures, °C (0–4 zone air, 5–9 zone mass, 10 plenum, 11 roof).
        humidity: ``(1,)`` indoor humidity ratio (kg/kg; zones and plenum, well mixed).
        k: the current step index into the episode arrays.
        record: ``(N_REC,)`` the last step's record (see :mod:`envs.kernel` columns).
    """

    def __init__(self, plant: Plant, arrays: EpisodeArrays, x0: np.ndarray, k0: int = 0) -> None:
        self.plant = plant
        self.arrays = arrays
        self.x = np.array(x0, dtype=float)
        self.humidity = np.array([INITIAL_HUMIDITY])
        self.k = int(k0)
        self.record = np.zeros(kernel.N_REC)
        self.n_steps = arrays.table.shape[0]

    def copy(self) -> BuildingSimulator:
        """An independent copy (state and step index); arrays are shared read-only."""
        other = _copy.copy(self)
        other.x = self.x.copy()
        other.humidity = self.humidity.copy()
        other.record = self.record.copy()
        return other

    def step(self, action: np.ndarray, record: np.ndarray | None = None) -> np.ndarray:
        """Advance one step; returns the record row ``(N_REC,)`` (see :mod:`envs.kernel`).

        Args:
            action: ``(10,)`` or ``(2,)`` float setpoints (°C); clipped to [15, 30].
            record: an optional row to write into instead of ``self.record``.

        Raises:
            ValueError: the action holds NaN or infinity (the state is unchanged).
        """
        rec = self.record if record is None else record
        if self.k + 1 >= self.n_steps:  # the compiled kernel does no bounds checks
            raise IndexError(f"step {self.k} is past the {self.n_steps} steps of these arrays")
        status = kernel.step_kernel(
            self.x,
            self.humidity,
            self.k,
            action,
            self.plant.mats,
            self.arrays.table,
            self.plant.consts,
            _NO_HEAD,
            _NO_FORECAST,
            _NO_OBS,
            rec,
        )
        if status < 0:
            raise ValueError(f"action contains NaN or infinity: {np.asarray(action).tolist()}")
        self.k += 1
        return rec

    def warm_up(self, calendar: np.ndarray, steps: int) -> None:
        """Run ``steps`` steps under the building's own thermostat schedule (as EnergyPlus's
        warm-up does) so that the thermal mass is settled; ``calendar``: ``(steps, 5)``."""
        heat, cool = default_setpoints(*calendar[:steps].T)
        # float32, as agents send: the warm-up then also loads the kernel's float32 version.
        actions = np.ascontiguousarray(
            np.repeat(np.column_stack([heat, cool]), N_ZONES, axis=1), dtype=np.float32
        )
        for i in range(steps):
            self.step(actions[i])


_NO_OBS = np.zeros(0, dtype=np.float32)
_NO_HEAD = np.zeros((1, 14), dtype=np.float32)
_NO_FORECAST = np.zeros((9, 1), dtype=np.float32)


def initial_state() -> np.ndarray:
    """Start of the warm-up: every node at 20 °C (the warm-up removes the memory of it)."""
    return np.full(N_NODES, 20.0)


@lru_cache(maxsize=4)
def building_and_plant(path: str | None = None) -> tuple[Building, Plant]:
    """The (cached per path) building as loaded and its discretised plant: not sized for a
    weather site (the env sizes it, :func:`envs.sizing.sized_for_site`)."""
    b = load_building(path)
    return b, make_plant(b)
