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
SUMMER_MONTHS = (6, 9)  # June 1 to September 30, inclusive


def is_summer(month: np.ndarray | int) -> np.ndarray:
    """True where ``month`` (1..12, scalar or array) is in the summer comfort season."""
    m = np.asarray(month)
    return (m >= SUMMER_MONTHS[0]) & (m <= SUMMER_MONTHS[1])


def comfort_band(month: np.ndarray | int) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) comfort bounds °C: summer (Jun 1–Sep 30) [23, 26], otherwise [20, 23.5].

    Args:
        month: 1..12, scalar or array; the bounds have its shape.
    """
    summer = is_summer(month)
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
