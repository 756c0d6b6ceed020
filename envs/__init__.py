"""envs — the world: the five-zone building as an RC network on real TMY weather.

Public names: :class:`FiveZoneEnv`, the observation/action layout (:func:`observation_layout`,
:data:`ZONE_NAMES`, :func:`action_names`), the building metadata (:func:`load_building`), the
building's own thermostat schedule (:func:`default_setpoints`), the weather cities, the reward's
published comfort band (:func:`comfort_band`, :mod:`envs.reward`) and reference-building variants
for meta-learning (:func:`building_variant`).
``envs`` imports neither ``agents`` nor ``clue_gym``; ``import clue_gym`` registers the ids.
"""

from envs.building import Building, load_building
from envs.fingerprint import WorldFingerprint, world_fingerprint
from envs.five_zone_env import FiveZoneEnv, parse_period
from envs.layout import (
    DEFAULT_FORECAST_STEPS,
    FORECAST_VARIABLES,
    N_ZONES,
    SETPOINT_HIGH,
    SETPOINT_LOW,
    ZONE_NAMES,
    ObservationLayout,
    action_names,
    join_action,
    observation_layout,
    split_action,
)
from envs.reward import comfort_band
from envs.schedules import default_setpoints
from envs.variants import building_variant
from envs.weather import CITIES, REFERENCE_CITIES, TARGET_CITIES

__all__ = [
    "CITIES",
    "DEFAULT_FORECAST_STEPS",
    "FORECAST_VARIABLES",
    "N_ZONES",
    "REFERENCE_CITIES",
    "SETPOINT_HIGH",
    "SETPOINT_LOW",
    "TARGET_CITIES",
    "ZONE_NAMES",
    "Building",
    "FiveZoneEnv",
    "ObservationLayout",
    "WorldFingerprint",
    "action_names",
    "building_variant",
    "comfort_band",
    "default_setpoints",
    "join_action",
    "load_building",
    "observation_layout",
    "parse_period",
    "split_action",
    "world_fingerprint",
]
