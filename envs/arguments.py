"""Checks of :class:`envs.FiveZoneEnv`'s constructor arguments, each with one clear error.

Every check names the argument, what was given and what is expected. A value of the wrong type
raises :class:`ArgumentTypeError` (a ``TypeError``); a value of the right type but outside what
the env accepts raises ``ValueError``; a file that is not there raises ``FileNotFoundError``.
Each check returns the argument in the form the env stores (a ``bool``, an ``int``, a sorted
tuple of holidays, a canonical city key, ...).
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from pathlib import Path
from typing import TypeVar

import numpy as np

from envs.rules import DAYS_PER_YEAR, STEPS_PER_DAY, YEAR_STEPS
from envs.weather import city_key

MONTHS = ("jan", "feb", "mar", "apr", "may", "jun", "jul", "aug", "sep", "oct", "nov", "dec")
MONTH_DAYS = (31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31)  # the TMY year has no Feb 29
#: The longest episode, days: ten TMY years.
MAX_PERIOD_DAYS = 3650
#: The longest warm-up before an episode, days.
MAX_WARMUP_DAYS = 60
_MM_DD = re.compile(r"\d\d-\d\d")
Choice = TypeVar("Choice", str, str | None)


class ArgumentTypeError(TypeError, ValueError):
    """A constructor argument of the wrong type.

    A ``TypeError``; also a ``ValueError``, which the env raised for these inputs before its
    arguments were type-checked, so that ``except ValueError`` in callers keeps working.
    """


def _given(value: object) -> str:
    """``type value`` for messages, e.g. ``str '12-25'``, ``float 1.0``, ``None``."""
    return "None" if value is None else f"{type(value).__name__} {value!r}"


def _is_int(value: object) -> bool:
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


def check_bool(name: str, value: object) -> bool:
    """``value`` as a ``bool``; only ``True``/``False`` (or numpy bools) are accepted.

    Raises:
        ArgumentTypeError: anything else (``"yes"``, ``1``, ``1.0``, ``None``).
    """
    if not isinstance(value, bool | np.bool_):
        raise ArgumentTypeError(f"{name} must be True or False, got {_given(value)}")
    return bool(value)


def check_int(name: str, value: object, low: int, high: int) -> int:
    """``value`` as an ``int`` in ``low..high`` (bools and floats are refused).

    Raises:
        ArgumentTypeError: not an integer.
        ValueError: outside ``low..high``.
    """
    if not _is_int(value):
        raise ArgumentTypeError(f"{name} must be an integer in {low}..{high}, got {_given(value)}")
    number = int(value)  # type: ignore[call-overload]
    if not low <= number <= high:
        raise ValueError(f"{name} must be an integer in {low}..{high}, got {value!r}")
    return number


def check_choice(name: str, value: object, choices: tuple[Choice, ...]) -> Choice:
    """``value`` if it is one of ``choices`` (strings, possibly ``None``).

    Raises:
        ArgumentTypeError: neither a string nor an allowed ``None``.
        ValueError: a string that is not one of ``choices``.
    """
    listed = ", ".join(repr(c) for c in choices)
    for choice in choices:
        if value is choice or (isinstance(value, str) and value == choice):
            return choice
    if not isinstance(value, str):
        raise ArgumentTypeError(f"{name} must be one of {listed}, got {_given(value)}")
    raise ValueError(f"{name} must be one of {listed}, got {value!r}")


def _day_of_year(name: str, text: str) -> int:
    """1-based day of the year of a ``"MM-DD"`` date (``ValueError`` if not a valid date)."""
    try:
        month, day = (int(v) for v in text.split("-"))
        if not (1 <= month <= 12 and 1 <= day <= MONTH_DAYS[month - 1]):
            raise ValueError
    except ValueError:
        raise ValueError(
            f"{name} {text!r} is not a valid 'MM-DD' date of a non-leap year "
            "(e.g. '01-09' for January 9)"
        ) from None
    return sum(MONTH_DAYS[: month - 1]) + day


def check_period(period: object) -> tuple[int, int, str]:
    """``(start step of the year, number of steps, label)`` of a ``period`` argument.

    Args:
        period: ``"year"``, a month ``"jan"`` … ``"dec"`` (any case), or a ``(start, days)``
            pair (tuple or list): ``start`` a ``"MM-DD"`` date or a 1-based day of the year
            (an integer), ``days`` an integer in 1..3650.

    Raises:
        ArgumentTypeError: not a string or a pair; a start or days of the wrong type.
        ValueError: an unknown name, a pair of another length, an invalid date or day, days
            out of range.
    """
    forms = "'year', a month ('jan' .. 'dec') or a (start, days) pair"
    if isinstance(period, str):
        key = period.lower()
        if key == "year":
            return 0, YEAR_STEPS, "year"
        if key in MONTHS:
            m = MONTHS.index(key)
            return sum(MONTH_DAYS[:m]) * STEPS_PER_DAY, MONTH_DAYS[m] * STEPS_PER_DAY, key
        raise ValueError(
            f"unknown period {period!r}: use 'year', a month ({', '.join(MONTHS)}) "
            "or (start, days) with start 'MM-DD' or a day of the year, e.g. ('12-25', 7)"
        )
    if not isinstance(period, tuple | list):
        raise ArgumentTypeError(f"period must be {forms}, got {_given(period)}")
    if len(period) != 2:
        raise ValueError(
            f"period must be {forms}; got a {type(period).__name__} of length {len(period)}: "
            f"{period!r}"
        )
    start, days = period
    if isinstance(start, str):
        doy = _day_of_year("period start", start)
    elif _is_int(start):
        doy = int(start)
        if not 1 <= doy <= DAYS_PER_YEAR:
            raise ValueError(f"period start day {doy} outside 1..{DAYS_PER_YEAR}")
    else:
        raise ArgumentTypeError(
            f"period start must be a 'MM-DD' date or an integer day of the year "
            f"1..{DAYS_PER_YEAR}, got {_given(start)}"
        )
    n_days = check_int("period days", days, 1, MAX_PERIOD_DAYS)
    # the label of file names and tables, as the leaderboard's job keys write a period
    # (``01-07+5d``: ':' is not allowed in every file system's names)
    month = next(m for m in range(12) if doy <= sum(MONTH_DAYS[: m + 1]))
    day = doy - sum(MONTH_DAYS[:month])
    label = f"{month + 1:02d}-{day:02d}+{n_days}d"
    return (doy - 1) * STEPS_PER_DAY, n_days * STEPS_PER_DAY, label


def check_holidays(holidays: object) -> tuple[str, ...]:
    """The holidays as a sorted tuple of distinct ``"MM-DD"`` strings.

    Args:
        holidays: an iterable (tuple, list, set, ...) of ``"MM-DD"`` strings, e.g.
            ``("01-01", "12-25")``; ``()`` for none. A bare string is refused, not iterated.

    Raises:
        ArgumentTypeError: a string, a non-iterable, or an element that is not a string.
        ValueError: an element that is not a two-digit ``"MM-DD"`` date of a non-leap year.
    """
    if isinstance(holidays, str | bytes):
        raise ArgumentTypeError(
            f"holidays must be an iterable of 'MM-DD' strings, got the single string "
            f"{holidays!r}; wrap it: holidays=({holidays!r},)"
        )
    if not isinstance(holidays, Iterable):
        raise ArgumentTypeError(
            f"holidays must be an iterable of 'MM-DD' strings such as ('01-01', '12-25'), "
            f"got {_given(holidays)}"
        )
    out = set()
    for item in holidays:
        if not isinstance(item, str):
            raise ArgumentTypeError(
                f"holidays must hold 'MM-DD' strings such as '12-25', got {_given(item)}"
            )
        if not _MM_DD.fullmatch(item):
            raise ValueError(
                f"holiday {item!r} is not a 'MM-DD' date with two-digit month and day "
                "(e.g. '07-04')"
            )
        _day_of_year("holiday", item)
        out.add(str(item))
    return tuple(sorted(out))


def check_city(city: object) -> str:
    """The canonical key of a shipped city (case, spaces, dots, dashes and underscores ignored).

    Raises:
        ArgumentTypeError: not a string.
        envs.weather.UnknownCityError: not a shipped city (a ``ValueError`` and a ``KeyError``;
            the message lists the valid keys).
    """
    if not isinstance(city, str):
        raise ArgumentTypeError(
            f"city must be a string, a city key such as 'Pittsburgh' (envs.CITIES), "
            f"got {_given(city)}; for your own EPW file pass weather='path.epw'"
        )
    return city_key(city)


def _path(name: str, value: object, what: str) -> Path:
    if not isinstance(value, str | os.PathLike):
        raise ArgumentTypeError(f"{name} must be None or a path of {what}, got {_given(value)}")
    return Path(value)


def check_weather(weather: object) -> str | None:
    """The absolute path (as a string) of an EPW file, or ``None`` for the ``city``'s weather.

    Raises:
        ArgumentTypeError: neither ``None``, a string nor a path.
        ValueError: the name does not end in ``.epw``.
        FileNotFoundError: no such file.
    """
    if weather is None:
        return None
    path = _path("weather", weather, "an .epw file")
    if path.suffix.lower() != ".epw":
        raise ValueError(f"weather must be an .epw file path, got {weather!r}")
    if not path.is_file():
        raise FileNotFoundError(f"weather file {weather} not found")
    return str(path.resolve())


def check_building(building: object) -> str | None:
    """The building data file as given (a string), or ``None`` for the shipped building (a
    missing file is :func:`envs.building.load_building`'s ``FileNotFoundError``).

    Raises:
        ArgumentTypeError: neither ``None``, a string nor a path.
    """
    if building is None:
        return None
    return str(_path("building", building, "a building data file"))


def check_forecast_steps(forecast_steps: object) -> int:
    """The forecast length F, an integer 0..35,040 (a forecast longer than the TMY year would
    repeat it)."""
    return check_int("forecast_steps", forecast_steps, 0, YEAR_STEPS)


def check_warmup_days(warmup_days: object) -> int:
    """The warm-up length in days, an integer 0..60."""
    return check_int("warmup_days", warmup_days, 0, MAX_WARMUP_DAYS)
