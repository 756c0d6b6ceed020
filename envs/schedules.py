"""The building's calendar and its EnergyPlus ``Schedule:Compact`` day profiles.

The epJSON's schedules (OCCUPY-1, LIGHTS-1, EQUIP-1, INFIL-SCH, Htg-SetP-Sch, Clg-SetP-Sch) are
stored in the building data file as day profiles: for each day type a list of
``[until_hour, value]`` pairs, exactly as the ``Until: HH:MM`` fields of the compact schedule.
Day types follow EnergyPlus: ``weekday`` (Mon–Fri), ``weekend`` (Sat, Sun) and ``holiday``.

Calendar: the building's RunPeriod is 1991 (Jan 1 is a Tuesday) and neither the epJSON nor the
TMY3/IWEC files declare holidays or daylight saving, so by default no day is a holiday — as in
EnergyPlus. ``holidays`` (a tuple of ``"MM-DD"``) marks extra days; they then follow the
schedules' ``Holiday`` day type (which the epJSON groups with weekends).

Note on Htg-SetP-Sch / Clg-SetP-Sch: the file's ``For: WeekEnds Holiday`` clause applies to
Saturday *and* Sunday (21.1/23.9 °C 7:00–13:00, then 12.8/32.2 °C); we follow the file.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from envs.frozen import FrozenMap

DAY_TYPES = ("weekday", "weekend", "holiday")

# The building's default thermostat schedule (epJSON Htg-SetP-Sch / Clg-SetP-Sch), as
# (until_hour, heating °C, cooling °C) per day type. AllOtherDays equals WeekDays in the file.
_THERMOSTAT = {
    "weekday": ((7.0, 12.8, 40.0), (18.0, 21.1, 23.9), (24.0, 12.8, 40.0)),
    "weekend": ((7.0, 12.8, 40.0), (13.0, 21.1, 23.9), (24.0, 12.8, 32.2)),
}
_THERMOSTAT["holiday"] = _THERMOSTAT["weekend"]
# The same as tables by day type (rows padded with the last row, never reached: "until" inf).
_ROWS = max(len(rows) for rows in _THERMOSTAT.values())
_UNTIL, _HEATING, _COOLING = (
    np.array(
        [
            [rows[min(r, len(rows) - 1)][column] for r in range(_ROWS)]
            for rows in (_THERMOSTAT[name] for name in DAY_TYPES)
        ]
    )
    for column in range(3)
)
_LAST_ROW = np.array([len(_THERMOSTAT[name]) - 1 for name in DAY_TYPES])
_UNTIL[np.arange(_ROWS) > _LAST_ROW[:, None]] = np.inf


@dataclass(frozen=True)
class DayProfile:
    """A compact-schedule day profile: value ``values[i]`` until hour ``until[i]``.

    Attributes:
        until: ``(n,)`` increasing hours, the last one 24.
        values: ``(n,)`` schedule values.
    """

    until: tuple[float, ...]
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        if not self.until or self.until[-1] != 24.0 or list(self.until) != sorted(self.until):
            raise ValueError(f"a day profile must end at 24:00 and increase: {self.until}")

    def at(self, hour: np.ndarray) -> np.ndarray:
        """Value at hour-of-day ``hour`` (..., any shape), 0 ≤ hour < 24."""
        idx = np.searchsorted(np.asarray(self.until), np.asarray(hour), side="right")
        return np.asarray(self.values)[np.minimum(idx, len(self.values) - 1)]


@dataclass(frozen=True)
class Schedule:
    """One compact schedule: a day profile per day type, optionally per date range.

    Attributes:
        name: the epJSON schedule name.
        through: ``(m,)`` day-of-year (1..365) at which each period ends (``Through: MM/DD``).
        days: per period, a read-only mapping day type → :class:`DayProfile`.
    """

    name: str
    through: tuple[int, ...]
    days: tuple[Mapping[str, DayProfile], ...]

    def __post_init__(self) -> None:
        # Schedules live in the cached, shared building: no caller may change one in place.
        object.__setattr__(self, "through", tuple(self.through))
        object.__setattr__(self, "days", tuple(FrozenMap(d) for d in self.days))

    def evaluate(
        self, day_of_year: np.ndarray, hour: np.ndarray, day_type: np.ndarray
    ) -> np.ndarray:
        """Schedule value per step.

        Args:
            day_of_year: ``(n,)`` 1..365.
            hour: ``(n,)`` hour of day at which to evaluate.
            day_type: ``(n,)`` index into :data:`DAY_TYPES`.
        """
        period = np.searchsorted(np.asarray(self.through), day_of_year, side="left")
        out = np.zeros(np.shape(hour), dtype=float)
        for p, profiles in enumerate(self.days):
            for t, name in enumerate(DAY_TYPES):
                mask = (period == p) & (day_type == t)
                if mask.any():
                    out[mask] = profiles[name].at(hour[mask])
        return out


def day_type_of(day_of_week: np.ndarray, holiday: np.ndarray) -> np.ndarray:
    """Day-type index (0 weekday, 1 weekend, 2 holiday) from day of week (0 = Monday)."""
    day_of_week = np.asarray(day_of_week)
    kind = np.where(day_of_week >= 5, 1, 0)
    return np.where(np.asarray(holiday) > 0.5, 2, kind)


def default_setpoints(
    month: np.ndarray,
    day_of_month: np.ndarray,
    hour: np.ndarray,
    day_of_week: np.ndarray,
    holiday: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The building's own thermostat setpoints (epJSON Htg-SetP-Sch / Clg-SetP-Sch).

    The schedule depends only on the day type and the hour; ``month`` and ``day_of_month`` are
    accepted so that callers can pass the observation's calendar fields unchanged.

    Args:
        month, day_of_month, hour, day_of_week, holiday: calendar fields, any common shape.

    Returns:
        ``(heating, cooling)`` in °C, arrays of the broadcast shape. Values are the file's own
        (12.8 / 40 / 32.2 °C setbacks included), i.e. possibly outside the action range.
    """
    hour = np.asarray(hour, dtype=float)
    kind = day_type_of(day_of_week, holiday)
    if kind.shape != hour.shape:
        kind = np.broadcast_to(kind, hour.shape)
    # the row in force: how many of the day type's "until" hours have passed (numpy's
    # searchsorted, side="right"), at most its last row; one table lookup for every day type
    passed = (hour[..., None] >= _UNTIL[kind]).sum(axis=-1)
    row = np.minimum(passed, _LAST_ROW[kind])
    return _HEATING[kind, row], _COOLING[kind, row]


