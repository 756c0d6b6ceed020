"""Rule-based controllers: the building's own thermostat schedule and Sinergym's RBC5Zone.

Both read only the calendar fields of the observation (through the public
:mod:`envs.layout`), are deterministic, keep no state, and answer a single observation
``(obs_dim,)`` with one action ``(action_dim,)`` and a batch ``(n_envs, obs_dim)`` with a batch
``(n_envs, action_dim)``, as SB3's ``PolicyPredictor`` does. ``action_dim`` is 10 (per-zone
``[heating_1..5, cooling_1..5]``) or 2 (``shared_setpoints=True``).

Observations with a non-finite calendar field (NaN or inf in month, day of month, hour, day of
week or holiday) cannot be placed in the calendar; such rows get the controller's *occupied*
setpoints (DefaultSchedule: 21.1 / 23.9 °C; SinergymRBC: the winter pair 20 / 23.5 °C), which
keep the zones comfortable whatever the actual time is. The answer is always finite and inside
the action range [15, 30] °C.
"""

from __future__ import annotations

import math
from typing import Any, Self

import numpy as np

from envs.layout import (
    DEFAULT_FORECAST_STEPS,
    N_ZONES,
    SETPOINT_HIGH,
    SETPOINT_LOW,
    ObservationLayout,
    join_action,
    observation_layout,
)
from envs.rules import HEMISPHERES, SUMMER_BAND, WINTER_BAND, comfort_band

__all__ = ["BandedSchedule", "DefaultSchedule", "SinergymRBC"]

Calendar = dict[str, np.ndarray]
"""Calendar fields of a batch, ``(n,)`` each."""
Setpoints = tuple[np.ndarray, np.ndarray]
"""Heating and cooling setpoints of each zone, ``(n, 5)`` each."""

_CALENDAR_FIELDS = ("month", "day_of_month", "hour", "day_of_week", "holiday")
# A calendar that is certainly an occupied working hour: Monday 12:00, not a holiday.
_OCCUPIED_CALENDAR = {
    "month": 1.0,
    "day_of_month": 2.0,
    "hour": 12.0,
    "day_of_week": 0.0,
    "holiday": 0.0,
}
_OCCUPIED_ROW = np.array([_OCCUPIED_CALENDAR[name] for name in _CALENDAR_FIELDS])
#: the calendar fields that are whole numbers (all but the hour, rounded when read)
_WHOLE = np.array([name != "hour" for name in _CALENDAR_FIELDS])
#: single observations' answers remembered per controller (by READS' values) at most
_MEMO_SIZE = 65536


