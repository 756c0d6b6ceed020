"""EPW files: their format, the physical range of every value clue-gym reads, and the checks.

:func:`parse_epw` reads one EPW file (EnergyPlus Auxiliary Programs, "EnergyPlus Weather File
(EPW) Data Dictionary") and refuses, with a ValueError naming the file, the line and the field,
a malformed LOCATION header or data row (too few fields, a non-number), rows that are not one
year of hours, a missing-value code, and any value outside the ranges below
(:data:`HOURLY_FIELDS`; both ends accepted). Temperatures, humidity, pressure and wind are the
EPW data dictionary's ranges; it bounds radiation only below, so the upper limits here are
physical ones (no hourly mean exceeds the extraterrestrial 1408 W/m²; a black sky at 70 °C
emits 785 W/m² of infrared):

==============  =====  ===================================  ========  ========  =======
field           EPW #  EPW name                             unit      low       high
==============  =====  ===================================  ========  ========  =======
dry_bulb        7      Dry Bulb Temperature                 °C        -70       70
dew_point       8      Dew Point Temperature                °C        -70       70
rel_humidity    9      Relative Humidity                    %         0         110
pressure        10     Atmospheric Station Pressure         Pa        31,000    120,000
horizontal_ir   13     Horizontal Infrared Radiation        W/m²      0         1000
ghi             14     Global Horizontal Radiation          W/m²      0         1500
dni             15     Direct Normal Radiation              W/m²      0         1500
dhi             16     Diffuse Horizontal Radiation         W/m²      0         1500
wind_direction  21     Wind Direction                       °         0         360
wind_speed      22     Wind Speed                           m/s       0         40
==============  =====  ===================================  ========  ========  =======

Two checks join fields, as the model needs them physical together: the air's dew point from
dry bulb and relative humidity is at most :data:`DEW_POINT_MAX` = 40 °C (the most humid air
measured had 35 °C; the cooling coil model fails near a 70 °C dew point), and the hour's
radiation is at most what the sun's height allows there (:func:`radiation_limits`, the BSRN
physically possible limits: no sunshine at night, which would mean a wrong time zone or
location). The LOCATION header's latitude (-90..90), longitude (-180..180), time zone
(-12..14 h) and elevation (-1000..9999.9 m) are checked too; month, day and hour must be
integers.
"""

from __future__ import annotations

import datetime as _dt
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

HOURS_PER_YEAR = 8760
#: The calendar year of every weather here: the building's RunPeriod year (non-leap, Jan 1
#: 1991 is a Tuesday).
YEAR = 1991

#: Fields of an EPW data row (EnergyPlus Auxiliary Programs, "EnergyPlus Weather File (EPW)
#: Data Dictionary"); a data row has 35 comma-separated fields.
EPW_N_FIELDS = 35
#: 0-based positions of the calendar fields of a data row.
EPW_MONTH, EPW_DAY, EPW_HOUR = 1, 2, 3
#: Lines before the first data row (LOCATION .. DATA PERIODS).
EPW_HEADER_LINES = 8


@dataclass(frozen=True)
class EpwField:
    """One EPW field that clue-gym reads, with the range of values it accepts.

    Attributes:
        column: 0-based position in the EPW data row.
        title: The field's name in the EPW data dictionary.
        unit: Unit of the values.
        low, high: Accepted range, inclusive; a value outside it is a ValueError.
        missing: EPW "missing" code: values >= it are missing (also a ValueError).
    """

    column: int
    title: str
    unit: str
    low: float
    high: float
    missing: float


#: Solar irradiance above which no hourly mean is physical, W/m²: the extraterrestrial
#: irradiance is at most 1361 W/m² x 1.034 (perihelion) = 1408 W/m² normal to the sun; the
#: margin leaves room for measurement error.
SOLAR_MAX = 1500.0

#: The highest dew point, °C, of the air that a file's dry bulb and relative humidity may give.
#: The most humid air measured on Earth had a dew point of 35 °C; the EPW dictionary's dew
#: point range (up to 70 °C) is a format limit, and the cooling coil model (:mod:`envs.dx_coil`)
#: loses its sensible capacity in air near a 70 °C dew point, dividing by zero mid-episode.
DEW_POINT_MAX = 40.0
#: The solar constant, W/m² (Kopp & Lean 2011).
SOLAR_CONSTANT = 1361.0
#: Samples per hour of the sun's position for :func:`radiation_limits` (every 10 minutes).
_SUN_SAMPLES = 6


