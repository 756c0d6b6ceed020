"""The checks that replaced unchecked attribute access when the agents were made mypy-clean:
each wrong input is one clear typed error."""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import pytest
import torch

from agents.clue.gp import KernelHyperparameters
from agents.model_free.callbacks import LearningCurve, RecordEval
from agents.model_free.factory import SB3Config, make_sb3_agent
from agents.model_free.wrappers import UnitAction
from agents.oracle import _NoStandingModel
from clue_gym.config_args import add_dataclass_arguments


class DiscreteEnv(gym.Env):
    observation_space = gym.spaces.Box(-1.0, 1.0, (3,))
    action_space = gym.spaces.Discrete(2)


def test_unit_action_needs_a_box() -> None:
    with pytest.raises(TypeError, match="UnitAction expects a Box action space, got Discrete"):
        UnitAction(DiscreteEnv())


def test_unknown_algorithm_is_a_value_error() -> None:
    env = gym.make("CLUE-5Zone-Pittsburgh-v0", period=("01-12", 1))
    with pytest.raises(ValueError, match="unknown algorithm 'a2c'; choose one of ppo, sac, td3"):
        make_sb3_agent(env, SB3Config(steps=8), "a2c")


def test_mse_loss_needs_a_holdout_mask() -> None:
    hyper = KernelHyperparameters()
    x, y = torch.zeros(5, 4, 4, dtype=torch.float64), torch.zeros(5, 4, dtype=torch.float64)
    with pytest.raises(ValueError, match="loss='mse' needs a holdout mask"):
        hyper(x, y, None, "mse")


def test_record_eval_outside_an_eval_callback() -> None:
    record = RecordEval(LearningCurve(), stats=None, steps=96)
    with pytest.raises(TypeError, match="pass it as EvalCallback\\(callback_after_eval=...\\)"):
        record._on_step()


def test_the_oracle_has_no_standing_model() -> None:
    zeros = torch.zeros(2, 10)
    with pytest.raises(RuntimeError, match="agent.decision_model\\(observation\\)"):
        _NoStandingModel().predict(zeros, zeros, torch.zeros(3), 0)


def test_config_field_without_a_default() -> None:
    import argparse

    @dataclass(frozen=True)
    class NoDefault:
        horizon: int

    with pytest.raises(TypeError, match="NoDefault.horizon has no default"):
        add_dataclass_arguments(argparse.ArgumentParser(), NoDefault)
