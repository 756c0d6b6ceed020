"""The building's HVAC as EnergyPlus sizes it at each weather site.

EnergyPlus autosizes the five-zone building's terminals, coils and fan on the epJSON's two
Chicago design days, but at the *weather file's* site: its latitude sets the design days'
sun and its elevation the standard air density by which design mass flows become volumes. So
the autosized flows and capacities differ from city to city (terminal flows from 0.591 m³/s in
New York to 0.635 m³/s in Tucson for zone 1, the DX coil's capacity with them), and a model
sized once, for Pittsburgh, under- or over-supplies the other cities (Chicago under
Sinergym's summer band ran 5.2 % above EnergyPlus's monthly electricity before this table).

``envs/buildings/site_sizing.toml`` holds EnergyPlus 25.2's autosized values for every shipped
weather city (``python -m envs.derive.derive_sizing`` regenerates it from EnergyPlus runs).
:func:`sized_for_site` gives the building with its ``[sizing]`` replaced by the site's row and
``air_density`` set to the site's standard density: the model converts EnergyPlus's volumes to
its own volumes at 1.204 kg/m³ with it (:func:`envs.thermal.site_flow_factor`), so that the
terminals' and the outdoor air's mass flows are EnergyPlus's.

Choices: the table applies only to a building derived from the same epJSON (``source_sha256``).
A weather file of a site outside the table (an EPW path of another station) takes the row of
the shipped site nearest in latitude (the design days are the epJSON's, so the site enters
EnergyPlus's sizing through its sun, i.e. its latitude, and its density, which is the file's
own here), with a warning naming that site; without a latitude it keeps the building file's
own ``[sizing]`` (EnergyPlus's Pittsburgh sizing for the shipped building), with a warning too.
The DX coil's rated flows stay EnergyPlus volumes (its curves and bypass factor were
calibrated that way).
"""

from __future__ import annotations

import dataclasses
import tomllib
import warnings
from functools import lru_cache
from pathlib import Path

from envs.building import DEFAULT_BUILDING, Building, replace_params

__all__ = ["SITE_SIZING", "site_sizing_table", "sized_for_site", "standard_air_density"]

#: EnergyPlus's autosized values of the shipped building per weather city.
SITE_SIZING = DEFAULT_BUILDING.parent / "site_sizing.toml"


def standard_air_density(elevation: float) -> float:
    """EnergyPlus's standard air density (kg/m³) at a site: dry air at 20 °C and the standard
    barometric pressure of the elevation (m), ``101325 (1 − 2.25577e-5 z)^5.2559`` Pa."""
    p = 101325.0 * (1.0 - 2.25577e-5 * float(elevation)) ** 5.2559
    return p / (287.05 * 293.15)


@lru_cache(maxsize=4)
def site_sizing_table(path: str | Path = SITE_SIZING) -> tuple[str, dict[str, dict]]:
    """``(source_sha256, {city: sizing values})`` of a site sizing file."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(
            f"site sizing file {p} not found; regenerate it with "
            "`python -m envs.derive.derive_sizing` (needs the energyplus "
            "extra)"
        )
    raw = tomllib.loads(p.read_text())
    sha = raw.get("meta", {}).get("source_sha256", "")
    return sha, {k: v for k, v in raw.items() if k != "meta"}


def sized_for_site(
    building: Building, site: str, elevation: float, latitude: float | None = None
) -> Building:
    """The building with its HVAC sized as EnergyPlus sizes it at ``site``.

    Args:
        building: a building not yet sized for a site (``sizing["site"]`` is ``""``).
        site: the weather's city key (``envs.weather.Location.key``).
        elevation: the site's elevation, m (sets ``sizing["air_density"]``).
        latitude: the site's latitude, °; picks the nearest shipped site's row when ``site``
            has none (the module docstring).

    Raises:
        ValueError: the building is already sized for another site, or the site's row of
            :data:`SITE_SIZING` has a key the building's ``[sizing]`` does not know.
    """
    current = building.sizing["site"]
    if current:
        if current == site:
            return building
        raise ValueError(
            f"building is already sized for {current!r}, not {site!r}; pass the "
            "building as loaded (envs.building.load_building)"
        )
    sha, table = site_sizing_table()
    table = table if sha and sha == building.source_sha256 else {}
    source = site
    if table and site not in table:
        nearest = _nearest_site(tuple(table), latitude)
        if nearest is None:
            warnings.warn(
                f"no EnergyPlus sizing for weather site {site!r} and no latitude to pick a "
                f"shipped one by: it keeps the building file's own sizing",
                stacklevel=3,
            )
        else:
            source = nearest
            warnings.warn(
                f"no EnergyPlus sizing for weather site {site!r}: its HVAC is sized as at "
                f"{source!r}, the shipped site nearest in latitude (envs.sizing)",
                stacklevel=3,
            )
    row = table.get(source, {})
    sizing = replace_params(
        building.sizing,
        {**row, "site": site, "air_density": standard_air_density(elevation)},
        source=f"{SITE_SIZING} [{source}]",
    )
    return dataclasses.replace(building, sizing=sizing)


def _nearest_site(sites: tuple[str, ...], latitude: float | None) -> str | None:
    """The shipped weather site of ``sites`` nearest to ``latitude`` (None without one)."""
    if latitude is None:
        return None
    from envs.weather import CITIES, load_city

    shipped = [k for k in sites if k in CITIES]
    return min(shipped, key=lambda k: abs(load_city(k).location.latitude - latitude), default=None)
