"""Building parameters: the data file ``envs/buildings/five_zone.toml`` loaded and validated.

The file is written by ``python -m envs.derive.derive_building <epJSON>`` and records each
number's source. This module is the building's public metadata (floor areas, zone names,
schedules); the RC network itself is assembled in :mod:`envs.thermal`.

Every section of the file loads into a frozen dataclass with typed fields (:class:`Hvac`,
:class:`Sizing`, :class:`Calibration`, ...). The optional keys' defaults are declared here, once,
as the fields' defaults, so a loaded building always has every key; a key the dataclass does not
know is refused at load. The sections also read as read-only mappings (``building.hvac["x"]`` is
``building.hvac.x``) and cannot be changed in place: a modified building is a new one,
``dataclasses.replace(building, calibration=replace_params(building.calibration, {...}))``, so a
building cached by :func:`load_building` is never changed under another caller's feet.
"""

from __future__ import annotations

import dataclasses
import tomllib
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from envs.frozen import FrozenMap, Params, coerce_value, field_types, params_from, replace_params
from envs.schedules import Schedule, schedule_from_dict

__all__ = [
    "DEFAULT_BUILDING",
    "RHO_AIR",
    "Building",
    "Calibration",
    "Constructions",
    "FrozenMap",
    "Hvac",
    "Model",
    "Params",
    "Plenum",
    "Sizing",
    "Wall",
    "Window",
    "Zone",
    "load_building",
    "params_from",
    "replace_params",
]

DEFAULT_BUILDING = Path(__file__).parent / "buildings" / "five_zone.toml"
RHO_AIR = 1.204  # kg/m³: the model's flows are volumes of air at this density (20 °C)


# -- sections --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Constructions(Params):
    """``[constructions]``: layer resistances R (m²K/W) and capacities C (J/(m²K)), films,
    outside convection ``h = D + E V + F V²`` and solar absorptances."""

    wall_1_layers: tuple[str, ...]
    wall_1_r: tuple[float, ...]
    wall_1_c: tuple[float, ...]
    roof_1_layers: tuple[str, ...]
    roof_1_r: tuple[float, ...]
    roof_1_c: tuple[float, ...]
    floor_slab_1_layers: tuple[str, ...]
    floor_slab_1_r: tuple[float, ...]
    floor_slab_1_c: tuple[float, ...]
    int_wall_1_layers: tuple[str, ...]
    int_wall_1_r: tuple[float, ...]
    int_wall_1_c: tuple[float, ...]
    clng_1_layers: tuple[str, ...]
    clng_1_r: tuple[float, ...]
    clng_1_c: tuple[float, ...]
    r_si_wall: float
    r_si_up: float
    r_si_down: float
    r_se: float
    wall_outside_h: tuple[float, ...]
    roof_outside_h: tuple[float, ...]
    roof_wind_factor: float
    plenum_wall_wind_factor: float
    wall_solar_absorptance: float
    roof_solar_absorptance: float


@dataclass(frozen=True)
class Plenum(Params):
    """``[plenum]``: the return plenum's volume (m³), roof and wall areas (m²) and its air's
    convective link to its surfaces (W/K)."""

    volume: float
    roof_area: float
    wall_area: float
    air_convection_w_per_k: float