#: HourlyWeather field -> its EPW field and accepted range (the module docstring's table).
#: Temperatures, humidity, pressure, wind: the EPW data dictionary's ranges (it has the
#: temperatures' and pressure's ends exclusive; here both ends are accepted). Radiation: the
#: dictionary's minimum 0 and :data:`SOLAR_MAX`; horizontal infrared: 0 to 1000 W/m² (a black
#: sky at 70 °C emits 785 W/m²).
HOURLY_FIELDS: dict[str, EpwField] = {
    "dry_bulb": EpwField(6, "Dry Bulb Temperature", "°C", -70.0, 70.0, 99.9),
    "dew_point": EpwField(7, "Dew Point Temperature", "°C", -70.0, 70.0, 99.9),
    "rel_humidity": EpwField(8, "Relative Humidity", "%", 0.0, 110.0, 999.0),
    "pressure": EpwField(9, "Atmospheric Station Pressure", "Pa", 31000.0, 120000.0, 999999.0),
    "wind_speed": EpwField(21, "Wind Speed", "m/s", 0.0, 40.0, 999.0),
    "wind_direction": EpwField(20, "Wind Direction", "°", 0.0, 360.0, 999.0),
    "ghi": EpwField(13, "Global Horizontal Radiation", "W/m²", 0.0, SOLAR_MAX, 9999.0),
    "dni": EpwField(14, "Direct Normal Radiation", "W/m²", 0.0, SOLAR_MAX, 9999.0),
    "dhi": EpwField(15, "Diffuse Horizontal Radiation", "W/m²", 0.0, SOLAR_MAX, 9999.0),
    "horizontal_ir": EpwField(
        12, "Horizontal Infrared Radiation Intensity", "W/m²", 0.0, 1000.0, 9999.0
    ),
}
#: A data row must hold at least the fields up to the last one read (older files may omit
#: trailing fields that clue-gym does not use).
EPW_MIN_FIELDS = max(f.column for f in HOURLY_FIELDS.values()) + 1


