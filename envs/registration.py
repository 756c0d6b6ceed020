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
    "ENTRY_POINT",
    "ENV_IDS",
    "PERIODS",
    "VECTOR_ENTRY_POINT",
    "register_envs",
]

ENTRY_POINT = "envs.five_zone_env:FiveZoneEnv"
VECTOR_ENTRY_POINT = "envs.vector:FiveZoneVectorEnv"
#: Registered id → weather city key.
CITY_OF_ID: dict[str, str] = {
    "CLUE-5Zone-Pittsburgh-v0": "Pittsburgh",
    "CLUE-5Zone-Tucson-v0": "Tucson",
    "CLUE-5Zone-NewYork-v0": "NewYork",
}
ENV_IDS: tuple[str, ...] = tuple(CITY_OF_ID)
#: Named periods every id accepts (plus ``(start "MM-DD", days)``).
PERIODS: tuple[str, ...] = ("year", "jan", "jul")


def register_envs() -> None:
    """Register every id (idempotent). Episodes end by the env's own truncation."""
    for env_id, city in CITY_OF_ID.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point=ENTRY_POINT,
                kwargs={"city": city},
                vector_entry_point=VECTOR_ENTRY_POINT,
                disable_env_checker=False,
            )
