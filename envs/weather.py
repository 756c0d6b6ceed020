"""Weather for the five-zone building: EPW reading, shipped cities, 15-minute steps, OU noise.

Choices made here (they are part of the environment's definition):

* **EPW convention.** Row ``h`` (``h = 1..24`` of a day) of an EPW file holds the temperatures,
  humidity, pressure, wind and horizontal infrared at the *end* of hour ``h``, and the solar
  radiation (``ghi``, ``dni``, ``dhi``) integrated over the hour ending at ``h``, i.e. the mean
  irradiance of that hour in W/m². Hour ``h`` of day 1 spans ``[h - 1, h)`` hours after Jan 1
  00:00 local standard time (EPW files carry no daylight saving time).
* **One calendar year.** Every weather here has exactly 8760 hourly rows, Jan 1 01:00 .. Dec 31
  24:00. Feb 29 rows of leap-year files are dropped. Step times use the year 1991, the
  building's RunPeriod year (non-leap, Jan 1 1991 is a Tuesday).
* **Accepted values.** :func:`read_epw` refuses (ValueError naming the file, the line and the
  field) a malformed row, a missing-value code, and any value outside these ranges
  (:data:`HOURLY_FIELDS`; both ends accepted). Temperatures, humidity, pressure and wind are
  the EnergyPlus EPW data dictionary's ranges; it bounds radiation only below, so the upper
  limits here are physical ones (no hourly mean exceeds the extraterrestrial 1408 W/m²; a black
  sky at 70 °C emits 785 W/m² of infrared):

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

  The LOCATION header's latitude (-90..90), longitude (-180..180), time zone (-12..14 h) and
  elevation (-1000..9999.9 m) are checked too; month, day and hour must be integers.
* **Shipped cities.** :func:`load_city` reads ``data/weather/<key>.npz`` next to this module,
  made by ``python -m envs.derive.derive_weather`` from the EPW files (see ``PROVENANCE.md``
  there). Arrays are stored as float32; the loader rounds them to 2 decimals in float64, which
  gives back exactly what :func:`read_epw` returns for the source file (EPW values carry at
  most one decimal; the derive script checks the round trip).
* **Steps** (:func:`to_steps`, 4 per hour = 35,040 a year). State variables (dry bulb, relative
  humidity, wind speed, pressure, horizontal IR) are point values at each hour's end (h:00),
  linearly interpolated to each step's *midpoint*. Radiation values are hourly means centred
  at ``h - 0.5``; they are linearly interpolated at step midpoints between hour centres,
  clipped at 0, then rescaled per hour so that the mean of the hour's steps equals the EPW
  value (energy conserving), and set to 0 in hours whose EPW value is 0 (night). The year
  wraps around: Dec 31 24:00 is the neighbour of Jan 1 00:00, so interpolation is periodic.
* **Noise.** :func:`ornstein_uhlenbeck` is Sinergym's ``weather_variability`` process with the
  time step in hours, so ``sigma`` is (nearly) the stationary standard deviation and ``tau``
  the correlation time in hours.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, fields
from functools import cache
from pathlib import Path

import numpy as np
import pandas as pd

TARGET_CITIES: tuple[str, ...] = ("Pittsburgh", "Tucson", "NewYork")
REFERENCE_CITIES: tuple[str, ...] = (
    "Chicago",
    "Aurora",
    "Golden",
    "Sterling",
    "PortAngeles",
    "Sydney",
    "Bogota",
    "Granada",
    "Helsinki",
    "Tokyo",
    "Antananarivo",
    "Lisboa",
    "Stockholm",
)
CITIES: tuple[str, ...] = TARGET_CITIES + REFERENCE_CITIES

HOURS_PER_YEAR = 8760
YEAR = 1991
DATA_DIR = Path(__file__).resolve().parent / "data" / "weather"

#: WMO station id -> city key of the shipped EPW files.
WMO_KEYS: dict[str, str] = {
    "725205": "Pittsburgh",
    "722745": "Tucson",
    "744860": "NewYork",
    "725300": "Chicago",
    "724695": "Aurora",
    "724666": "Golden",
    "724030": "Sterling",
    "727885": "PortAngeles",
    "947670": "Sydney",
    "802220": "Bogota",
    "084190": "Granada",
    "029740": "Helsinki",
    "477150": "Tokyo",
    "670830": "Antananarivo",
    "085360": "Lisboa",
    "024600": "Stockholm",
}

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

#: The largest step value of radiation over the largest hourly value that :func:`to_steps` can
#: give: an hour of sun between two dark hours has steps 5/6, 7/6, 7/6, 5/6 of its mean.
RADIATION_STEP_PEAK = 7.0 / 6.0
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
STATE_FIELDS = ("dry_bulb", "rel_humidity", "wind_speed", "pressure", "horizontal_ir")
RADIATION_FIELDS = ("ghi", "dni", "dhi")


def _frozen_array(value: object, n: int, name: str) -> np.ndarray:
    arr = np.array(value, dtype=np.float64)
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {arr.shape}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Location:
    """Where a weather series was measured (from the EPW LOCATION line).

    Attributes:
        key: City key (one of :data:`CITIES` for shipped files, else the EPW file stem).
        station: Station name, state/province and country from the LOCATION line.
        wmo: WMO station id as written in the file (leading zeros kept).
        latitude: Degrees north.
        longitude: Degrees east.
        tz_hours: Time zone of the local standard time, hours from UTC.
        elevation: Metres above sea level.
        source: File name of the source EPW.
    """

    key: str
    station: str
    wmo: str
    latitude: float
    longitude: float
    tz_hours: float
    elevation: float
    source: str


@dataclass(frozen=True, eq=False)
class HourlyWeather:
    """One year of hourly EPW weather; every array has shape (8760,), float64, read-only.

    Index ``i`` is hour ``i + 1`` of the year: state values at its end, radiation its mean.

    Attributes:
        location: Station metadata.
        dry_bulb: Dry-bulb temperature, °C, shape (8760,).
        dew_point: Dew-point temperature, °C, shape (8760,).
        rel_humidity: Relative humidity, %, shape (8760,).
        pressure: Station pressure, Pa, shape (8760,).
        wind_speed: Wind speed, m/s, shape (8760,).
        wind_direction: Wind direction, degrees from north, shape (8760,).
        ghi: Global horizontal irradiance, W/m², shape (8760,).
        dni: Direct normal irradiance, W/m², shape (8760,).
        dhi: Diffuse horizontal irradiance, W/m², shape (8760,).
        horizontal_ir: Horizontal infrared radiation from the sky, W/m², shape (8760,).
    """

    location: Location
    dry_bulb: np.ndarray
    dew_point: np.ndarray
    rel_humidity: np.ndarray
    pressure: np.ndarray
    wind_speed: np.ndarray
    wind_direction: np.ndarray
    ghi: np.ndarray
    dni: np.ndarray
    dhi: np.ndarray
    horizontal_ir: np.ndarray

    def __post_init__(self) -> None:
        for name in HOURLY_FIELDS:
            object.__setattr__(self, name, _frozen_array(getattr(self, name), HOURS_PER_YEAR, name))


@dataclass(frozen=True, eq=False)
class StepWeather:
    """Weather at simulation steps over the whole year; arrays (n_steps,), float64, read-only.

    Attributes:
        location: Station metadata.
        steps_per_hour: Steps per hour (4 gives n_steps = 35,040).
        dry_bulb: Dry-bulb temperature at the step midpoint, °C, shape (n_steps,).
        rel_humidity: Relative humidity at the step midpoint, %, shape (n_steps,).
        wind_speed: Wind speed at the step midpoint, m/s, shape (n_steps,).
        pressure: Station pressure at the step midpoint, Pa, shape (n_steps,).
        horizontal_ir: Horizontal infrared at the step midpoint, W/m², shape (n_steps,).
        ghi: Mean global horizontal irradiance over the step, W/m², shape (n_steps,).
        dni: Mean direct normal irradiance over the step, W/m², shape (n_steps,).
        dhi: Mean diffuse horizontal irradiance over the step, W/m², shape (n_steps,).
        times: Start of each step, naive local standard time in 1991, length n_steps.
    """

    location: Location
    steps_per_hour: int
    dry_bulb: np.ndarray
    rel_humidity: np.ndarray
    wind_speed: np.ndarray
    pressure: np.ndarray
    horizontal_ir: np.ndarray
    ghi: np.ndarray
    dni: np.ndarray
    dhi: np.ndarray
    times: pd.DatetimeIndex

    def __post_init__(self) -> None:
        n = len(self.times)
        for name in STATE_FIELDS + RADIATION_FIELDS:
            object.__setattr__(self, name, _frozen_array(getattr(self, name), n, name))

    @property
    def n_steps(self) -> int:
        """Number of steps in the year."""
        return len(self.times)

    @property
    def midpoints(self) -> pd.DatetimeIndex:
        """Mid-time of each step, length n_steps."""
        return self.times + pd.Timedelta(hours=0.5 / self.steps_per_hour)


def _clean(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip()


#: LOCATION header field -> (0-based position, unit, low, high): the EPW data dictionary's.
LOCATION_FIELDS: dict[str, tuple[int, str, float, float]] = {
    "latitude": (6, "°", -90.0, 90.0),
    "longitude": (7, "°", -180.0, 180.0),
    "tz_hours": (8, "h", -12.0, 14.0),
    "elevation": (9, "m", -1000.0, 9999.9),
}


def _location(path: Path, line: str) -> Location:
    """The LOCATION header (line 1): ``LOCATION,city,state,country,source,WMO,lat,lon,tz,elev``."""
    parts = line.rstrip("\r\n").split(",")
    if parts[0].strip().upper() != "LOCATION" or len(parts) < 10:
        raise ValueError(
            f"weather file {path}, line 1: expected the EPW LOCATION header "
            "'LOCATION,city,state,country,source,WMO,latitude,longitude,time zone,elevation', "
            f"got {line[:80]!r}"
        )
    values = {}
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
    wmo = _clean(parts[5])
    station = ", ".join(p for p in (_clean(parts[i]) for i in (1, 2, 3)) if p.strip("-"))
    return Location(
        key=WMO_KEYS.get(wmo, path.stem), station=station, wmo=wmo, source=path.name, **values
    )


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
            f"{spec.high:g}]{more}; these ranges (envs.weather.HOURLY_FIELDS) are physical "
            "limits, so the file is wrong there"
        )
    return values


def radiation_limits(location: Location) -> dict[str, np.ndarray]:
    """The physically possible hourly radiation at a site, per field: ``(8760,)`` W/m².

    The Baseline Surface Radiation Network's "physically possible limits" (Long & Shi 2008),
    with ``S`` the extraterrestrial irradiance of the day (the solar constant times the
    Earth-Sun distance factor) and ``μ`` the largest cosine of the sun's apparent zenith
    within the hour (0 while the sun is below the horizon all hour):
    ``ghi <= 1.5 S μ^1.2 + 100``, ``dhi <= 0.95 S μ^1.2 + 50``, ``dni <= S``; each also at
    most :data:`SOLAR_MAX`. So a file cannot put sunshine into the night (a sign of a wrong
    time zone or location), which the solar model would turn into heat.

    Args:
        location: The site (latitude, longitude, time zone, elevation).

    Returns:
        ``{"ghi": (8760,), "dni": (8760,), "dhi": (8760,)}`` upper limits, W/m².
    """
    import datetime as _dt

    import pvlib  # lazy: pvlib takes ~1 s to import

    tz = _dt.timezone(_dt.timedelta(hours=location.tz_hours))
    n = HOURS_PER_YEAR * _SUN_SAMPLES
    times = pd.date_range(
        f"{YEAR}-01-01", periods=n + 1, freq=pd.Timedelta(minutes=60 // _SUN_SAMPLES), tz=tz
    )
    sun = pvlib.solarposition.get_solarposition(
        times, location.latitude, location.longitude, method="ephemeris"
    )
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
            "(envs.weather.DEW_POINT_MAX)"
        )


def _check_radiation(
    path: Path, location: Location, arrays: dict[str, np.ndarray], lines: np.ndarray
) -> None:
    """ValueError at the first hour whose radiation exceeds :func:`radiation_limits`."""
    for name, limit in radiation_limits(location).items():
        bad = np.flatnonzero(arrays[name] > limit)
        if bad.size:
            i = bad[0]
            spec = HOURLY_FIELDS[name]
            more = f" (and {bad.size - 1} more)" if bad.size > 1 else ""
            raise ValueError(
                f"weather file {path}, line {lines[i]}, field {name} ({spec.title}): "
                f"{arrays[name][i]:g} {spec.unit} is above the physically possible "
                f"{limit[i]:.0f} {spec.unit} for that hour at latitude {location.latitude:g}, "
                f"longitude {location.longitude:g}, time zone {location.tz_hours:g} h{more}; "
                "check the file's LOCATION line and time zone (the sun's height limits the "
                "radiation, envs.weather.radiation_limits)"
            )


def read_epw(path: str | os.PathLike[str]) -> HourlyWeather:
    """Read any EPW file into an :class:`HourlyWeather`, checking every value it reads.

    Args:
        path: Path of the ``.epw`` file.

    Returns:
        The year's hourly weather, arrays of shape (8760,). Feb 29 rows are dropped.

    Raises:
        FileNotFoundError: ``path`` is not a file.
        ValueError: naming the file, line and field: a malformed LOCATION header or data row
            (too few fields, a non-number), rows that are not one full year of hourly rows
            from Jan 1 01:00 to Dec 31 24:00, a missing-value code, or a value outside the
            physical range of :data:`HOURLY_FIELDS` (the module docstring's table).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(
            f"EPW file not found: {path}. For the weather shipped with clue-gym use "
            f"envs.weather.load_city(key) with a key from envs.weather.CITIES: {', '.join(CITIES)}"
        )
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    if not lines:
        raise ValueError(f"weather file {path} is empty; expected an EPW file")
    location = _location(path, lines[0])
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
    _check_radiation(path, location, arrays, numbers)
    return HourlyWeather(location=location, **arrays)


