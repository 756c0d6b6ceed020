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
A weather file of a site outside the table (an EPW path of another station) is sized by
EnergyPlus itself when the ``energyplus`` extra is installed (:func:`autosized_site`: a
one-day run whose sizing equals the year's; cached per EPW and epJSON in
``$XDG_CACHE_HOME/clue-gym/sizing``, else ``~/.cache``). Without EnergyPlus (and no cached
sizing) it takes the row of the shipped site nearest in latitude (the design days are the
epJSON's, so the site enters EnergyPlus's sizing through its sun, i.e. its latitude, and its
density, which is the file's own here), with a warning naming that site; without a latitude it
keeps the building file's own ``[sizing]`` (EnergyPlus's Pittsburgh sizing for the shipped
building), with a warning too. The world fingerprint hashes the sizing actually used
(:func:`sizing_file`), so the two ways of sizing one EPW are two worlds.
The DX coil's rated flows stay EnergyPlus volumes (its curves and bypass factor were
calibrated that way).
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
import warnings
from functools import lru_cache
from pathlib import Path

from envs.building import DEFAULT_BUILDING, Building, replace_params

__all__ = [
    "SITE_SIZING",
    "autosized_site",
    "site_sizing_table",
    "sized_for_site",
    "sizing_file",
    "standard_air_density",
]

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


def _cache_dir() -> Path:
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return root / "clue-gym" / "sizing"


def autosized_site(weather: str | Path) -> Path | None:
    """The file of EnergyPlus's autosizing of the shipped building at an EPW's site.

    Made on first use (a one-day EnergyPlus run, :func:`envs.energyplus.runner.autosize_eio`)
    and cached under a name of the EPW's and the epJSON's sha256, so one EPW is sized once and
    the same everywhere; None when it is not cached and EnergyPlus is not installed.

    Raises:
        envs.energyplus.runner.EnergyPlusError: EnergyPlus failed on this weather file.
    """
    from envs.energyplus.runner import BUILDING_EPJSON, energyplus_available

    epw = Path(weather)
    from envs.fingerprint import file_sha256  # cached per file: the fingerprint hashes it too

    digest = file_sha256(epw, "weather")[:16]
    source = file_sha256(BUILDING_EPJSON, "building")
    cached = _cache_dir() / f"{epw.stem}-{digest}-{source[:12]}.toml"
    if cached.is_file():
        return cached
    if not energyplus_available():
        return None
    from envs.derive.derive_building import read_eio_sizing
    from envs.derive.derive_sizing import eio_site, sizing_table
    from envs.energyplus.runner import autosize_eio, energyplus_version

    eio = autosize_eio(epw)
    values, (elevation, density) = read_eio_sizing(eio), eio_site(eio)
    text = sizing_table(
        {"site": (values, epw.name, elevation, density)}, source, energyplus_version()
    )
    cached.parent.mkdir(parents=True, exist_ok=True)
    tmp = cached.with_suffix(f".tmp-{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, cached)  # atomic: parallel workers sizing one EPW write the same bytes
    return cached


def _autosized(weather: str | Path | None) -> tuple[Path | None, str | None]:
    """``(autosized file or None, why not)`` for an EPW path (None: no EPW, no EnergyPlus)."""
    if weather is None or not str(weather).lower().endswith(".epw"):
        return None, None
    from envs.energyplus.runner import EnergyPlusError

    try:
        return autosized_site(weather), None
    except (EnergyPlusError, OSError) as error:
        return None, str(error)


def sizing_file(site: str, weather: str | Path | None = None) -> Path:
    """The file whose values size the building at ``site``: the shipped table for a site it
    holds (or when nothing else can size it), else the EPW's EnergyPlus autosizing
    (:func:`autosized_site`). The world fingerprint hashes it."""
    _, table = site_sizing_table()
    if site in table:
        return SITE_SIZING
    return _autosized(weather)[0] or SITE_SIZING


def sized_for_site(
    building: Building,
    site: str,
    elevation: float,
    latitude: float | None = None,
    weather: str | Path | None = None,
) -> Building:
    """The building with its HVAC sized as EnergyPlus sizes it at ``site``.

    Args:
        building: a building not yet sized for a site (``sizing["site"]`` is ``""``).
        site: the weather's city key (``envs.weather.Location.key``).
        elevation: the site's elevation, m (sets ``sizing["air_density"]``).
        latitude: the site's latitude, °; picks the nearest shipped site's row when ``site``
            has none and EnergyPlus cannot size it (the module docstring).
        weather: the EPW file of an unshipped site, for EnergyPlus to size it at.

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
        autosized, failure = _autosized(weather)
        if autosized is not None:
            _, rows = site_sizing_table(autosized)
            sizing = replace_params(
                building.sizing,
                {**rows["site"], "site": site, "air_density": standard_air_density(elevation)},
                source=f"{autosized} (EnergyPlus autosizing at {site!r})",
            )
            return dataclasses.replace(building, sizing=sizing)
        nearest = _nearest_site(tuple(table), latitude)
        if nearest is None:
            warnings.warn(
                f"no EnergyPlus sizing for weather site {site!r} and no latitude to pick a "
                f"shipped one by: it keeps the building file's own sizing",
                stacklevel=3,
            )
        else:
            source = nearest
            why = (
                f"EnergyPlus could not size weather site {site!r} ({failure})"
                if failure is not None
                else f"no EnergyPlus sizing for weather site {site!r} (install the energyplus "
                f"extra to have EnergyPlus size it)"
            )
            warnings.warn(
                f"{why}: its HVAC is sized as at {source!r}, the shipped site nearest in "
                f"latitude (envs.sizing)",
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
