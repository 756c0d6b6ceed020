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
* **Accepted values.** :func:`read_epw` refuses a file with a malformed row or a physically
  impossible value, naming the file, the line and the field; the ranges are in :mod:`envs.epw`.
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

from envs.epw import (
    HOURLY_FIELDS,
    HOURS_PER_YEAR,
    YEAR,
    parse_epw,
)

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

#: The largest step value of radiation over the largest hourly value that :func:`to_steps` can
#: give: an hour of sun between two dark hours has steps 5/6, 7/6, 7/6, 5/6 of its mean.
RADIATION_STEP_PEAK = 7.0 / 6.0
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


def epw_site_key(path: str | os.PathLike[str]) -> str | None:
    """The city key :func:`read_epw` gives an EPW file, from its LOCATION line alone (the
    shipped station's key by WMO id, else the file stem); None when the first line is not a
    LOCATION header (:func:`read_epw` refuses such a file with the reason)."""
    path = Path(path)
    with path.open(errors="replace") as f:
        fields = f.readline().split(",")
    if len(fields) < 10 or fields[0].strip().upper() != "LOCATION":
        return None
    return WMO_KEYS.get(fields[5].strip(), path.stem)


def read_epw(path: str | os.PathLike[str]) -> HourlyWeather:
    """Read any EPW file into an :class:`HourlyWeather`, checking every value it reads.

    Args:
        path: Path of the ``.epw`` file.

    Returns:
        The year's hourly weather, arrays of shape (8760,). Feb 29 rows are dropped.

    Raises:
        FileNotFoundError: ``path`` is not a file.
        ValueError: naming the file, line and field: a malformed LOCATION header or data row,
            rows that are not one full year of hourly rows from Jan 1 01:00 to Dec 31 24:00,
            a missing-value code, or a physically impossible value (:mod:`envs.epw`).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(
            f"EPW file not found: {path}. For the weather shipped with clue-gym use "
            f"envs.weather.load_city(key) with a key from envs.weather.CITIES: {', '.join(CITIES)}"
        )
    site, arrays = parse_epw(path)
    wmo = str(site["wmo"])
    location = Location(
        key=WMO_KEYS.get(wmo, path.stem),
        station=str(site["station"]),
        wmo=wmo,
        latitude=float(site["latitude"]),
        longitude=float(site["longitude"]),
        tz_hours=float(site["tz_hours"]),
        elevation=float(site["elevation"]),
        source=path.name,
    )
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


EPW_DIR = Path(__file__).resolve().parent / "data" / "epw"
"""The source EPW files of the shipped cities, xz-compressed (``<source name>.xz``)."""


def city_epw(key: str) -> Path:
    """The source EPW file of a shipped city, for programs that read EPW files themselves
    (EnergyPlus, the derivation scripts, tests).

    The repository ships each source EPW xz-compressed in ``envs/data/epw/``; this unpacks it
    once into the user's cache (``$XDG_CACHE_HOME/clue-gym/epw``, else ``~/.cache``; never into
    the checkout) and checks it byte for byte against the SHA-256 its npz records.

    Raises:
        UnknownCityError: ``key`` is not a shipped city.
        FileNotFoundError: the compressed file is missing from this install.
    """
    import hashlib
    import lzma
    import os

    location = load_city(key).location
    packed = EPW_DIR / f"{location.source}.xz"
    if not packed.is_file():
        raise FileNotFoundError(
            f"the shipped EPW of {location.key} ({packed}) is missing from this install; "
            f"reinstall clue-gym"
        )
    with np.load(DATA_DIR / f"{location.key}.npz", allow_pickle=False) as npz:
        expected = str(npz["sha256"])
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "clue-gym" / "epw"
    target = cache / location.source
    if target.is_file() and hashlib.sha256(target.read_bytes()).hexdigest() == expected:
        return target
    data = lzma.decompress(packed.read_bytes())
    if hashlib.sha256(data).hexdigest() != expected:
        raise ValueError(f"{packed} does not unpack to the EPW its npz was made from; reinstall")
    cache.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{target.name}.tmp-{os.getpid()}")
    tmp.write_bytes(data)
    os.replace(tmp, target)  # atomic: parallel workers never read half a file
    return target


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