def _normalise(key: str) -> str:
    return re.sub(r"[\s_.\-]", "", key).lower()


@cache
def _load_npz(key: str) -> HourlyWeather:
    path = DATA_DIR / f"{key}.npz"
    if not path.is_file():
        raise FileNotFoundError(
            f"shipped weather file {path} is missing; regenerate it with "
            "python -m envs.derive.derive_weather"
        )
    with np.load(path, allow_pickle=False) as npz:
        arrays = {name: np.round(npz[name].astype(np.float64), 2) for name in HOURLY_FIELDS}
        meta = {f.name: npz[f.name].item() for f in fields(Location)}
    return HourlyWeather(location=Location(**meta), **arrays)


class UnknownCityError(ValueError, KeyError):
    """A city key that is not a shipped city: a ``ValueError`` (a wrong value), and a
    ``KeyError`` as :func:`load_city` raised before."""

    def __str__(self) -> str:  # ValueError's plain message, not KeyError's repr of it
        return str(self.args[0]) if self.args else ""


def city_key(key: str) -> str:
    """The canonical key of a shipped city; case, spaces, dots, dashes and underscores are
    ignored (``"newyork"`` and ``"New York"`` give ``"NewYork"``).

    Raises:
        UnknownCityError: ``key`` is not a shipped city (the message lists the valid keys).
    """
    matches = {_normalise(k): k for k in CITIES}
    canonical = matches.get(_normalise(str(key)))
    if canonical is None:
        raise UnknownCityError(
            f"unknown city {key!r}; valid keys: {', '.join(CITIES)} (or pass weather='file.epw')"
        )
    return canonical