def _clean(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip()


#: LOCATION header field -> (0-based position, unit, low, high): the EPW data dictionary's.
LOCATION_FIELDS: dict[str, tuple[int, str, float, float]] = {
    "latitude": (6, "°", -90.0, 90.0),
    "longitude": (7, "°", -180.0, 180.0),
    "tz_hours": (8, "h", -12.0, 14.0),
    "elevation": (9, "m", -1000.0, 9999.9),
}


def _location(path: Path, line: str) -> dict[str, str | float]:
    """The LOCATION header (line 1) ``LOCATION,city,state,country,source,WMO,lat,lon,tz,elev``:
    ``latitude``, ``longitude``, ``tz_hours``, ``elevation`` (floats), ``wmo``, ``station``."""
    parts = line.rstrip("\r\n").split(",")
    if parts[0].strip().upper() != "LOCATION" or len(parts) < 10:
        raise ValueError(
            f"weather file {path}, line 1: expected the EPW LOCATION header "
            "'LOCATION,city,state,country,source,WMO,latitude,longitude,time zone,elevation', "
            f"got {line[:80]!r}"
        )
    values: dict[str, str | float] = {}
    for name, (col, unit, low, high) in LOCATION_FIELDS.items():
        try:
            value = float(parts[col])
        except ValueError:
            raise ValueError(
                f"weather file {path}, line 1, field {name}: {parts[col]!r} is not a number"
            ) from None
        if not low <= value <= high:
            raise ValueError(
                f"weather file {path}, line 1, field {name}: {value:g} {unit} is outside "
                f"[{low:g}, {high:g}]"
            )
        values[name] = value
    values["wmo"] = _clean(parts[5])
    values["station"] = ", ".join(p for p in (_clean(parts[i]) for i in (1, 2, 3)) if p.strip("-"))
    return values


def _data_rows(path: Path, lines: list[str]) -> tuple[np.ndarray, np.ndarray, list[list[str]]]:
    """Split the data rows: (file line numbers (n,), month/day/hour (n, 3) int, row cells)."""
    while lines and not lines[-1].strip():
        lines.pop()  # trailing blank lines
    numbers, cells = [], []
    for n, line in enumerate(lines[EPW_HEADER_LINES:], start=EPW_HEADER_LINES + 1):
        row = line.split(",")
        if len(row) < EPW_MIN_FIELDS:
            raise ValueError(
                f"weather file {path}, line {n}: {len(row)} comma-separated fields, an EPW data "
                f"row has {EPW_N_FIELDS} (this reader needs the first {EPW_MIN_FIELDS}, up to "
                "Wind Speed)"
            )
        numbers.append(n)
        cells.append(row)
    calendar = np.empty((len(cells), 3), dtype=np.int64)
    for j, (name, col) in enumerate((("month", EPW_MONTH), ("day", EPW_DAY), ("hour", EPW_HOUR))):
        for i, row in enumerate(cells):
            try:
                calendar[i, j] = int(row[col])
            except ValueError:
                raise ValueError(
                    f"weather file {path}, line {numbers[i]}, field {name}: {row[col]!r} is not "
                    "an integer"
                ) from None
    return np.array(numbers, dtype=np.int64), calendar, cells


def _rows(n: int) -> str:
    return f"{n} row" if n == 1 else f"{n} rows"


def _field_values(
    path: Path, name: str, spec: EpwField, lines: np.ndarray, cells: list[list[str]]
) -> np.ndarray:
    """One field's values (n,) float64, checked against its missing code and range."""
    raw = [row[spec.column].strip() for row in cells]
    values = np.empty(len(raw))
    for i, text in enumerate(raw):
        try:
            values[i] = float(text)
        except ValueError:
            values[i] = np.nan
        if not np.isfinite(values[i]):
            raise ValueError(
                f"weather file {path}, line {lines[i]}, field {name} ({spec.title}): {text!r} is "
                "not a number"
            )
    where = f"weather file {path}, line {{}}, field {name} ({spec.title}): {{}}"
    missing = np.flatnonzero(values >= spec.missing)
    if missing.size:
        i = missing[0]
        raise ValueError(
            where.format(lines[i], raw[i]) + f" is the EPW missing-value code (>= "
            f"{spec.missing:g}) in {_rows(missing.size)}; fill the gaps (e.g. with the "
            "EnergyPlus Weather Converter) before using the file"
        )
    bad = np.flatnonzero((values < spec.low) | (values > spec.high))
    if bad.size:
        i = bad[0]
        more = f" (and {bad.size - 1} more)" if bad.size > 1 else ""
        raise ValueError(
            where.format(lines[i], raw[i]) + f" {spec.unit} is outside [{spec.low:g}, "
            f"{spec.high:g}]{more}; these ranges (envs.epw.HOURLY_FIELDS) are physical "
            "limits, so the file is wrong there"
        )
    return values


def radiation_limits(latitude: float, longitude: float, tz_hours: float) -> dict[str, np.ndarray]:
    """The physically possible hourly radiation at a site, per field: ``(8760,)`` W/m².

    The Baseline Surface Radiation Network's "physically possible limits" (Long & Shi 2008),
    with ``S`` the extraterrestrial irradiance of the day (the solar constant times the
    Earth-Sun distance factor) and ``μ`` the largest cosine of the sun's apparent zenith
    within the hour (0 while the sun is below the horizon all hour):
    ``ghi <= 1.5 S μ^1.2 + 100``, ``dhi <= 0.95 S μ^1.2 + 50``, ``dni <= S``; each also at
    most :data:`SOLAR_MAX`. So a file cannot put sunshine into the night (a sign of a wrong
    time zone or location), which the solar model would turn into heat.

    Args:
        latitude: Degrees north.
        longitude: Degrees east.
        tz_hours: Time zone of the file's local standard time, hours from UTC.

    Returns:
        ``{"ghi": (8760,), "dni": (8760,), "dhi": (8760,)}`` upper limits, W/m².
    """
    import pvlib  # lazy: pvlib takes ~1 s to import

    tz = _dt.timezone(_dt.timedelta(hours=tz_hours))
    n = HOURS_PER_YEAR * _SUN_SAMPLES
    times = pd.date_range(
        f"{YEAR}-01-01", periods=n + 1, freq=pd.Timedelta(minutes=60 // _SUN_SAMPLES), tz=tz
    )
    sun = pvlib.solarposition.get_solarposition(times, latitude, longitude, method="ephemeris")
    mu = np.cos(np.radians(sun["apparent_zenith"].to_numpy())).clip(min=0.0)
    hourly = np.lib.stride_tricks.sliding_window_view(mu, _SUN_SAMPLES + 1)[::_SUN_SAMPLES]
    mu_max = hourly.max(axis=1)
    doy = pd.date_range(f"{YEAR}-01-01", periods=HOURS_PER_YEAR, freq="h").day_of_year
    s = SOLAR_CONSTANT * (1.0 + 0.033 * np.cos(2.0 * np.pi * doy.to_numpy() / 365.0))
    return {
        "ghi": np.minimum(1.5 * s * mu_max**1.2 + 100.0, SOLAR_MAX),
        "dni": np.minimum(s, SOLAR_MAX),
        "dhi": np.minimum(0.95 * s * mu_max**1.2 + 50.0, SOLAR_MAX),
    }


def _check_humidity(path: Path, arrays: dict[str, np.ndarray], lines: np.ndarray) -> None:
    """ValueError at the first hour whose dry bulb and relative humidity give a dew point above
    :data:`DEW_POINT_MAX` (compared as humidity ratios, by the simulator's psychrometrics)."""
    from envs.simulator import humidity_ratio  # lazy: envs.simulator imports this module

    dry, rh, pressure = arrays["dry_bulb"], arrays["rel_humidity"], arrays["pressure"]
    w = humidity_ratio(dry, rh, pressure)
    w_max = humidity_ratio(np.full_like(dry, DEW_POINT_MAX), np.full_like(dry, 100.0), pressure)
    # w < 0: a vapour pressure above the station pressure (boiling air).
    bad = np.flatnonzero((w > w_max * (1.0 + 1e-12)) | (w < 0.0))
    if bad.size:
        i = bad[0]
        more = f" (and {bad.size - 1} more)" if bad.size > 1 else ""
        raise ValueError(
            f"weather file {path}, line {lines[i]}, field rel_humidity (Relative Humidity): "
            f"{rh[i]:g} % at a dry bulb of {dry[i]:g} °C is air with a dew point above "
            f"{DEW_POINT_MAX:g} °C{more}; the most humid air measured on Earth had 35 °C "
            "(envs.epw.DEW_POINT_MAX)"
        )


def _check_radiation(
    path: Path, site: dict[str, str | float], arrays: dict[str, np.ndarray], lines: np.ndarray
) -> None:
    """ValueError at the first hour whose radiation exceeds :func:`radiation_limits`."""
    lat, lon, tz = (float(site[k]) for k in ("latitude", "longitude", "tz_hours"))
    for name, limit in radiation_limits(lat, lon, tz).items():
        bad = np.flatnonzero(arrays[name] > limit)
        if bad.size:
            i = bad[0]
            spec = HOURLY_FIELDS[name]
            more = f" (and {bad.size - 1} more)" if bad.size > 1 else ""
            raise ValueError(
                f"weather file {path}, line {lines[i]}, field {name} ({spec.title}): "
                f"{arrays[name][i]:g} {spec.unit} is above the physically possible "
                f"{limit[i]:.0f} {spec.unit} for that hour at latitude {lat:g}, "
                f"longitude {lon:g}, time zone {tz:g} h{more}; "
                "check the file's LOCATION line and time zone (the sun's height limits the "
                "radiation, envs.epw.radiation_limits)"
            )


def parse_epw(path: Path) -> tuple[dict[str, str | float], dict[str, np.ndarray]]:
    """Read and check one EPW file (see the module docstring).

    Args:
        path: An existing ``.epw`` file.

    Returns:
        ``(site, arrays)``: the LOCATION header's ``latitude``, ``longitude``, ``tz_hours``,
        ``elevation``, ``wmo`` and ``station``; and the :data:`HOURLY_FIELDS` as ``(8760,)``
        float64 arrays, Jan 1 hour 1 .. Dec 31 hour 24 (Feb 29 rows dropped).

    Raises:
        ValueError: naming the file, line and field, for anything the module docstring lists.
    """
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    if not lines:
        raise ValueError(f"weather file {path} is empty; expected an EPW file")
    site = _location(path, lines[0])
    numbers, calendar, cells = _data_rows(path, lines)
    keep = ~((calendar[:, 0] == 2) & (calendar[:, 1] == 29))
    numbers, calendar = numbers[keep], calendar[keep]
    cells = [row for row, k in zip(cells, keep, strict=True) if k]
    start = pd.date_range(f"{YEAR}-01-01", periods=HOURS_PER_YEAR, freq="h")
    want = np.column_stack([start.month, start.day, start.hour + 1])
    n = min(len(cells), HOURS_PER_YEAR)
    wrong = np.flatnonzero((calendar[:n] != want[:n]).any(axis=1))
    if wrong.size:
        i = wrong[0]
        raise ValueError(
            f"weather file {path}, line {numbers[i]}: month/day/hour "
            f"{tuple(calendar[i].tolist())}, expected {tuple(want[i].tolist())}; rows must run "
            "Jan 1 hour 1 .. Dec 31 hour 24 in order, one per hour"
        )
    if len(cells) != HOURS_PER_YEAR:
        raise ValueError(
            f"weather file {path} has {len(cells)} hourly rows (without Feb 29), "
            f"expected {HOURS_PER_YEAR}: truncated, sub-hourly or not one year"
        )
    arrays = {
        name: _field_values(path, name, spec, numbers, cells)
        for name, spec in HOURLY_FIELDS.items()
    }
    _check_humidity(path, arrays, numbers)
    _check_radiation(path, site, arrays, numbers)
    return site, arrays