@dataclass(frozen=True)
class Hvac(Params):
    """``[hvac]``: the plant's rated performance and curves (see the data file for sources)."""

    cooling_cop: float
    cooling_eir_ft: tuple[float, ...]
    cooling_eir_ft_y_range: tuple[float, ...]
    entering_wet_bulb: float
    cooling_cop_low_speed: float
    cooling_eir_ft_low_speed: tuple[float, ...]
    cooling_cap_ft: tuple[float, ...]
    cooling_cap_ft_low_speed: tuple[float, ...]
    cooling_ft_x_range: tuple[float, ...]
    cooling_cap_fflow: tuple[float, ...]
    cooling_eir_fflow: tuple[float, ...]
    cooling_fflow_range: tuple[float, ...]
    cooling_plf: tuple[float, ...]
    evaporative_condenser_effectiveness: float
    heating_efficiency: float
    fan_pressure_rise: float
    fan_total_efficiency: float
    fan_power_coefficients: tuple[float, ...]
    fan_minimum_flow_fraction: float
    fan_motor_in_airstream_fraction: float
    supply_air_delta_t: float
    sizing_factor_heating: float
    sizing_factor_cooling: float
    heating_design_dry_bulb: float
    cooling_design_dry_bulb: float
    heating_design_wind: float
    outdoor_air_m3s: float
    economizer_min_dry_bulb: float
    economizer_max_dry_bulb: float
    design_peak_irradiance: float
    condenser_type: str = "AirCooled"
    """EnergyPlus's default; ``"EvaporativelyCooled"`` evaluates the curves at the condenser
    inlet (outdoor wet bulb plus ``1 − effectiveness`` of the depression)."""
    terminal_oa_per_person: float = 0.0
    """m³/s per person the VAV terminals keep as outdoor air (none by default)."""
    terminal_oa_per_area: float = 0.0
    """m³/(s m²) floor, likewise."""
    terminal_oa_schedule: float = 0.0
    """The terminals' outdoor-air schedule value (constant)."""


@dataclass(frozen=True)
class Model(Params):
    """``[model]``: RC structure choices that are not in the epJSON."""

    air_capacity_multiplier: float
    sky_temperature_correction: float
    fan_always_on: bool


@dataclass(frozen=True)
class Sizing(Params):
    """``[sizing]``: EnergyPlus's autosized flows (m³/s) and capacities (W)."""

    zone_max_flow_m3s: tuple[float, ...]
    zone_min_flow_fraction: float
    reheat_capacity_w: tuple[float, ...]
    design_flow_m3s: float
    fan_design_w: float
    main_heating_capacity_w: float
    main_heating_efficiency: float
    supply_air_temperature: float
    supply_air_temperature_min: float
    dx_capacity_w: float
    dx_rated_flow_m3s: float
    dx_rated_shr: float
    dx_capacity_low_speed_w: float
    dx_rated_flow_low_speed_m3s: float
    dx_rated_shr_low_speed: float
    basin_heater_w: float
    basin_heater_setpoint: float
    site: str = ""
    """The weather city the sizing is for (``envs.sizing.sized_for_site``); "" until sized."""
    air_density: float = RHO_AIR
    """kg/m³ at which EnergyPlus's volumes are meant: the site's standard density once sized,
    the model's own (site flow factor 1) before."""


@dataclass(frozen=True)
class Calibration(Params):
    """``[calibration]``: the fitted corrections (``envs.calibrate``); 1 (scales) and 0 K
    (offsets) leave the epJSON-derived value as it is."""

    air_capacity_scale: float = 1.0
    mass_capacity_scale: float = 1.0
    mass_coupling_scale: float = 1.0
    ground_scale: float = 1.0
    window_ua_scale: float = 1.0
    wall_ua_scale: float = 1.0
    interior_scale: float = 1.0
    ceiling_scale: float = 1.0
    roof_scale: float = 1.0
    infiltration_scale: float = 1.0
    solar_scale: float = 1.0
    radiant_mass_scale: float = 1.0
    dx_high_speed_eir_scale: float = 1.0
    heating_capacity_scale: float = 1.0
    cooling_capacity_scale: float = 1.0
    cooling_load_scale: float = 1.0
    fan_scale: float = 1.0
    supply_air_offset: float = 0.0
    """K added to the supply-air temperature."""

    def changed(self) -> dict[str, float]:
        """The values that differ from their default (what a calibration actually corrects)."""
        default = Calibration()
        return {k: v for k, v in self.items() if v != default[k]}


@dataclass(frozen=True)
class Window(Params):
    """One window or glass door (``FenestrationSurface:Detailed``)."""

    area: float
    u: float
    shgc: float
    n_panes: int
    height: float
    overhang_depth: float
    overhang_gap: float


