"""The environment ids, re-exported from :mod:`envs.registration`, where they are registered.

``envs`` holds the envs, so it holds their table of contents too (``import envs`` registers
every id); this module keeps ``clue_gym.registration`` and ``import clue_gym`` working.
"""

from __future__ import annotations

from envs.registration import (
    CITY_OF_ID,
    ENERGYPLUS_ENTRY_POINT,
    ENERGYPLUS_IDS,
    ENTRY_POINT,
    ENV_IDS,
    PERIODS,
    RC_ENV_IDS,
    VECTOR_ENTRY_POINT,
    register_envs,
)

__all__ = [
    "CITY_OF_ID",
    "ENERGYPLUS_ENTRY_POINT",
    "ENERGYPLUS_IDS",
    "ENTRY_POINT",
    "ENV_IDS",
    "PERIODS",
    "RC_ENV_IDS",
    "VECTOR_ENTRY_POINT",
    "register_envs",
]
