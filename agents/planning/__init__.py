"""The MPPI planner shared by every model-based agent, and its planning reward."""

from agents.planning.mppi import DynamicsModel, MPPIConfig, MPPIPlanner, Plan
from agents.planning.reward import DeadbandPowerModel, EffortPowerModel, PlanningReward

__all__ = [
    "DeadbandPowerModel",
    "DynamicsModel",
    "EffortPowerModel",
    "MPPIConfig",
    "MPPIPlanner",
    "Plan",
    "PlanningReward",
]