class _CalendarController:
    """Shared plumbing: shapes, calendar reading and action assembly (not public)."""

    READS: tuple[str, ...] = _CALENDAR_FIELDS
    """The observation fields the answer depends on (besides the whole calendar's being
    finite); a subclass names exactly the fields its rule reads (a test checks that no other
    field changes the answer)."""

    def __init__(
        self,
        forecast_steps: int = DEFAULT_FORECAST_STEPS,
        shared_setpoints: bool = False,
        hemisphere: str = "north",
    ) -> None:
        if hemisphere not in HEMISPHERES:
            raise ValueError(f"hemisphere must be one of {HEMISPHERES}, got {hemisphere!r}")
        self.layout: ObservationLayout = observation_layout(forecast_steps)
        self.forecast_steps = int(forecast_steps)
        self.shared_setpoints = bool(shared_setpoints)
        #: the comfort band's seasons (the env's ``hemisphere``; :func:`envs.rules.comfort_band`)
        self.hemisphere = hemisphere
        # the fields a remembered answer is keyed by (READS), then the rest of the calendar
        # (only finite calendars are remembered: a non-finite one reads as occupied noon)
        self._memo_fields = self.READS + tuple(f for f in _CALENDAR_FIELDS if f not in self.READS)
        self._memo: dict[tuple[float, ...], np.ndarray] = {}

    @classmethod
    def for_env(cls, env: Any) -> Self:
        """A controller shaped for ``env`` (a ``FiveZoneEnv``, possibly wrapped).

        Args:
            env: the environment; its ``unwrapped.layout.forecast_steps`` and
                ``unwrapped.shared_setpoints`` fix the observation and action shapes, its
                ``unwrapped.hemisphere`` (north where it has none) the comfort band's seasons.
        """
        base = getattr(env, "unwrapped", env)
        try:
            forecast_steps = base.layout.forecast_steps
            shared = base.shared_setpoints
        except AttributeError:
            raise TypeError(
                f"{cls.__name__}.for_env needs a clue-gym FiveZoneEnv (with .layout and "
                f".shared_setpoints), got {type(base).__name__}; build the controller "
                f"directly with {cls.__name__}(forecast_steps=..., shared_setpoints=...)"
            ) from None
        hemisphere = getattr(base, "hemisphere", "north")
        return cls(forecast_steps=forecast_steps, shared_setpoints=shared, hemisphere=hemisphere)

    @property
    def action_dim(self) -> int:
        """2 with shared setpoints, else 10."""
        return 2 if self.shared_setpoints else 2 * N_ZONES

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """The action for one observation or a batch (SB3 ``PolicyPredictor`` call).

        Args:
            observation: ``(obs_dim,)`` or ``(n_envs, obs_dim)``.
            state: ignored (the controller is stateless); returned unchanged.
            episode_start: ignored, ``(n_envs,)``.
            deterministic: ignored; the controller is always deterministic.

        Returns:
            ``(action, state)``: action ``(action_dim,)`` or ``(n_envs, action_dim)`` float32
            in [15, 30] °C, and ``state`` as given.
        """
        obs = np.asarray(observation, dtype=np.float64)
        if obs.ndim not in (1, 2):
            raise ValueError(
                f"observation must be (obs_dim,) or (n_envs, obs_dim), got shape {obs.shape}"
            )
        if obs.ndim == 2:
            return self._decide(obs), state
        # One observation, as a rollout asks: the answer depends only on the fields the
        # controller reads (READS), so it is remembered by their values: the numpy work of an
        # answer took longer than a step of the RC env.
        row = self.layout.select(obs, self._memo_fields).tolist()
        if not all(map(math.isfinite, row)):  # a non-finite calendar reads as occupied noon
            return self._decide(obs[None])[0], state
        key = tuple(row[: len(self.READS)])
        action = self._memo.get(key)
        if action is None:
            if len(self._memo) >= _MEMO_SIZE:
                self._memo.clear()
            action = self._memo[key] = self._decide(obs[None])[0]
        return action.copy(), state

    def _decide(self, batch: np.ndarray) -> np.ndarray:
        """The actions ``(n, action_dim)`` of a batch ``(n, obs_dim)``."""
        calendar = self._calendar(batch)
        heating, cooling = self._setpoints(**calendar)
        # (2, n, 5): both setpoints clipped into the action range, the same in every zone
        pair = np.clip(np.stack([heating, cooling]), SETPOINT_LOW, SETPOINT_HIGH)
        zones = np.repeat(pair[:, :, None], N_ZONES, axis=2)
        zone_heating, zone_cooling = self._per_zone(batch, calendar, (zones[0], zones[1]))
        return join_action(zone_heating, zone_cooling, self.shared_setpoints)

    def _per_zone(self, batch: np.ndarray, calendar: Calendar, zones: Setpoints) -> Setpoints:
        """The ``(n, 5)`` setpoints of each zone (the calendar's, unchanged here); with shared
        setpoints the first zone's are sent."""
        del batch, calendar
        return zones

    def _calendar(self, batch: np.ndarray) -> Calendar:
        """Calendar fields ``(n,)`` each; rows with a non-finite field become occupied noon."""
        values = self.layout.select(batch, _CALENDAR_FIELDS)  # (n, 5), a copy
        bad = ~np.isfinite(values).all(axis=-1)
        if bad.any():
            values[bad] = _OCCUPIED_ROW
        values[:, _WHOLE] = np.rint(values[:, _WHOLE])
        return dict(zip(_CALENDAR_FIELDS, values.T, strict=True))

    def _setpoints(self, **calendar: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(forecast_steps={self.forecast_steps}, "
            f"shared_setpoints={self.shared_setpoints}, hemisphere={self.hemisphere!r})"
        )


class DefaultSchedule(_CalendarController):
    """The building's own thermostat schedule (5ZoneAutoDXVAV ``Htg-SetP-Sch``/``Clg-SetP-Sch``).

    The schedule comes from :func:`envs.schedules.default_setpoints` and is, in °C
    (heating / cooling), with the hour taken at the start of the 15-minute step:

    ==============================  ============  ============  ============
    day type                        before 7:00   7:00-18:00    after 18:00
    ==============================  ============  ============  ============
    Monday-Friday                   12.8 / 40     21.1 / 23.9   12.8 / 40
    Sat, Sun and holidays           12.8 / 40     21.1 / 23.9   12.8 / 32.2
                                                  (to 13:00)    (from 13:00)
    ==============================  ============  ============  ============

    The epJSON file groups weekends and holidays in one day type (``WeekEnds Holiday``), so a
    holiday (observation field ``holiday`` = 1) on a weekday follows the weekend row.

    **Range rule.** The setback values 12.8 °C (heating) and 40 / 32.2 °C (cooling) lie outside
    the action range [15, 30] °C, so they are clipped to the nearest bound: 12.8 → 15, 40 → 30,
    32.2 → 30; the occupied values 21.1 / 23.9 are inside the range and pass unchanged. The
    clipped controller is therefore *not* the EnergyPlus model's own control: at night and on
    weekend afternoons it heats to 15 °C instead of 12.8 °C and cools above 30 °C instead of
    40 °C (32.2 °C), so it uses somewhat more setback energy than the unconstrained schedule
    would, and the env never has to clip its actions (``clipped_actions`` stays 0).

    This is the comparison baseline of the evaluation harness (``*_vs_default`` metrics).

    Args:
        forecast_steps: F of the env's observation (fixes ``obs_dim``).
        shared_setpoints: emit 2 values ``[heating, cooling]`` instead of 10 per-zone values.
    """

    READS: tuple[str, ...] = ("hour", "day_of_week", "holiday")  # the day type and the hour

    def _setpoints(self, **calendar: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        from envs import default_setpoints

        heating, cooling = default_setpoints(
            calendar["month"],
            calendar["day_of_month"],
            calendar["hour"],
            calendar["day_of_week"],
            calendar["holiday"],
        )
        return heating, cooling  # the calendar's shape, (n,)


class BandedSchedule(DefaultSchedule):
    """The building's schedule with every occupied zone's setpoints moved into the comfort band.

    While a zone has occupants (the observation's ``occupancy``), its heating setpoint is at
    least the band's lower edge and its cooling setpoint at most the upper edge (the month's
    band, :func:`envs.rules.comfort_band`); unoccupied zones keep the schedule. It differs
    from :class:`DefaultSchedule` only where the schedule itself leaves the band while people
    are there: in summer its occupied heating setpoint, 21.1 °C, lies below the band's 23 °C,
    so a cool morning stays cold under the schedule. With shared setpoints, any occupied zone
    moves the shared pair. A planning agent's fallback option (``fallback="banded"``); a
    non-finite occupancy reading counts as occupied.
    """

    READS = (
        *DefaultSchedule.READS,
        "month",
        *(f"occupancy_{z}" for z in range(1, N_ZONES + 1)),
    )

    def _per_zone(self, batch: np.ndarray, calendar: Calendar, zones: Setpoints) -> Setpoints:
        """The schedule's setpoints, occupied zones' moved inside the month's band."""
        heating, cooling = zones
        low, high = (
            np.asarray(b, float).reshape(-1, 1)
            for b in comfort_band(calendar["month"], self.hemisphere)
        )
        occupants = self.layout.get(batch, "occupancy")
        occupied = ~(np.nan_to_num(occupants, nan=1.0) <= 0)  # (n, 5)
        if self.shared_setpoints:
            occupied = np.broadcast_to(occupied.any(axis=-1, keepdims=True), occupied.shape)
        return (
            np.where(occupied, np.maximum(heating, low), heating),
            np.where(occupied, np.minimum(cooling, high), cooling),
        )


class SinergymRBC(_CalendarController):
    """Sinergym's ``RBC5Zone`` rule-based controller (ASHRAE 55 seasonal setpoints).

    Heating / cooling setpoints of (23, 26) °C from June 1 to September 30 inclusive ("summer")
    and (20, 23.5) °C on every other day, at all hours, for all zones; both pairs lie inside the
    action range. Only the observation's month decides (the seasons are whole months). South
    of the equator (``hemisphere="south"``, the env's) summer is December 1 to March 31, as the
    env's band.

    Args:
        forecast_steps: F of the env's observation (fixes ``obs_dim``).
        shared_setpoints: emit 2 values ``[heating, cooling]`` instead of 10 per-zone values.
        hemisphere: ``"north"`` or ``"south"``, the env's (``for_env`` reads it).
    """

    SUMMER = SUMMER_BAND
    """(heating, cooling) °C from June 1 to September 30: the reward's summer comfort band."""
    WINTER = WINTER_BAND
    """(heating, cooling) °C on the other days: the winter comfort band."""

    READS: tuple[str, ...] = ("month",)  # the seasons are whole months

    def _setpoints(self, **calendar: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # The setpoints are the comfort band of the month (envs.rules.comfort_band).
        return comfort_band(calendar["month"], self.hemisphere)