def parse_compact(name: str, fields: list) -> Schedule:
    """Parse an epJSON ``Schedule:Compact`` field list into a :class:`Schedule`.

    Supports the subset the building uses: ``Through: MM/DD``, ``For: <day types>`` with
    WeekDays/Weekdays, WeekEnds/Weekends, Holiday, AllDays, AllOtherDays (design and custom day
    types are ignored: the env never simulates them), ``Until: HH:MM`` and a value.
    """
    periods: list[dict[str, DayProfile]] = []
    through: list[int] = []
    current: dict[str, DayProfile] = {}
    targets: list[str] = []
    until: list[float] = []
    values: list[float] = []

    def close_for() -> None:
        if targets and until:
            for t in targets:
                current.setdefault(t, DayProfile(tuple(until), tuple(values)))
        targets.clear()
        until.clear()
        values.clear()

    i = 0
    while i < len(fields):
        f = fields[i]
        text = str(f).strip()
        low = text.lower()
        if low.startswith("through:"):
            close_for()
            if current:
                periods.append(dict(current))
                current.clear()
            m, d = (int(x) for x in text.split(":", 1)[1].strip().split("/"))
            through.append(_day_of_year(m, d))
        elif low.startswith("for:"):
            close_for()
            words = low.split(":", 1)[1].replace(",", " ").split()
            targets.extend(_day_types_for(words, current))
        elif low.startswith("until:"):
            hh, mm = text.split(":", 1)[1].strip().split(":")
            until.append(int(hh) + int(mm) / 60.0)
            values.append(float(fields[i + 1]))
            i += 1
        i += 1
    close_for()
    if current:
        periods.append(dict(current))
    for p in periods:
        missing = [t for t in DAY_TYPES if t not in p]
        if missing:
            raise ValueError(f"schedule {name!r} does not define day types {missing}")
    return Schedule(name=name, through=tuple(through), days=tuple(periods))


def _day_types_for(words: list[str], defined: dict) -> list[str]:
    out: list[str] = []
    for w in words:
        if w in ("weekdays",):
            out.append("weekday")
        elif w in ("weekends",):
            out.append("weekend")
        elif w == "holiday" or w == "holidays":
            out.append("holiday")
        elif w == "alldays":
            out.extend(DAY_TYPES)
        elif w == "allotherdays":
            out.extend(t for t in DAY_TYPES if t not in defined)
    return out


_CUMULATIVE = np.cumsum([0, 31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31])


def _day_of_year(month: int, day: int) -> int:
    return int(_CUMULATIVE[month - 1] + day)


def schedule_to_dict(s: Schedule) -> dict:
    """A TOML-friendly form of a schedule (used by the building derivation script)."""
    return {
        "through": list(s.through),
        "periods": [
            {t: {"until": list(p[t].until), "values": list(p[t].values)} for t in DAY_TYPES}
            for p in s.days
        ],
    }


def schedule_from_dict(name: str, d: dict) -> Schedule:
    """Inverse of :func:`schedule_to_dict`."""
    days = tuple(
        {
            t: DayProfile(
                tuple(float(x) for x in p[t]["until"]), tuple(float(x) for x in p[t]["values"])
            )
            for t in DAY_TYPES
        }
        for p in d["periods"]
    )
    return Schedule(name=name, through=tuple(int(x) for x in d["through"]), days=days)