def load_city(key: str) -> HourlyWeather:
    """Load the hourly weather of a shipped city.

    Args:
        key: City key from :data:`CITIES`, matched by :func:`city_key`.

    Returns:
        The city's hourly weather, arrays of shape (8760,), equal to :func:`read_epw` of the
        source EPW file.

    Raises:
        UnknownCityError: ``key`` is not a shipped city (a ``KeyError`` and a ``ValueError``;
            the message lists the valid keys).
    """
    return _load_npz(city_key(key))


def _energy_conserving(hourly: np.ndarray, mid: np.ndarray, steps_per_hour: int) -> np.ndarray:
    """Hourly means (n,) -> step means (n * steps_per_hour,) whose hourly means are ``hourly``."""
    n = hourly.shape[0]
    raw = np.interp(mid, np.arange(n) + 0.5, hourly, period=n).clip(min=0.0)
    raw = raw.reshape(n, steps_per_hour)
    mean = raw.mean(axis=1)  # > 0 wherever hourly > 0: the hour's own weight is >= 0.5
    out = raw * np.divide(hourly, mean, out=np.zeros(n), where=mean > 0.0)[:, None]
    out[hourly <= 0.0] = 0.0
    return out.clip(min=0.0).ravel()


def to_steps(weather: HourlyWeather, steps_per_hour: int = 4) -> StepWeather:
    """Resample a year of hourly weather to simulation steps (see the module docstring).

    Args:
        weather: Hourly weather, arrays of shape (8760,).
        steps_per_hour: Steps per hour; must divide 60 (EnergyPlus' rule for timesteps).

    Returns:
        Step weather with arrays of shape (8760 * steps_per_hour,) and the step start times.

    Raises:
        ValueError: ``steps_per_hour`` is not a positive divisor of 60.
    """
    if (
        isinstance(steps_per_hour, bool)
        or not isinstance(steps_per_hour, int | np.integer)
        or steps_per_hour < 1
        or 60 % steps_per_hour
    ):
        raise ValueError(f"steps_per_hour must be a positive divisor of 60, got {steps_per_hour!r}")
    s = int(steps_per_hour)
    n = HOURS_PER_YEAR
    mid = (np.arange(n * s) + 0.5) / s  # step midpoints, hours after Jan 1 00:00
    ends = np.arange(1, n + 1, dtype=np.float64)  # state values hold at hour ends
    values = {name: np.interp(mid, ends, getattr(weather, name), period=n) for name in STATE_FIELDS}
    for name in RADIATION_FIELDS:
        values[name] = _energy_conserving(getattr(weather, name), mid, s)
    times = pd.date_range(f"{YEAR}-01-01", periods=n * s, freq=pd.Timedelta(minutes=60 // s))
    return StepWeather(location=weather.location, steps_per_hour=s, times=times, **values)


def ornstein_uhlenbeck(
    rng: np.random.Generator, n: int, sigma: float, mu: float, tau_hours: float, dt_hours: float
) -> np.ndarray:
    """Sinergym-style Ornstein-Uhlenbeck noise, e.g. to perturb the outdoor temperature.

    ``x[0] = 0``, ``x[i+1] = x[i] + dt * (-(x[i] - mu) / tau) + sigma * sqrt(2 / tau) * sqrt(dt)
    * N(0, 1)`` (Sinergym's ``weather_variability``, ``dt`` in hours). Stationary std: ``sigma /
    sqrt(1 - dt / (2 tau))`` ~ ``sigma`` for ``dt << tau``; the mean relaxes from 0 to ``mu``.

    Args:
        rng: Random generator (draws ``n - 1`` standard normals).
        n: Length of the series.
        sigma: Noise scale (stationary std for ``dt << tau``), >= 0.
        mu: Long-run mean.
        tau_hours: Correlation time in hours, > 0.
        dt_hours: Time step in hours, with ``0 < dt_hours < 2 * tau_hours`` (stability).

    Returns:
        The series, shape (n,), float64.

    Raises:
        ValueError: Invalid ``n``, ``sigma``, ``tau_hours`` or ``dt_hours``.
    """
    if n < 1 or sigma < 0 or tau_hours <= 0 or not 0 < dt_hours < 2 * tau_hours:
        raise ValueError(
            f"need n >= 1, sigma >= 0, tau_hours > 0, 0 < dt_hours < 2 tau_hours; "
            f"got n={n}, sigma={sigma}, tau_hours={tau_hours}, dt_hours={dt_hours}"
        )
    from scipy.signal import lfilter  # lazy: scipy.signal takes ~0.7 s to import

    x = np.zeros(int(n))
    if n > 1:
        noise = sigma * np.sqrt(2.0 / tau_hours) * np.sqrt(dt_hours) * rng.standard_normal(n - 1)
        # x[i+1] = (1 - dt/tau) x[i] + dt mu/tau + noise[i], as a linear recursive filter
        x[1:] = lfilter([1.0], [1.0, dt_hours / tau_hours - 1.0], dt_hours * mu / tau_hours + noise)
    return x
