"""EnergyPlus runs of the five-zone building (optional: the ``energyplus`` extra).

The environment itself never needs EnergyPlus; this package replays setpoints in the original
``5ZoneAutoDXVAV`` EnergyPlus model, for comparison with the RC model.
"""

from envs.energyplus.runner import (
    BUILDING_EPJSON,
    N_STEPS,
    EnergyPlusError,
    SetpointSchedule,
    energyplus_available,
    energyplus_version,
    find_epw,
    run_energyplus,
)

__all__ = [
    "BUILDING_EPJSON",
    "N_STEPS",
    "EnergyPlusError",
    "SetpointSchedule",
    "energyplus_available",
    "energyplus_version",
    "find_epw",
    "run_energyplus",
]