@dataclass(frozen=True)
class Wall:
    """One exterior wall: outward compass azimuth (°), opaque area (m²) and its windows."""

    azimuth: float
    opaque_area: float
    windows: tuple[Window, ...]


@dataclass(frozen=True)
class Zone:
    """One conditioned zone with its gains, infiltration and envelope."""

    name: str
    floor_area: float
    volume: float
    ceiling_height: float
    people: float
    people_radiant_fraction: float
    lights_w: float
    lights_return_air_fraction: float
    lights_radiant_fraction: float
    lights_visible_fraction: float
    equipment_w: float
    equipment_radiant_fraction: float
    infiltration_m3s: float
    infiltration_wind_coefficient: float
    infiltration_wind_factor: float
    interior_walls: FrozenMap[int, float]
    """Interior-wall area (m²) to each other zone, by zone number (1-based)."""
    ceiling_area: float
    walls: tuple[Wall, ...]


@dataclass(frozen=True)
class Building:
    """All parameters of the RC building (see the data file for each number's source)."""

    source: str
    north_axis_deg: float
    year: int
    holidays: tuple[str, ...]
    zones: tuple[Zone, ...]
    constructions: Constructions
    plenum: Plenum
    schedules: FrozenMap[str, Schedule]
    activity_w_per_person: float
    ground_monthly: tuple[float, ...]
    hvac: Hvac
    model: Model
    sizing: Sizing
    calibration: Calibration
    source_sha256: str = ""  # of the epJSON it was derived from (envs.sizing matches on it)

    @property
    def floor_area(self) -> float:
        """Conditioned floor area, m² (463.6 for the five-zone building)."""
        return sum(z.floor_area for z in self.zones)

    @property
    def zone_names(self) -> tuple[str, ...]:
        return tuple(z.name for z in self.zones)


# -- loading ---------------------------------------------------------------------------------
_SECTIONS = (
    "meta",
    "zones",
    "constructions",
    "plenum",
    "schedules",
    "ground",
    "hvac",
    "model",
    "sizing",
)
_OPTIONAL_SECTIONS = ("calibration",)
_META_KEYS = {"source": str, "source_sha256": str, "north_axis_deg": float, "year": int}
_ZONE_SCALARS = {f.name for f in dataclasses.fields(Zone)} - {"interior_walls", "walls"}


def _refuse_unknown(
    raw: Mapping[str, Any], known: typing.Iterable[str], section: str, p: Path
) -> None:
    known = set(known)
    for key in raw:
        if key not in known:
            raise ValueError(
                f"unknown key {key!r} in [{section}] of {p}; known keys: {', '.join(sorted(known))}"
            )


def _scalar(raw: Mapping[str, Any], key: str, kind: type, section: str, p: Path) -> Any:
    if key not in raw:
        raise ValueError(
            f"[{section}] of {p} lacks {key}; regenerate the file with "
            "`python -m envs.derive.derive_building`"
        )
    return coerce_value(raw[key], kind, f"{key} in [{section}] of {p}")


def _zone(d: Mapping[str, Any], i: int, p: Path) -> Zone:
    section = f"zones[{i}]"
    _refuse_unknown(d, _ZONE_SCALARS | {"interior_walls", "walls"}, section, p)
    hints = field_types(Zone)
    scalars = {k: _scalar(d, k, hints[k], section, p) for k in sorted(_ZONE_SCALARS)}
    walls = []
    for j, w in enumerate(d.get("walls", [])):
        where = f"{section}.walls[{j}]"
        _refuse_unknown(w, ("azimuth", "opaque_area", "windows"), where, p)
        windows = tuple(
            params_from(Window, win, f"{where}.windows[{k}]", p)
            for k, win in enumerate(w.get("windows", []))
        )
        walls.append(
            Wall(
                azimuth=_scalar(w, "azimuth", float, where, p),
                opaque_area=_scalar(w, "opaque_area", float, where, p),
                windows=windows,
            )
        )
    if not isinstance(d.get("interior_walls"), dict):
        raise ValueError(
            f"[{section}] of {p} lacks the interior_walls table (zone number = area, m²); "
            "regenerate the file with `python -m envs.derive.derive_building`"
        )
    interior = {
        int(k): coerce_value(v, float, f"interior_walls.{k} in [{section}] of {p}")
        for k, v in d["interior_walls"].items()
    }
    return Zone(
        **scalars,
        interior_walls=FrozenMap(interior),
        walls=tuple(walls),
    )


