"""DE-MBRL: a deep ensemble dynamics model (MB²C) planned with the shared MPPI planner."""

from agents.de_mbrl.agent import DEMBRLAgent, DEMBRLConfig, fit_ensemble
from agents.de_mbrl.ensemble import DeepEnsemble, EnsembleDynamics, TrainingConfig

__all__ = [
    "DEMBRLAgent",
    "DEMBRLConfig",
    "DeepEnsemble",
    "EnsembleDynamics",
    "TrainingConfig",
    "fit_ensemble",
]
