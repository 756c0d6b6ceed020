"""Tiny trainings shared by the model-free tests (one per algorithm per session)."""

from __future__ import annotations

import functools
import tempfile
from collections.abc import Callable
from pathlib import Path

import pytest
import torch

import clue_gym  # noqa: F401  (registers the env ids)
from agents.model_free import TrainConfig, TrainResult, train
from agents.model_free.hyperparams import hyperparams_file

ENV_ID = "CLUE-5Zone-Pittsburgh-v0"
DAY = ("01-12", 1)  # a Saturday: occupied morning, setback afternoon
TINY = {
    "steps": 400,
    "episode_days": 1,
    "eval_freq": 200,
    "eval_period": "02-01:1",
    "progress": False,
}


# SAC and TD3 update once per step after learning_starts (capped at half the budget: 200 updates
# here); with the shipped minibatch of 256 those updates are most of a tiny training's ~5 s. The
# tiny trainings use the shipped file with a minibatch of 64 (~2.5 s); the shipped values
# themselves are checked by test_model_free_hyperparams.py.
SMALL_BATCH = 64
_FILES = tempfile.TemporaryDirectory(prefix="tiny-hyperparams-")


@functools.cache
def _small_batch_file(algo: str) -> str | None:
    """The shipped hyperparameter file of ``algo`` with ``batch_size: 64`` (None for PPO, whose
    rollout and minibatch are already scaled to the budget)."""
    text = hyperparams_file(algo).read_text()
    if algo == "ppo":
        return None
    shipped = "  batch_size: 256\n"
    assert text.count(shipped) == 1, f"{algo}.yaml: expected one {shipped.strip()!r}"
    path = Path(_FILES.name) / f"{algo}.yaml"
    path.write_text(text.replace(shipped, f"  batch_size: {SMALL_BATCH}\n"))
    return str(path)


def tiny_config(algo: str, **overrides) -> TrainConfig:
    """A few-hundred-step training of ``algo`` with two held-out evaluations."""
    hyperparams = {"hyperparams": _small_batch_file(algo)}
    return TrainConfig(algo=algo, env=ENV_ID, **{**TINY, **hyperparams, **overrides})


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
