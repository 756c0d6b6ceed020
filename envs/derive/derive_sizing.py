"""Derive ``envs/buildings/site_sizing.toml``: EnergyPlus's autosizing at every weather city.

Usage (needs the ``energyplus`` extra and the source EPW files, see ``envs.energyplus``)::

    python -m envs.derive.derive_sizing --out envs/buildings/site_sizing.toml

Runs the shipped epJSON in EnergyPlus on each city of :data:`envs.weather.CITIES` and keeps
the ``Component Sizing Information`` of its ``eplusout.eio`` (the same values as the building
file's ``[sizing]``, see :func:`envs.derive.derive_building.read_eio_sizing`), with the site's
elevation and standard air density as EnergyPlus reports them. How the model uses the table:
:mod:`envs.sizing`.
"""

from __future__ import annotations

import argparse
import hashlib
import tempfile
from pathlib import Path

from tqdm.auto import tqdm

from envs.derive.derive_building import read_eio_sizing
from envs.energyplus.runner import BUILDING_EPJSON, energyplus_version, find_epw, run_energyplus
from envs.sizing import SITE_SIZING
from envs.weather import CITIES


def eio_site(eio: str) -> tuple[float, float]:
    """``(elevation m, standard air density kg/m³)`` from the eio's ``Site:Location`` line."""
    for line in eio.splitlines():
        if line.startswith("Site:Location,"):
            parts = [x.strip() for x in line.split(",")]
            return float(parts[5]), float(parts[7])
    raise ValueError("eplusout.eio has no Site:Location line; pass the .eio of a full run")


def city_sizing(
    city: str, search: tuple[Path, ...] | None = None
) -> tuple[dict, str, float, float]:
    """``(sizing values, EPW name, elevation, standard density)`` of one city's EnergyPlus run."""
    epw = find_epw(city) if search is None else find_epw(city, search)
    with tempfile.TemporaryDirectory(prefix="clue_gym_sizing_") as tmp:
        run_energyplus(epw, workdir=Path(tmp))
        eio = (Path(tmp) / "out" / "eplusout.eio").read_text()
    return (read_eio_sizing(eio), epw.name, *eio_site(eio))


def sizing_table(rows: dict[str, tuple[dict, str, float, float]], sha: str, version: str) -> str:
    """The TOML text: a ``[meta]`` table, then one table per city."""
    r = lambda v: [round(x, 5) for x in v] if isinstance(v, list) else round(v, 5)  # noqa: E731
    lines = [
        "# EnergyPlus's autosized HVAC of the five-zone building at each weather city, written",
        "# by `python -m envs.derive.derive_sizing` (Component Sizing Information of each city's",
        "# eplusout.eio; keys as in the building file's [sizing]; used by envs.sizing).",
        "",
        "[meta]",
        f'source = "{BUILDING_EPJSON.name}"',
        f'source_sha256 = "{sha}"',
        f'energyplus = "{version}"',
    ]
    for city, (values, epw, elevation, density) in rows.items():
        lines += [
            "",
            f"[{city}]  # {epw}: elevation {elevation:g} m, standard air density "
            f"{density:.4f} kg/m³ (EnergyPlus)",
        ]
        lines += [f"{k} = {r(v)}" for k, v in values.items()]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=SITE_SIZING)
    p.add_argument(
        "--epw-dir",
        type=Path,
        action="append",
        help="folder holding the source EPW files (default: the copies the package ships)",
    )
    args = p.parse_args(argv)
    search = tuple(args.epw_dir) if args.epw_dir else None
    rows = {city: city_sizing(city, search) for city in tqdm(CITIES, desc="EnergyPlus sizing")}
    sha = hashlib.sha256(BUILDING_EPJSON.read_bytes()).hexdigest()
    args.out.write_text(sizing_table(rows, sha, energyplus_version()))
    print(f"wrote {args.out} ({len(rows)} cities)")


if __name__ == "__main__":
    main()
