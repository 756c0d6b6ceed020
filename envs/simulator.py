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
from envs.dx_coil import rated_bypass_constant
from envs.reward import LAMBDA_E, LAMBDA_T
from envs.rules import STEP_SECONDS, STEPS_PER_HOUR, comfort_band, hemisphere_of
from envs.rules import SUMMER_BAND as SUMMER_BAND  # re-exported: importers move to envs.rules
from envs.rules import WINTER_BAND as WINTER_BAND
from envs.rules import YEAR_STEPS as YEAR_STEPS
from envs.schedules import day_type_of, default_setpoints
from envs.schema import CONSTANTS, DX, EPISODE, RECORD
from envs.sizing import standard_air_density
from envs.solar import SolarGains, solar_gains
from envs.step_io import (
    ACTION_SHAPES,
    KERNEL_DTYPES,
    ObservationBuilder,
    as_array,
    kernel_setpoints,
    non_finite_error,
)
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
    single_threaded_blas,
    site_flow_factor,
    zone_max_flows,
)
from envs.weather import StepWeather

DT = STEP_SECONDS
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
    consts: np.ndarray  # (CONSTANTS.width,) for the kernel, fields of envs.schema.CONSTANTS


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
    consts = CONSTANTS.pack(
        {
            "people": people_c,
            "rad": people_rad,
            "cap_h": cap_h,
            "cap_c": cap_c,
            "v_min": v_min,
            "area": area / area.sum(),
            "ts": sz["supply_air_temperature"] + cal.supply_air_offset,
            "rhocp": RHO_CP_AIR,
            "econ_lo": h["economizer_min_dry_bulb"],
            "econ_hi": h["economizer_max_dry_bulb"],
            "fan_w": sz["fan_design_w"] * cal.fan_scale,
            "v_design": sz["design_flow_m3s"],
            "fan_c": h["fan_power_coefficients"],
            "fan_min": h["fan_minimum_flow_fraction"],
            "reheat_eff": h["heating_efficiency"],
            "main_eff": sz["main_heating_efficiency"],
            "basin_w": sz["basin_heater_w"],
            "basin_sp": sz["basin_heater_setpoint"],
            "cool_scale": cal.cooling_load_scale,
            "ts_min": sz["supply_air_temperature_min"],
            "fan_air": h["fan_motor_in_airstream_fraction"],
            "v_max": v_max,
            "activity": building.activity_w_per_person,
            "rho_hfg": RHO_AIR * H_FG,
            "dx": dx_constants(building),
            "plenum_g": building.plenum["air_convection_w_per_k"],
            "plenum_cap": net.capacity[PLENUM],
            "air_cap": net.capacity[:N_ZONES],
        }
    )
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
    """The DX coil's block of the kernel constants ``(DX.width,)``, fields of
    :data:`envs.schema.DX`: rated capacities, COPs, bypass constants, curves, the moisture mass."""
    h, sz = building.hvac, building.sizing
    volume = sum(z.volume for z in building.zones) + building.plenum["volume"]
    return DX.pack(
        {
            "cap_hs": sz["dx_capacity_w"],
            "cap_ls": sz["dx_capacity_low_speed_w"],
            "cop_hs": h["cooling_cop"],
            "cop_ls": h["cooling_cop_low_speed"],
            "v_rated": sz["dx_rated_flow_m3s"],
            "a0_hs": rated_bypass_constant(
                sz["dx_capacity_w"], sz["dx_rated_shr"], sz["dx_rated_flow_m3s"]
            ),
            "a0_ls": rated_bypass_constant(
                sz["dx_capacity_low_speed_w"],
                sz["dx_rated_shr_low_speed"],
                sz["dx_rated_flow_low_speed_m3s"],
            ),
            "capft_hs": h["cooling_cap_ft"],
            "capft_ls": h["cooling_cap_ft_low_speed"],
            "eirft_hs": h["cooling_eir_ft"],
            "eirft_ls": h["cooling_eir_ft_low_speed"],
            "x_range": h["cooling_ft_x_range"],
            "y_range": h["cooling_eir_ft_y_range"],
            "capff": h["cooling_cap_fflow"],
            "eirff": h["cooling_eir_fflow"],
            "ff_range": h["cooling_fflow_range"],
            "plf": h["cooling_plf"],
            "moisture_mass": RHO_AIR * volume,
            "rho": RHO_AIR,
            "hs_scale": building.calibration.dx_high_speed_eir_scale,
        }
    )


