"""Tiny trainings shared by the model-free tests (one per algorithm per session)."""

from __future__ import annotations

import functools
from collections.abc import Callable

import pytest
import torch

import clue_gym  # noqa: F401  (registers the env ids)
from agents.model_free import TrainConfig, TrainResult, train

ENV_ID = "CLUE-5Zone-Pittsburgh-v0"
DAY = ("01-12", 1)  # a Saturday: occupied morning, setback afternoon
TINY = {
    "steps": 400,
    "episode_days": 1,
    "eval_freq": 200,
    "eval_period": "02-01:1",
    "progress": False,
}


def tiny_config(algo: str, **overrides) -> TrainConfig:
    """A few-hundred-step training of ``algo`` with two held-out evaluations."""
    return TrainConfig(algo=algo, env=ENV_ID, **{**TINY, **overrides})


@pytest.fixture(scope="session", autouse=True)
def one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="session")
def tiny() -> Callable[..., TrainConfig]:
    """:func:`tiny_config`, for tests (conftest modules are not imported by name)."""
    return tiny_config


@pytest.fixture(scope="session")
def trained() -> Callable[[str], TrainResult]:
    """``trained(algo)``: the :class:`TrainResult` of :func:`tiny_config`, once per session."""
    return functools.cache(lambda algo: train(tiny_config(algo)))
