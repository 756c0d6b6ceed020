"""envs — the world: the five-zone building as an RC network on real TMY weather.

Public names: :class:`FiveZoneEnv`, the observation/action layout (:func:`observation_layout`,
:data:`ZONE_NAMES`, :func:`action_names`), the building metadata (:func:`load_building`), the
building's own thermostat schedule (:func:`default_setpoints`) and the weather cities.
``envs`` imports neither ``agents`` nor ``clue_gym``; ``import clue_gym`` registers the ids.
"""

from envs.building import Building, load_building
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
from envs.schedules import default_setpoints
from envs.weather import CITIES, REFERENCE_CITIES, TARGET_CITIES

__all__ = [
    "CITIES", "DEFAULT_FORECAST_STEPS", "FORECAST_VARIABLES", "N_ZONES", "REFERENCE_CITIES",
    "SETPOINT_HIGH", "SETPOINT_LOW", "TARGET_CITIES", "ZONE_NAMES", "Building", "FiveZoneEnv",
    "ObservationLayout", "action_names", "default_setpoints", "join_action", "load_building",
    "observation_layout", "parse_period", "split_action",
]
