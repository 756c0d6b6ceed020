"""The table of contents of the world's environments: every id, registered in one place.

``import envs`` registers them (``import clue_gym`` too: it re-exports this module), and
``gymnasium.make("envs:CLUE-5Zone-Pittsburgh-v0")`` imports ``envs`` for you. Each id has one
``register`` call with string entry points, so registering imports no env class.

The ids stay ``v0`` until the first release; before it, the world fingerprint that every result
carries tells worlds apart. After it, any change to dynamics, observation or reward bumps the
id's version and adds a line to the ``FiveZoneEnv`` docstring's Version History.
"""

from __future__ import annotations

import gymnasium as gym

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

ENTRY_POINT = "envs.five_zone_env:FiveZoneEnv"
VECTOR_ENTRY_POINT = "envs.vector:FiveZoneVectorEnv"
#: The same building simulated by EnergyPlus itself, step by step (the ``energyplus`` extra).
ENERGYPLUS_ENTRY_POINT = "envs.energyplus.env:EnergyPlusFiveZoneEnv"
#: The cities every simulator has an id for.
CITIES: tuple[str, ...] = ("Pittsburgh", "Tucson", "NewYork")
#: Registered id → weather city key: the RC world's ids (``CLUE-5Zone-<City>-v0``) first, then
#: EnergyPlus's (``CLUE-5Zone-<City>-EnergyPlus-v0``).
CITY_OF_ID: dict[str, str] = {
    **{f"CLUE-5Zone-{city}-v0": city for city in CITIES},
    **{f"CLUE-5Zone-{city}-EnergyPlus-v0": city for city in CITIES},
}
ENV_IDS: tuple[str, ...] = tuple(CITY_OF_ID)
#: The EnergyPlus-backed ids (each needs the ``energyplus`` extra to make).
ENERGYPLUS_IDS: tuple[str, ...] = tuple(i for i in ENV_IDS if i.endswith("-EnergyPlus-v0"))
#: The RC world's ids: the benchmark's (its baselines, tuned hyperparameters and leaderboard).
RC_ENV_IDS: tuple[str, ...] = tuple(i for i in ENV_IDS if i not in ENERGYPLUS_IDS)
#: Named periods every id accepts (plus ``(start "MM-DD", days)``).
PERIODS: tuple[str, ...] = ("year", "jan", "jul")


def register_envs() -> None:
    """Register every id (idempotent). Episodes end by the env's own truncation."""
    for env_id, city in CITY_OF_ID.items():
        if env_id not in gym.registry:
            energyplus = env_id in ENERGYPLUS_IDS
            gym.register(
                id=env_id,
                entry_point=ENERGYPLUS_ENTRY_POINT if energyplus else ENTRY_POINT,
                kwargs={"city": city},
                # EnergyPlus runs one building per process: no native vector env
                vector_entry_point=None if energyplus else VECTOR_ENTRY_POINT,
                disable_env_checker=False,
            )
