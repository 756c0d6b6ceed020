"""The published observation and action layouts of the five-zone environment.

Agents read observations only through this module (``envs.observation_layout``), never through
simulator internals, so the layout is part of the public contract: any change bumps the env
version.

Observation (float32 vector), in this order:

=====  ======================  ======  ==================================================
index  name                    unit    meaning
=====  ======================  ======  ==================================================
0      month                   -       1..12, at the start of the step
1      day_of_month            -       1..31
2      hour                    h       hour of day at the start of the step, 0..23.75
3      day_of_week             -       0 = Monday .. 6 = Sunday
4      holiday                 -       1 on a holiday of the building's calendar, else 0
5      outdoor_temperature     °C      outdoor dry-bulb over the step
6      outdoor_humidity        %       outdoor relative humidity
7      wind_speed              m/s     site wind speed
8      solar_radiation         W/m²    total (global) horizontal radiation
9-13   occupancy_1..5          people  occupant count per zone over the step
14-18  zone_temperature_1..5   °C      zone air temperature at the start of the step
19-    forecast_<var>_<k>      as var  disturbance forecast, variable-major: for each of
                                       the 9 disturbances above (outdoor_temperature,
                                       outdoor_humidity, wind_speed, solar_radiation,
                                       occupancy_1..5) the values of steps t+1..t+F
=====  ======================  ======  ==================================================

Action (float32 vector, °C): ``[heating_setpoint_1..5, cooling_setpoint_1..5]`` per zone, or
``[heating_setpoint, cooling_setpoint]`` with ``shared_setpoints=True``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from envs.epw import HOURLY_FIELDS
from envs.rules import SETPOINT_HIGH as SETPOINT_HIGH  # re-exported: the action box
from envs.rules import SETPOINT_LOW as SETPOINT_LOW
from envs.weather import RADIATION_STEP_PEAK

N_ZONES = 5
ZONE_NAMES = ("SPACE1-1", "SPACE2-1", "SPACE3-1", "SPACE4-1", "SPACE5-1")
DEFAULT_FORECAST_STEPS = 20

# (name, unit, low, high) of the scalar and per-zone fields before the forecast.
_CALENDAR = (
    ("month", "-", 1.0, 12.0),
    ("day_of_month", "-", 1.0, 31.0),
    ("hour", "h", 0.0, 24.0),
    ("day_of_week", "-", 0.0, 6.0),
    ("holiday", "-", 0.0, 1.0),
)
# The weather bounds are what weather accepted by envs.weather.read_epw can give (the table of
# physical ranges in envs.epw); the step values of radiation reach 7/6 of the hourly maximum (an
# hour of sun between dark hours, after envs.weather.to_steps' energy-conserving interpolation).
# Noise (weather_noise, forecast_noise) is clipped to these bounds.
_WEATHER = (
    ("outdoor_temperature", "°C", HOURLY_FIELDS["dry_bulb"].low, HOURLY_FIELDS["dry_bulb"].high),
    (
        "outdoor_humidity",
        "%",
        HOURLY_FIELDS["rel_humidity"].low,
        HOURLY_FIELDS["rel_humidity"].high,
    ),
    ("wind_speed", "m/s", HOURLY_FIELDS["wind_speed"].low, HOURLY_FIELDS["wind_speed"].high),
    ("solar_radiation", "W/m²", 0.0, RADIATION_STEP_PEAK * HOURLY_FIELDS["ghi"].high),
)
# The occupant-count bound is generous (the building has 11/5/11/5/20 design occupants).
_OCCUPANCY = tuple((f"occupancy_{z + 1}", "people", 0.0, 100.0) for z in range(N_ZONES))
# From the coldest accepted outdoor air (the building is heated) to well above the warmest zone
# in the hottest accepted climate (tests/envs/test_observation_bounds.py).
_ZONE_TEMPERATURE = tuple(
    (f"zone_temperature_{z + 1}", "°C", HOURLY_FIELDS["dry_bulb"].low, 80.0) for z in range(N_ZONES)
)
#: The disturbances that the forecast covers, in forecast order.
FORECAST_VARIABLES: tuple[str, ...] = tuple(f[0] for f in _WEATHER + _OCCUPANCY)


@dataclass(frozen=True, eq=False)
class ObservationLayout:
    """Names, units, bounds and index ranges of the observation vector.

    Attributes:
        forecast_steps: F, the number of future steps in the disturbance forecast.
        names: one name per observation element, ``(obs_dim,)``.
        units: one unit per element.
        low, high: the observation space bounds, ``(obs_dim,)`` float32.
        groups: slices of named groups: ``calendar``, ``weather``, ``occupancy``,
            ``zone_temperature``, ``forecast`` and ``forecast_<variable>`` for each variable.
    """

    forecast_steps: int
    names: tuple[str, ...]
    units: tuple[str, ...]
    low: np.ndarray = field(repr=False)
    high: np.ndarray = field(repr=False)
    groups: dict[str, slice] = field(repr=False)
    _columns: dict[tuple[str, ...], np.ndarray] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )
    """The indices of the name tuples :meth:`select` was given."""

    @property
    def dim(self) -> int:
        """The length of the observation vector."""
        return len(self.names)

    def index(self, name: str) -> int:
        """Index of one named element, e.g. ``"zone_temperature_3"``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(
                f"no observation element named {name!r}; names look like 'month', "
                f"'zone_temperature_1', 'forecast_outdoor_temperature_1' (see .names)"
            ) from None

    def get(self, obs: np.ndarray, key: str) -> np.ndarray:
        """Read a field or group from one observation ``(obs_dim,)`` or a batch ``(n, obs_dim)``.

        Args:
            obs: observation(s), last axis ``obs_dim``.
            key: an element name (returns ``(...)``), or a group name (returns ``(..., size)``);
                ``forecast_<variable>`` groups return ``(..., forecast_steps)``.
        """
        obs = self._checked(obs)
        if key in self.groups:
            return obs[..., self.groups[key]]
        return obs[..., self.index(key)]

    def select(self, obs: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
        """Several named elements at once, in the order given: ``(..., len(names))`` (a copy).

        One indexing for all of them, where a controller reading a few fields on every step
        would otherwise pay :meth:`get`'s cost for each."""
        columns = self._columns.get(names)
        if columns is None:
            columns = self._columns[names] = np.array([self.index(n) for n in names])
        return self._checked(obs)[..., columns]

    def _checked(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs)
        if obs.shape[-1] != self.dim:
            raise ValueError(
                f"observation has last dimension {obs.shape[-1]}, layout expects {self.dim} "
                f"(forecast_steps={self.forecast_steps}); build the layout with the env's "
                f"forecast_steps"
            )
        return obs

    def table(self) -> list[tuple[str, str, str, float, float]]:
        """Rows ``(index range, name, unit, low, high)`` with the forecast folded per variable."""
        rows = []
        head = self.groups["forecast"].start
        for i in range(head):
            rows.append(
                (str(i), self.names[i], self.units[i], float(self.low[i]), float(self.high[i]))
            )
        for var in FORECAST_VARIABLES if self.forecast_steps else ():
            s = self.groups[f"forecast_{var}"]
            rows.append(
                (
                    f"{s.start}-{s.stop - 1}",
                    f"forecast_{var}_1..{self.forecast_steps}",
                    self.units[s.start],
                    float(self.low[s.start]),
                    float(self.high[s.start]),
                )
            )
        return rows


def observation_layout(forecast_steps: int = DEFAULT_FORECAST_STEPS) -> ObservationLayout:
    """The observation layout for a given forecast length (no env needed).

    Args:
        forecast_steps: F ≥ 0; 0 removes the forecast.
    """
    if not isinstance(forecast_steps, int | np.integer) or forecast_steps < 0:
        raise ValueError(f"forecast_steps must be an integer >= 0, got {forecast_steps!r}")
    forecast_steps = int(forecast_steps)
    head = _CALENDAR + _WEATHER + _OCCUPANCY + _ZONE_TEMPERATURE
    fields = list(head)
    groups: dict[str, slice] = {}
    start = 0
    for group, members in (
        ("calendar", _CALENDAR),
        ("weather", _WEATHER),
        ("occupancy", _OCCUPANCY),
        ("zone_temperature", _ZONE_TEMPERATURE),
    ):
        groups[group] = slice(start, start + len(members))
        start += len(members)
    by_name = {f[0]: f for f in head}
    groups["forecast"] = slice(start, start + forecast_steps * len(FORECAST_VARIABLES))
    for var in FORECAST_VARIABLES:
        _, unit, lo, hi = by_name[var]
        groups[f"forecast_{var}"] = slice(start, start + forecast_steps)
        fields += [(f"forecast_{var}_{k + 1}", unit, lo, hi) for k in range(forecast_steps)]
        start += forecast_steps
    return ObservationLayout(
        forecast_steps=forecast_steps,
        names=tuple(f[0] for f in fields),
        units=tuple(f[1] for f in fields),
        low=np.array([f[2] for f in fields], dtype=np.float32),
        high=np.array([f[3] for f in fields], dtype=np.float32),
        groups=groups,
    )


def action_names(shared_setpoints: bool = False) -> tuple[str, ...]:
    """Names of the action elements: per-zone ``heating_setpoint_z`` then ``cooling_setpoint_z``."""
    if shared_setpoints:
        return ("heating_setpoint", "cooling_setpoint")
    return tuple(f"heating_setpoint_{z + 1}" for z in range(N_ZONES)) + tuple(
        f"cooling_setpoint_{z + 1}" for z in range(N_ZONES)
    )


def split_action(action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-zone (heating, cooling) setpoints ``(..., 5)`` from a 10- or 2-value action."""
    action = np.asarray(action)
    if action.shape[-1] == 2 * N_ZONES:
        return action[..., :N_ZONES], action[..., N_ZONES:]
    if action.shape[-1] == 2:
        shape = action.shape[:-1] + (N_ZONES,)
        return (np.broadcast_to(action[..., :1], shape), np.broadcast_to(action[..., 1:], shape))
    raise ValueError(f"action must have 10 (per-zone) or 2 (shared) values, got {action.shape}")


def join_action(heating: np.ndarray, cooling: np.ndarray, shared_setpoints: bool) -> np.ndarray:
    """Inverse of :func:`split_action`: a float32 action from per-zone setpoints ``(..., 5)``."""
    heating = np.asarray(heating, dtype=np.float32)
    cooling = np.asarray(cooling, dtype=np.float32)
    if shared_setpoints:
        return np.stack([heating[..., 0], cooling[..., 0]], axis=-1).astype(np.float32)
    return np.concatenate([heating, cooling], axis=-1).astype(np.float32)
