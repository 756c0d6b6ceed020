"""Solar gains through each facade's windows, and facade irradiance for sol-air temperatures.

pvlib does the geometry: solar position (``pvlib.solarposition.get_solarposition``, NREL SPA),
plane-of-array irradiance with the Perez sky model (``pvlib.irradiance.get_total_irradiance``)
from the EPW's direct-normal and diffuse-horizontal radiation, angle of incidence
(``pvlib.irradiance.aoi``) and glazing incidence-angle modifiers (``pvlib.iam.physical``, one
factor per pane; ``pvlib.iam.marion_diffuse`` for sky and ground diffuse).

Window gain (W) = SHGC × area × (beam × IAM_beam × sunlit fraction + diffuse × IAM_diffuse).
The sunlit fraction accounts for an overhang above the window (``Shading:Zone:Detailed``): the
shadow's depth below the overhang is ``depth × tan(profile angle)``; overhangs are treated as
infinitely wide (they extend ≥ 3 m past each side of the south windows).
Evaluated at each step's midpoint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from envs.building import Building, Window


@dataclass(frozen=True)
class SolarGains:
    """Per-step solar quantities, each ``(n_steps, ...)``.

    Attributes:
        window_gain: ``(n_steps, 5)`` transmitted + inward-absorbed solar per zone, W.
        wall_irradiance: ``(n_steps, 5)`` mean total irradiance on each zone's exterior walls
            (0 for the core zone), W/m².
        plenum_wall_irradiance: ``(n_steps,)`` area-weighted over the four facades, W/m².
        roof_irradiance: ``(n_steps,)`` on the (horizontal) roof, W/m².
    """

    window_gain: np.ndarray
    wall_irradiance: np.ndarray
    plenum_wall_irradiance: np.ndarray
    roof_irradiance: np.ndarray


def _sunlit_fraction(win: Window, elevation: np.ndarray, rel_azimuth: np.ndarray) -> np.ndarray:
    if win.overhang_depth <= 0.0:
        return np.ones_like(elevation)
    cos_rel = np.cos(np.radians(rel_azimuth))
    with np.errstate(divide="ignore", invalid="ignore"):
        tan_profile = np.tan(np.radians(np.clip(elevation, 0.0, 90.0))) / cos_rel
    shadow = win.overhang_depth * np.where(cos_rel > 1e-6, tan_profile, 0.0) - win.overhang_gap
    return 1.0 - np.clip(shadow / win.height, 0.0, 1.0)


def solar_gains(
    building: Building,
    midpoints: pd.DatetimeIndex,
    latitude: float,
    longitude: float,
    tz_hours: float,
    elevation: float,
    dni: np.ndarray,
    dhi: np.ndarray,
    ghi: np.ndarray,
    albedo: float = 0.2,
) -> SolarGains:
    """Compute solar gains for every step.

    Args:
        building: the building (windows, walls, azimuths).
        midpoints: ``(n_steps,)`` naive local-standard-time step midpoints.
        latitude, longitude, tz_hours, elevation: the weather station.
        dni, dhi, ghi: ``(n_steps,)`` W/m² at the step midpoints.
        albedo: ground reflectance for the ground-reflected diffuse.
    """
    import datetime as _dt

    import pvlib  # lazy: pvlib takes ~0.6 s to import, and `import envs` needs none of it

    tz = _dt.timezone(_dt.timedelta(hours=tz_hours))
    times = midpoints.tz_localize(tz)
    pos = pvlib.solarposition.get_solarposition(times, latitude, longitude, altitude=elevation)
    zenith = pos["apparent_zenith"].to_numpy()
    sun_az = pos["azimuth"].to_numpy()
    elev = pos["apparent_elevation"].to_numpy()
    dni_extra = pvlib.irradiance.get_extra_radiation(times).to_numpy()
    airmass = pvlib.atmosphere.get_relative_airmass(zenith)
    sky_iam, ground_iam = (pvlib.iam.marion_diffuse("physical", 90.0)[k] for k in ("sky", "ground"))
    cache: dict[float, dict] = {}

    def plane(azimuth: float) -> dict:
        if azimuth not in cache:
            poa = pvlib.irradiance.get_total_irradiance(
                90.0,
                azimuth,
                zenith,
                sun_az,
                dni,
                ghi,
                dhi,
                dni_extra=dni_extra,
                airmass=airmass,
                albedo=albedo,
                model="perez",
            )
            cache[azimuth] = {k: np.nan_to_num(np.asarray(v, dtype=float)) for k, v in poa.items()}
            cache[azimuth]["aoi"] = pvlib.irradiance.aoi(90.0, azimuth, zenith, sun_az)
        return cache[azimuth]

    n = len(midpoints)
    window_gain = np.zeros((n, len(building.zones)))
    wall_irr = np.zeros((n, len(building.zones)))
    plenum_weighted, plenum_area = np.zeros(n), 0.0
    for z, zone in enumerate(building.zones):
        opaque = 0.0
        for wall in zone.walls:
            p = plane(wall.azimuth)
            aoi = np.asarray(p["aoi"], dtype=float)
            rel = sun_az - wall.azimuth
            wall_irr[:, z] += p["poa_global"] * wall.opaque_area
            opaque += wall.opaque_area
            # Plenum walls sit above the zone walls on the same facade (0.6 m of 3.0 m height).
            plenum_weighted += p["poa_global"] * wall.opaque_area
            plenum_area += wall.opaque_area
            for win in wall.windows:
                beam_iam = np.nan_to_num(pvlib.iam.physical(aoi)) ** win.n_panes
                beam = p["poa_direct"] * beam_iam * _sunlit_fraction(win, elev, rel)
                diffuse = (
                    p["poa_sky_diffuse"] * sky_iam**win.n_panes
                    + p["poa_ground_diffuse"] * ground_iam**win.n_panes
                )
                window_gain[:, z] += win.shgc * win.area * (beam + diffuse)
        if opaque > 0:
            wall_irr[:, z] /= opaque
    return SolarGains(
        window_gain=np.clip(window_gain, 0.0, None),
        wall_irradiance=np.clip(wall_irr, 0.0, None),
        plenum_wall_irradiance=np.clip(plenum_weighted / max(plenum_area, 1e-9), 0.0, None),
        roof_irradiance=np.clip(np.asarray(ghi, dtype=float), 0.0, None),
    )
