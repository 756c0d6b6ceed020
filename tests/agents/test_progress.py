"""The build-progress switch the harness sets and the registered factories read."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import pytest

import clue_gym  # noqa: F401 - registers the env ids
from agents.progress import build_progress, showing_build_progress
from clue_gym.agents_registry import make_agent
from clue_gym.harness import evaluate


def test_the_switch_is_off_by_default_and_restored() -> None:
    assert build_progress() is False
    with showing_build_progress(True):
        assert build_progress() is True
        with showing_build_progress(False):
            assert build_progress() is False
        assert build_progress() is True
    assert build_progress() is False


@pytest.mark.parametrize(
    ("name", "target"),
    [
        ("clue", "agents.clue.agent.CLUEAgent.for_env"),
        ("de-mbrl", "agents.de_mbrl.agent.DEMBRLAgent.for_env"),
        ("oracle-mpc", "agents.oracle.OracleMPC.for_env"),
    ],
)
def test_factories_pass_the_switch_to_the_build(monkeypatch, name: str, target: str) -> None:
    seen: list[bool] = []

    def fake(cls: Any, env: Any, config: Any, progress: bool = False) -> str:
        seen.append(progress)
        return "built"

    module, cls_name, attr = target.rsplit(".", 2)
    import importlib

    cls = getattr(importlib.import_module(module), cls_name)
    monkeypatch.setattr(cls, attr, classmethod(fake))
    env = gym.make("CLUE-5Zone-Pittsburgh-v0", period=("01-09", 1))
    make_agent(name, env)
    with showing_build_progress(True):
        make_agent(name, env)
    env.close()
    assert seen == [False, True]


def test_evaluate_shows_the_build_bars_only_with_its_own(monkeypatch) -> None:
    seen: list[bool] = []
    from agents.rule_based import DefaultSchedule

    real = DefaultSchedule.for_env

    def spy(env: Any) -> Any:
        seen.append(build_progress())
        return real(env)

    monkeypatch.setattr(DefaultSchedule, "for_env", staticmethod(spy))
    for progress in (False, True):
        evaluate(
            "default-schedule",
            "CLUE-5Zone-Pittsburgh-v0",
            period=("01-09", 1),
            baseline=False,
            progress=progress,
        )
    assert seen == [False, True]
