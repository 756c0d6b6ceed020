"""The world's domain rules, each written once: the time step, the comfort band, the setpoints'
range and the midpoint rule.

Everything that needs one of these (the kernel, the env, the EnergyPlus schedules, the agents'
planners and data tools) imports it from here, so a rule cannot drift between copies.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

# -- time --------------------------------------------------------------------------------------
STEPS_PER_HOUR = 4
STEPS_PER_DAY = 24 * STEPS_PER_HOUR  # 96
DAYS_PER_YEAR = 365  # the TMY year has no 29 February
YEAR_STEPS = DAYS_PER_YEAR * STEPS_PER_DAY  # 35,040
STEP_HOURS = 1.0 / STEPS_PER_HOUR
STEP_SECONDS = 3600.0 * STEP_HOURS  # 900 s
STEP_KWH_PER_W = STEP_HOURS / 1000.0  # kWh of one step at 1 W

# -- setpoints ---------------------------------------------------------------------------------
SETPOINT_LOW = 15.0  # °C, the action box
SETPOINT_HIGH = 30.0

# -- comfort (the reward's band, CLUE paper Eq. 2 after Sinergym's 5Zone) ----------------------
WINTER_BAND = (20.0, 23.5)  # °C
SUMMER_BAND = (23.0, 26.0)  # °C
SUMMER_MONTHS = (6, 9)  # June 1 to September 30, inclusive (north of the equator)
SOUTHERN_SUMMER_MONTHS = (12, 3)  # December 1 to March 31: the same season, six months on
HEMISPHERES = ("north", "south")


def hemisphere_of(latitude: float) -> str:
    """``"south"`` for a site south of the equator (latitude < 0), else ``"north"``."""
    return "south" if latitude < 0 else "north"


def is_summer(month: np.ndarray | int, hemisphere: str = "north") -> np.ndarray:
    """True where ``month`` (1..12, scalar or array) is in the summer comfort season of the
    ``hemisphere``: Jun 1–Sep 30 in the north, Dec 1–Mar 31 in the south."""
    m = np.asarray(month)
    if hemisphere == "north":
        return (m >= SUMMER_MONTHS[0]) & (m <= SUMMER_MONTHS[1])
    if hemisphere == "south":
        return (m >= SOUTHERN_SUMMER_MONTHS[0]) | (m <= SOUTHERN_SUMMER_MONTHS[1])
    raise ValueError(f"hemisphere must be one of {HEMISPHERES}, got {hemisphere!r}")


def comfort_band(
    month: np.ndarray | int, hemisphere: str = "north"
) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) comfort bounds °C: summer [23, 26], otherwise [20, 23.5]; summer is
    Jun 1–Sep 30 north of the equator (Sinergym's 5Zone), Dec 1–Mar 31 south of it.

    Args:
        month: 1..12, scalar or array; the bounds have its shape.
        hemisphere: ``"north"`` or ``"south"`` (:func:`hemisphere_of` a site's latitude).
    """
    summer = is_summer(month, hemisphere)
    return (
        np.where(summer, SUMMER_BAND[0], WINTER_BAND[0]),
        np.where(summer, SUMMER_BAND[1], WINTER_BAND[1]),
    )


# -- the midpoint rule -------------------------------------------------------------------------
T = TypeVar("T")


def resolve_setpoint_conflicts(
    heating: T, cooling: T, where: Callable[..., Any] = np.where
) -> tuple[T, T]:
    """Where a heating setpoint is above its cooling one, both become their midpoint.

    This is the env's rule (a dual-setpoint thermostat cannot heat above where it cools); data
    tools and planners apply it to predict what the env will apply. The kernel's compiled loop
    (:func:`envs.kernel.resolve_setpoints`) is this rule per zone, checked against this function
    by the tests.

    Args:
        heating, cooling: ``(..., n_zones)`` setpoints, °C (numpy arrays, or torch tensors with
            ``where=torch.where``).
        where: the array library's ``where``.

    Returns:
        ``(heating, cooling)`` with conflicts resolved, same shapes.
    """
    mid = 0.5 * (heating + cooling)  # type: ignore[operator]
    conflict = heating > cooling  # type: ignore[operator]
    return where(conflict, mid, heating), where(conflict, mid, cooling)
