"""Model-free baselines: SB3 PPO, SAC and TD3 trained on the five-zone envs, same agent contract.

``train(TrainConfig(...))`` trains with normalised observations, [-1, 1] actions, random
starting days and a held-out evaluation (:mod:`agents.model_free.train`); ``SB3Agent.load(path)``
gives back an agent whose ``predict(raw_observation)`` answers in °C setpoints
(:mod:`agents.model_free.agent`). Hyperparameters are YAML data per algorithm and env id
(:mod:`agents.model_free.hyperparams`). ``python -m agents.model_free.bench`` prints training
steps per second.
"""

from agents.model_free.agent import AgentFileError, PickleRefusedError, SB3Agent, SB3AgentInfo
from agents.model_free.factory import SB3Config, make_sb3_agent
from agents.model_free.hyperparams import (
    ALGOS,
    HyperparamsError,
    PPOHyperparams,
    SACHyperparams,
    TD3Hyperparams,
    load_hyperparams,
)
from agents.model_free.normalization import ObsNormalizer
from agents.model_free.train import TrainConfig, TrainResult, train

__all__ = [
    "ALGOS",
    "AgentFileError",
    "HyperparamsError",
    "ObsNormalizer",
    "PPOHyperparams",
    "PickleRefusedError",
    "SACHyperparams",
    "SB3Agent",
    "SB3AgentInfo",
    "SB3Config",
    "TD3Hyperparams",
    "TrainConfig",
    "TrainResult",
    "load_hyperparams",
    "make_sb3_agent",
    "train",
]