def load_building(path: str | Path | None = None) -> Building:
    """Load a building data file (default: the shipped five-zone building).

    Every optional key gets its default (declared once, in the section dataclasses), so
    ``building.calibration["solar_scale"]`` always exists. The building is cached and shared:
    its sections are read-only, so no caller can change it for the others.

    Args:
        path: a TOML file written by ``envs.derive.derive_building``.

    Raises:
        FileNotFoundError: the file does not exist (the message names the default).
        ValueError: a required section or key is missing, or a section or key is unknown
            (the message names the key, the section and the file).
        TypeError: a value of the wrong type (named likewise).
    """
    p = Path(path) if path is not None else DEFAULT_BUILDING
    if not p.is_file():
        raise FileNotFoundError(
            f"building file {p} not found; omit the path for the shipped five-zone building "
            f"({DEFAULT_BUILDING}) or derive one with `python -m envs.derive.derive_building`"
        )
    return _load(p.resolve())  # one cache entry per file, however its path is written


@lru_cache(maxsize=8)
def _load(p: Path) -> Building:
    raw = tomllib.loads(p.read_text())
    for section in _SECTIONS:
        if section not in raw:
            raise ValueError(
                f"building file {p} lacks the [{section}] section; regenerate it "
                "with `python -m envs.derive.derive_building`"
            )
    for section in raw:
        if section not in _SECTIONS + _OPTIONAL_SECTIONS:
            raise ValueError(
                f"unknown section [{section}] in {p}; known sections: "
                f"{', '.join(_SECTIONS + _OPTIONAL_SECTIONS)}"
            )
    meta = raw["meta"]
    _refuse_unknown(meta, (*_META_KEYS, "holidays"), "meta", p)
    sch = raw["schedules"]
    schedules = {k: schedule_from_dict(k, v) for k, v in sch.items() if isinstance(v, dict)}
    _refuse_unknown(sch, (*schedules, "activity_w_per_person"), "schedules", p)
    _refuse_unknown(raw["ground"], ("monthly_temperature",), "ground", p)
    ground = _scalar(raw["ground"], "monthly_temperature", tuple[float, ...], "ground", p)
    holidays = coerce_value(meta.get("holidays", []), tuple[str, ...], f"holidays in [meta] of {p}")
    return Building(
        source=_scalar(meta, "source", str, "meta", p),
        north_axis_deg=_scalar(meta, "north_axis_deg", float, "meta", p),
        year=_scalar(meta, "year", int, "meta", p),
        holidays=holidays,
        zones=tuple(_zone(z, i, p) for i, z in enumerate(raw["zones"])),
        constructions=params_from(Constructions, raw["constructions"], "constructions", p),
        plenum=params_from(Plenum, raw["plenum"], "plenum", p),
        schedules=FrozenMap(schedules),
        activity_w_per_person=_scalar(sch, "activity_w_per_person", float, "schedules", p),
        ground_monthly=ground,
        hvac=params_from(Hvac, raw["hvac"], "hvac", p),
        model=params_from(Model, raw["model"], "model", p),
        sizing=params_from(Sizing, raw["sizing"], "sizing", p),
        calibration=params_from(Calibration, raw.get("calibration", {}), "calibration", p),
        source_sha256=str(meta.get("source_sha256", "")),
    )
