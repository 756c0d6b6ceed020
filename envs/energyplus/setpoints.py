"""A year of per-zone thermostat setpoints, as the EnergyPlus runner and the RC replay take them.

Steps are the 35,040 15-minute steps of 1991 (the building's run period; Jan 1 is a Tuesday,
no holidays), zones SPACE1-1..SPACE5-1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from envs.layout import N_ZONES, ZONE_NAMES
from envs.rules import (
    SETPOINT_HIGH,
    SETPOINT_LOW,
    STEP_SECONDS,
    STEPS_PER_HOUR,  # noqa: F401  (re-exported to envs.energyplus.runner)
    YEAR_STEPS,
    resolve_setpoint_conflicts,
)
from envs.schedules import default_setpoints

YEAR = 1991
N_STEPS = YEAR_STEPS
STEP = pd.Timedelta(seconds=STEP_SECONDS)


def _frozen(value: np.ndarray, name: str) -> np.ndarray:
    arr = np.array(value, dtype=np.float64)
    if arr.shape != (N_STEPS, N_ZONES):
        raise ValueError(
            f"{name} must have shape ({N_STEPS}, {N_ZONES}) (15-minute steps of "
            f"1991, zones {ZONE_NAMES[0]}..{ZONE_NAMES[-1]}), got {arr.shape}"
        )
    if not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(
            f"{name} holds NaN or infinity (first at step {bad[0]}, zone "
            f"{bad[1] + 1}); give a finite setpoint for every step and zone"
        )
    arr.setflags(write=False)
    return arr


def calendar_1991() -> tuple[np.ndarray, ...]:
    """Calendar fields of the building's run period, one per step (start times of 1991).

    Returns:
        ``(month, day_of_month, hour, day_of_week, holiday)``, each ``(35040,)``; ``hour`` is
        the fractional hour of the step start (0..23.75), ``day_of_week`` 0 = Monday (Jan 1
        1991 is a Tuesday) and ``holiday`` all zero (the run period declares none).
    """
    t = step_index()
    hour = t.hour.to_numpy() + t.minute.to_numpy() / 60.0
    return (t.month.to_numpy(), t.day.to_numpy(), hour, t.day_of_week.to_numpy(), np.zeros(N_STEPS))


def step_index() -> pd.DatetimeIndex:
    """The start times of the 35,040 steps of 1991 (naive local standard time)."""
    return pd.date_range(f"{YEAR}-01-01", periods=N_STEPS, freq=STEP, name="time")


@dataclass(frozen=True, eq=False)
class SetpointSchedule:
    """A year of per-zone thermostat setpoints to replay in EnergyPlus.

    Attributes:
        heating: ``(35040, 5)`` heating setpoints, °C, per 15-minute step of 1991 (row ``k``
            starts at ``k`` × 15 min after Jan 1 00:00) and zone SPACE1-1..SPACE5-1.
        cooling: ``(35040, 5)`` cooling setpoints, °C, same layout; ``heating <= cooling``.
        label: What the schedule is (recorded in the result's ``attrs["setpoints"]``).

    Raises:
        ValueError: a wrong shape, NaN / infinity, or a heating setpoint above the cooling one.
    """

    heating: np.ndarray
    cooling: np.ndarray
    label: str = "custom"

    def __post_init__(self) -> None:
        heating = _frozen(self.heating, "heating")
        cooling = _frozen(self.cooling, "cooling")
        over = heating > cooling
        if over.any():
            k, z = np.argwhere(over)[0]
            raise ValueError(
                f"heating setpoint above cooling at {over.sum()} (step, zone) pairs, first at "
                f"step {k}, zone {z + 1}: {heating[k, z]} > {cooling[k, z]} °C; EnergyPlus's "
                "dual-setpoint thermostat needs heating <= cooling (resolve conflicts as the env "
                "does, with SetpointSchedule.from_actions)"
            )
        object.__setattr__(self, "heating", heating)
        object.__setattr__(self, "cooling", cooling)

    @classmethod
    def constant(cls, heating: float, cooling: float) -> SetpointSchedule:
        """The same heating and cooling setpoint (°C) in every zone at every step."""
        return cls(
            np.full((N_STEPS, N_ZONES), float(heating)),
            np.full((N_STEPS, N_ZONES), float(cooling)),
            label=f"constant(heating={heating}, cooling={cooling})",
        )

    @classmethod
    def building_default(cls) -> SetpointSchedule:
        """The building's own schedule (Htg-SetP-Sch / Clg-SetP-Sch) clipped into [15, 30] °C,
        i.e. what the env's actions can express (setbacks 12.8 → 15, 40 and 32.2 → 30 °C)."""
        heat, cool = default_setpoints(*calendar_1991())
        heat = np.clip(heat, SETPOINT_LOW, SETPOINT_HIGH)[:, None]
        cool = np.clip(cool, SETPOINT_LOW, SETPOINT_HIGH)[:, None]
        return cls(
            np.repeat(heat, N_ZONES, axis=1),
            np.repeat(cool, N_ZONES, axis=1),
            label="building default clipped to [15, 30]",
        )

    @classmethod
    def from_actions(cls, actions: np.ndarray, start_step: int) -> SetpointSchedule:
        """Replay env actions over a window; the clipped building default elsewhere.

        Actions are applied as the env applies them: clipped into [15, 30] °C, and a heating
        setpoint above the cooling one sets both to their midpoint.

        Args:
            actions: ``(n, 10)`` env actions ``[heating_1..5, cooling_1..5]`` in °C, or
                ``(n, 2)`` shared ``[heating, cooling]``; row ``i`` is step ``start_step + i``.
            start_step: step of 1991 (0 = Jan 1 00:00, 15-minute steps) of the first action.

        Raises:
            ValueError: a wrong shape, non-finite actions, or a window outside the year.
        """
        a = np.asarray(actions, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] not in (2, 2 * N_ZONES) or a.shape[0] == 0:
            raise ValueError(
                f"actions must have shape (n, {2 * N_ZONES}) or (n, 2) with n >= 1, got {a.shape}"
            )
        if not np.isfinite(a).all():
            raise ValueError("actions hold NaN or infinity; the env rejects such actions too")
        n = a.shape[0]
        if not 0 <= start_step <= N_STEPS - n:
            raise ValueError(
                f"start_step {start_step} with {n} actions runs outside the year's"
                f" {N_STEPS} steps; use 0 <= start_step <= {N_STEPS - n}"
            )
        if a.shape[1] == 2:
            a = np.repeat(a, N_ZONES, axis=1)
        a = np.clip(a, SETPOINT_LOW, SETPOINT_HIGH)
        base = cls.building_default()
        heating, cooling = base.heating.copy(), base.cooling.copy()
        window = slice(start_step, start_step + n)
        heating[window], cooling[window] = resolve_setpoint_conflicts(
            a[:, :N_ZONES], a[:, N_ZONES:]
        )
        return cls(
            heating,
            cooling,
            label=f"actions[{start_step}:{start_step + n}], else building default "
            "clipped to [15, 30]",
        )

    def to_frame(self) -> pd.DataFrame:
        """The schedule as ``(35040, 10)`` columns ``heating_1..5, cooling_1..5``."""
        cols = [f"heating_{z + 1}" for z in range(N_ZONES)]
        cols += [f"cooling_{z + 1}" for z in range(N_ZONES)]
        return pd.DataFrame(
            np.hstack([self.heating, self.cooling]), columns=cols, index=step_index()
        )
