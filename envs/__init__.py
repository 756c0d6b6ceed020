"""envs — the world: the five-zone building as an RC network on real TMY weather.

Public names: :class:`FiveZoneEnv` (:func:`unwrap_five_zone` finds it inside its wrappers), the
observation/action layout (:func:`observation_layout`, :data:`ZONE_NAMES`, :func:`action_names`),
the building metadata (:func:`load_building`), the building's own thermostat schedule
(:func:`default_setpoints`), the weather cities, the reward's published comfort band
(:func:`comfort_band`, :mod:`envs.reward`), reference-building variants for meta-learning
(:func:`building_variant`) and sensor faults (:class:`SensorFault` descriptions applied by the
:class:`SensorFaults` wrapper, :mod:`envs.faults`).

``import envs`` registers the ids ``CLUE-5Zone-<City>-v0`` (:mod:`envs.registration`, the table of
contents: :data:`ENV_IDS`, :data:`CITY_OF_ID`). ``envs`` imports none of ``agents``,
``clue_gym`` and ``leaderboard`` (``tests/test_layering.py``).
"""

from envs.building import DEFAULT_BUILDING, Building, load_building
from envs.faults import (
    ACTUATOR_FAULT_KINDS,
    FAULT_KINDS,
    FAULT_SENSORS,
    ActuatorFault,
    ActuatorFaults,
    SensorFault,
    SensorFaults,
)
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
from envs.registration import (
    CITY_OF_ID,
    ENERGYPLUS_IDS,
    ENV_IDS,
    PERIODS,
    RC_ENV_IDS,
    register_envs,
)
from envs.reward import comfort_band
from envs.schedules import default_setpoints
from envs.unwrap import unwrap_five_zone
from envs.variants import building_variant
from envs.weather import CITIES, REFERENCE_CITIES, TARGET_CITIES

register_envs()

__all__ = [
    "CITIES",
    "CITY_OF_ID",
    "DEFAULT_BUILDING",
    "DEFAULT_FORECAST_STEPS",
    "ENERGYPLUS_IDS",
    "ENV_IDS",
    "ACTUATOR_FAULT_KINDS",
    "FAULT_KINDS",
    "FAULT_SENSORS",
    "FORECAST_VARIABLES",
    "N_ZONES",
    "PERIODS",
    "RC_ENV_IDS",
    "REFERENCE_CITIES",
    "SETPOINT_HIGH",
    "SETPOINT_LOW",
    "TARGET_CITIES",
    "ZONE_NAMES",
    "Building",
    "FiveZoneEnv",
    "ObservationLayout",
    "ActuatorFault",
    "ActuatorFaults",
    "SensorFault",
    "SensorFaults",
    "WorldFingerprint",
    "action_names",
    "building_variant",
    "comfort_band",
    "default_setpoints",
    "join_action",
    "load_building",
    "observation_layout",
    "parse_period",
    "register_envs",
    "split_action",
    "unwrap_five_zone",
    "world_fingerprint",
]