@dataclass
class YearInputs:
    """Per-step exogenous arrays for one weather year, ``(35040, ...)`` each."""

    weather: StepWeather
    calendar: np.ndarray  # (n, 5) CALENDAR_FIELDS: month, day, hour, day_of_week, holiday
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


#: The columns of ``YearInputs.calendar``, by their observation names (:mod:`envs.layout`).
CALENDAR_FIELDS = ("month", "day_of_month", "hour", "day_of_week", "holiday")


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
    hemisphere: str = "auto",
) -> YearInputs:
    """Fold a weather year and the building's schedules into per-step arrays.

    Args:
        solar: precomputed :func:`envs.solar.solar_gains` for this weather (they do not depend
            on the calibration), to skip pvlib when the same year is folded many times.
        hemisphere: the comfort band's seasons (:func:`envs.rules.comfort_band`): ``"north"``,
            ``"south"``, or ``"auto"``, the weather site's (:func:`envs.rules.hemisphere_of`).
    """
    cal = _calendar(weather, holidays)
    doy = weather.times.day_of_year.to_numpy()
    mid_hour = cal[:, 2] + 0.5 / STEPS_PER_HOUR
    kind = day_type_of(cal[:, 3], cal[:, 4])
    sch = {k: s.evaluate(doy, mid_hour, kind) for k, s in building.schedules.items()}
    sol = solar if solar is not None else weather_solar(building, weather)
    window_gain = sol.window_gain * building.calibration.solar_scale
    to_mass = radiant_to_mass_fraction(building)
    zones = building.zones
    occ = np.column_stack([z.people * sch["occupy_1"] for z in zones])
    lights = np.column_stack([z.lights_w * sch["lights_1"] for z in zones])
    equip = np.column_stack([z.equipment_w * sch["equip_1"] for z in zones])
    ret = np.array([z.lights_return_air_fraction for z in zones])
    rad_l = np.array([z.lights_radiant_fraction + z.lights_visible_fraction for z in zones])
    rad_e = np.array([z.equipment_radiant_fraction for z in zones])
    c = building.constructions
    if hemisphere == "auto":
        hemisphere = hemisphere_of(weather.location.latitude)
    comfort = np.column_stack(comfort_band(cal[:, 0], hemisphere))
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
    return h.terminal_oa_schedule * (
        h.terminal_oa_per_person * occupants + h.terminal_oa_per_area * area[None, :]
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
        table: ``(n, EPISODE.width)``, the fields of :data:`envs.schema.EPISODE` (read them
            with :meth:`field`).
        u: ``(n, 20)`` the exogenous inputs (for energy-balance checks).
    """

    table: np.ndarray
    u: np.ndarray

    def field(self, name: str) -> np.ndarray:
        """A view of one field of the table: ``(n,)``, or ``(n, size)`` for a wider one."""
        return EPISODE.get(self.table, name)

    @property
    def t_out(self) -> np.ndarray:
        return self.field("t_out")

    @property
    def comfort(self) -> np.ndarray:
        return self.field("comfort")

    @property
    def occ(self) -> np.ndarray:
        return self.field("occ")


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
    u[:, U_SUPPLY] = CONSTANTS.get(plant.consts, "ts")  # the warmest supply air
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
    g = g * building.calibration.infiltration_scale
    air_c = plant.capacity[:N_ZONES]
    ratio = g * DT / air_c
    phi = np.where(ratio > 1e-12, -np.expm1(-ratio) / np.maximum(ratio, 1e-12), 1.0)
    h = building.hvac
    t_cond = condenser_inlet_temperature(building, dry_bulb, w.rel_humidity[index])
    occupied = year.occupants[index].sum(axis=1) > 0
    flow = site_flow_factor(building)  # outdoor-air volumes are EnergyPlus's, at the site
    wgt = np.where(occupied, reward_weights[0], reward_weights[1])
    with single_threaded_blas():  # the same bits for every thread count
        exogenous = u @ plant.bd.T
    table = EPISODE.pack_rows(
        {
            "w": exogenous,
            "t_out": dry_bulb,
            "g_inf": g * phi,
            "occ": year.occupants[index],
            "t_cond": t_cond,
            "oa": h["outdoor_air_m3s"] * flow * year.min_oa[index],
            "comfort": year.comfort[index],
            "energy_weight": wgt,
            "lambda_e": LAMBDA_E,
            "lambda_t": LAMBDA_T,
            "w_out": humidity_ratio(dry_bulb, w.rel_humidity[index], w.pressure[index]),
            "pressure": w.pressure[index],
            "l_return": year.heat_plenum[index],
            "oa_zone": year.terminal_oa[index] * flow,
            "fan_volume": RHO_AIR / standard_air_density(w.location.elevation),
        },
        n,
    )
    return EpisodeArrays(table=table, u=u)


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
    if h.condenser_type == "EvaporativelyCooled":
        wb = wet_bulb(t, rel_humidity)
        t = wb + (1.0 - h["evaporative_condenser_effectiveness"]) * (t - wb)
    return t


_REC_SHAPE, _F64 = (RECORD.width,), np.dtype(np.float64)


class BuildingSimulator:
    """The RC building over one episode's arrays: the documented model of this building.

    Attributes:
        x: ``(12,)`` node temperatures, °C (0–4 zone air, 5–9 zone mass, 10 plenum, 11 roof).
        humidity: ``(1,)`` indoor humidity ratio (kg/kg; zones and plenum, well mixed).
        k: the current step index into the episode arrays.
        record: ``(N_REC,)`` the last step's record (fields of :data:`envs.schema.RECORD`).
        clipped: how many action values the last step clipped to [15, 30].
        observer: the episode's :class:`ObservationBuilder`, given at construction (None:
            ``step`` gives no observation).
        observation: ``(obs_dim,)`` float32, the observation that the last
            ``step(..., observe=True)`` wrote (``(0,)`` without an observer).
    """

    def __init__(
        self,
        plant: Plant,
        arrays: EpisodeArrays,
        x0: np.ndarray,
        k0: int = 0,
        observer: ObservationBuilder | None = None,
    ) -> None:
        self.plant = plant  # a property: the kernel's arrays are read from it once
        self.arrays = arrays
        self.x = np.array(x0, dtype=float)
        self.humidity = np.array([INITIAL_HUMIDITY])
        self.k = int(k0)
        self.record = np.zeros(RECORD.width)
        self.clipped = 0
        self.n_steps = arrays.table.shape[0]
        if observer is not None and observer.n_steps != self.n_steps:
            raise ValueError(
                f"the observation builder has {observer.n_steps} rows, the episode arrays "
                f"{self.n_steps}; build both over the same episode index"
            )
        self.observer = observer
        if observer is None:
            self.observation = np.zeros(0, dtype=np.float32)
            self._last_observed = -1  # observe=True is refused
            self._observe = _NO_OBSERVE
        else:
            self.observation = np.zeros(observer.layout.dim, dtype=np.float32)
            ob = observer
            self._observe = (ob.head, ob.forecast, ob.zone_at, ob.forecast_at)
            # The last step whose next observation has its whole forecast in the arrays.
            self._last_observed = self.n_steps - 2 - observer.layout.forecast_steps

    @property
    def plant(self) -> Plant:
        """The discretised network and HVAC constants (may be replaced, e.g. by a variant)."""
        return self._plant

    @plant.setter
    def plant(self, plant: Plant) -> None:
        self._plant = plant
        self._mats, self._consts = plant.mats, plant.consts

    @property
    def arrays(self) -> EpisodeArrays:
        """The episode's exogenous arrays (may be replaced by arrays of the same length)."""
        return self._arrays

    @arrays.setter
    def arrays(self, arrays: EpisodeArrays) -> None:
        self._arrays = arrays
        self._table = arrays.table

    def copy(self) -> BuildingSimulator:
        """An independent copy (state, step index, outputs); arrays are shared read-only."""
        other = _copy.copy(self)
        other.x = self.x.copy()
        other.humidity = self.humidity.copy()
        other.record = self.record.copy()
        other.observation = self.observation.copy()
        return other

    def step(
        self, action: np.ndarray, record: np.ndarray | None = None, observe: bool = False
    ) -> np.ndarray:
        """Advance one step; returns the record row ``(N_REC,)`` (see :mod:`envs.schema`).

        Args:
            action: ``(10,)`` [heating 1..5, cooling 1..5] or ``(2,)`` (heating, cooling) for
                every zone, °C, any real dtype; clipped to [15, 30] (counted in ``clipped``).
            record: an optional ``(N_REC,)`` float64 row to write into instead of
                ``self.record``.
            observe: also write the observation of the new step into ``observation`` (needs
                ``observer``).

        Raises:
            ValueError: the action has another shape, a dtype that is not a real number type,
                or holds NaN or infinity; ``record`` has the wrong shape or dtype; ``observe``
                without an observer. Nothing is changed.
            IndexError: the episode arrays (or the observation's forecast) end here.
        """
        a = action if type(action) is np.ndarray else as_array(action)
        if a.shape not in ACTION_SHAPES:
            raise ValueError(
                f"action has shape {a.shape}, expected (10,) (heating setpoints of zones 1-5, "
                "then cooling) or (2,) (one heating, cooling pair for every zone)"
            )
        if a.dtype not in KERNEL_DTYPES or not a.flags.carray:
            a = kernel_setpoints(a, "(10,) or (2,)")
        rec = self.record if record is None else record
        if rec.shape != _REC_SHAPE or rec.dtype != _F64:
            raise ValueError(
                f"record must be a {_REC_SHAPE} float64 array, got {rec.shape} {rec.dtype}"
            )
        if observe:
            if self.k > self._last_observed:  # the compiled kernel does no bounds checks
                if self.observer is None:
                    raise ValueError("this simulator has no observer: build it with observer=...")
                raise IndexError(f"step {self.k}: its observation's forecast is past the arrays")
            head, forecast, zone_at, fc_at = self._observe
            out = self.observation
        else:
            if self.k + 1 >= self.n_steps:
                raise IndexError(f"step {self.k} is past the {self.n_steps} steps of these arrays")
            head, forecast, zone_at, fc_at = _NO_OBSERVE
            out = _NO_OBS
        status = kernel.step_kernel(
            self.x,
            self.humidity,
            self.k,
            a,
            self._mats,
            self._table,
            self._consts,
            head,
            forecast,
            zone_at,
            fc_at,
            out,
            rec,
        )
        if status < 0:  # NOT_FINITE (BAD_LENGTH cannot come back: the shape is checked above)
            raise non_finite_error(a)
        self.clipped = status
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
# The kernel's observation arguments (head, forecast, offsets) when it writes none.
_NO_OBSERVE = (np.zeros((0, 0), dtype=np.float32), np.zeros((0, 0), dtype=np.float32), 0, 0)


def initial_state() -> np.ndarray:
    """Start of the warm-up: every node at 20 °C (the warm-up removes the memory of it)."""
    return np.full(N_NODES, 20.0)


@lru_cache(maxsize=4)
def building_and_plant(path: str | None = None) -> tuple[Building, Plant]:
    """The (cached per path) building as loaded and its discretised plant: not sized for a
    weather site (the env sizes it, :func:`envs.sizing.sized_for_site`)."""
    b = load_building(path)
    return b, make_plant(b)
