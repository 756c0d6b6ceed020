"""The reward's published definition, for agents that plan with it (CLUE paper Eq. 2).

``r = -w·λ_E·P - (1-w)·λ_T·mean_z(violation_z)``: P the HVAC electric power (W), violation the
distance (°C) of a zone's air temperature at the step's end outside the comfort band, ``w`` the
energy weight (``REWARD_WEIGHTS[mode]`` = (w while occupied, w otherwise); "occupied" means any
zone has occupants during the step). The env computes it in ``envs.kernel``; this module only
publishes the same constants so planners need no simulator internals.
"""

from __future__ import annotations

import numpy as np

from envs.five_zone_env import REWARD_WEIGHTS
from envs.simulator import LAMBDA_E, LAMBDA_T, SUMMER_BAND, WINTER_BAND

__all__ = ["LAMBDA_E", "LAMBDA_T", "REWARD_WEIGHTS", "SUMMER_BAND", "WINTER_BAND", "comfort_band"]


def comfort_band(month: np.ndarray | int) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) comfort bounds °C: summer (Jun 1–Sep 30) [23, 26], otherwise [20, 23.5].

    Args:
        month: 1..12, scalar or array.
    """
    summer = (np.asarray(month) >= 6) & (np.asarray(month) <= 9)
    return (
        np.where(summer, SUMMER_BAND[0], WINTER_BAND[0]),
        np.where(summer, SUMMER_BAND[1], WINTER_BAND[1]),
    )
