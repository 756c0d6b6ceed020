"""The reward's published definition, for agents that plan with it (CLUE paper Eq. 2).

``r = -w·λ_E·P - (1-w)·λ_T·mean_z(violation_z)``: P the HVAC electric power (W), violation the
distance (°C) of a zone's air temperature at the step's end outside the comfort band, ``w`` the
energy weight (``REWARD_WEIGHTS[mode]`` = (w while occupied, w otherwise); "occupied" means any
zone has occupants during the step). The env computes it in ``envs.kernel``.

This module is the home of the reward's constants (λ_E, λ_T and the weights per mode); the
comfort band is a domain rule of :mod:`envs.rules`, re-exported here for the planners.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from envs.rules import SUMMER_BAND, WINTER_BAND, comfort_band

__all__ = ["LAMBDA_E", "LAMBDA_T", "REWARD_WEIGHTS", "SUMMER_BAND", "WINTER_BAND", "comfort_band"]

LAMBDA_E = 1e-4
"""λ_E: reward per W of HVAC electric power."""
LAMBDA_T = 1.0
"""λ_T: reward per °C of comfort violation (mean over the zones)."""
REWARD_WEIGHTS: Mapping[str, tuple[float, float]] = MappingProxyType(
    {"clue": (0.1, 1.0), "sinergym": (0.5, 0.5)}
)
"""Energy weight ``w`` per reward mode: (while occupied, otherwise)."""
