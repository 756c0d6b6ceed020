"""Building parameters: the data file ``envs/buildings/five_zone.toml`` loaded and validated.

The file is written by ``python -m envs.derive.derive_building <epJSON>`` and records each
number's source. This module is the building's public metadata (floor areas, zone names,
schedules); the RC network itself is assembled in :mod:`envs.thermal`.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from envs.schedules import Schedule, schedule_from_dict

DEFAULT_BUILDING = Path(__file__).parent / "buildings" / "five_zone.toml"


@dataclass(frozen=True)
class Window:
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
    interior_walls: dict[int, float]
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
    constructions: dict
    plenum: dict
    schedules: dict[str, Schedule]
    activity_w_per_person: float
    ground_monthly: tuple[float, ...]
    hvac: dict
    model: dict
    sizing: dict
    calibration: dict
    source_sha256: str = ""  # of the epJSON it was derived from (envs.sizing matches on it)

    @property
    def floor_area(self) -> float:
        """Conditioned floor area, m² (463.6 for the five-zone building)."""
        return sum(z.floor_area for z in self.zones)

    @property
    def zone_names(self) -> tuple[str, ...]:
        return tuple(z.name for z in self.zones)


def _zone(d: dict) -> Zone:
    walls = tuple(
        Wall(
            azimuth=float(w["azimuth"]),
            opaque_area=float(w["opaque_area"]),
            windows=tuple(Window(**win) for win in w.get("windows", [])),
        )
        for w in d.get("walls", [])
    )
    fields = {k: v for k, v in d.items() if k not in ("walls", "interior_walls")}
    return Zone(
        **fields,
        interior_walls={int(k): float(v) for k, v in d["interior_walls"].items()},
        walls=walls,
    )


@lru_cache(maxsize=8)
def load_building(path: str | Path | None = None) -> Building:
    """Load a building data file (default: the shipped five-zone building).

    Args:
        path: a TOML file written by ``envs.derive.derive_building``.

    Raises:
        FileNotFoundError: the file does not exist (the message names the default).
        ValueError: a required section is missing.
    """
    p = Path(path) if path is not None else DEFAULT_BUILDING
    if not p.is_file():
        raise FileNotFoundError(
            f"building file {p} not found; omit the path for the shipped five-zone building "
            f"({DEFAULT_BUILDING}) or derive one with `python -m envs.derive.derive_building`"
        )
    raw = tomllib.loads(p.read_text())
    for section in (
        "meta",
        "zones",
        "constructions",
        "plenum",
        "schedules",
        "ground",
        "hvac",
        "model",
        "sizing",
    ):
        if section not in raw:
            raise ValueError(
                f"building file {p} lacks the [{section}] section; regenerate it "
                "with `python -m envs.derive.derive_building`"
            )
    sch = raw["schedules"]
    schedules = {k: schedule_from_dict(k, v) for k, v in sch.items() if isinstance(v, dict)}
    return Building(
        source=raw["meta"]["source"],
        north_axis_deg=float(raw["meta"]["north_axis_deg"]),
        year=int(raw["meta"]["year"]),
        holidays=tuple(raw["meta"].get("holidays", [])),
        zones=tuple(_zone(z) for z in raw["zones"]),
        constructions=raw["constructions"],
        plenum=raw["plenum"],
        schedules=schedules,
        activity_w_per_person=float(sch["activity_w_per_person"]),
        ground_monthly=tuple(float(x) for x in raw["ground"]["monthly_temperature"]),
        hvac=raw["hvac"],
        model=raw["model"],
        sizing=raw["sizing"],
        calibration=raw.get("calibration", {}),
        source_sha256=str(raw["meta"].get("source_sha256", "")),
    )
