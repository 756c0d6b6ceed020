"""The model-independent planning agent: one planner for CLUE, DE-MBRL and the oracle."""

from __future__ import annotations

import dataclasses
import inspect
import logging
import re
from pathlib import Path

import numpy as np
import pytest
import torch

import agents
from agents.clue.agent import CLUEAgent, CLUEConfig
from agents.data import collect
from agents.de_mbrl.agent import DEMBRLAgent, DEMBRLConfig
from agents.oracle import OracleConfig, OracleMPC
from agents.planning.agent import PlanningAgent
from agents.planning.mppi import MPPIConfig
from agents.planning.reward import EffortPowerModel

MPPI = {"samples": 32, "horizon": 4}


@pytest.fixture(scope="module")
def data():
    return collect("Pittsburgh", days=2, before="jan", seed=0)


class Flat:
    """T' = T with a chosen σ per zone; records the actions it sees."""

    def __init__(self, sigma: list[float]) -> None:
        self.var = torch.tensor(sigma) ** 2
        self.actions: list[torch.Tensor] = []

    def predict(self, state, action, disturbance, step):
        self.actions.append(action.clone())
        return state.clone(), self.var.expand_as(state).clone()


POWER = EffortPowerModel(np.ones(5), np.ones(5), np.zeros(2))


def test_de_mbrl_is_clue_without_cb_with_another_model(data) -> None:
    clue = CLUEAgent.from_dataset(
        data,
        CLUEConfig(
            days=2,
            finetune_iterations=3,
            inducing=16,
            confidence=False,
            **MPPI,
        ),
    )
    de = DEMBRLAgent.from_dataset(data, DEMBRLConfig(days=2, epochs=2, hidden=(8,), **MPPI))
    assert de.mppi == clue.mppi and de.threshold is None and clue.threshold is None
    # the margin and the fallback are shared defaults, not set here to make them equal
    assert type(de.fallback) is type(clue.fallback)
    assert de.reward.margin == clue.reward.margin == CLUEConfig().comfort_margin
    np.testing.assert_array_equal(de.power.heating, clue.power.heating)  # the same reward
    obs = data.observations[::24]
    clue_actions, de_actions = clue.predict(obs)[0], de.predict(obs)[0]
    assert not np.array_equal(clue_actions, de_actions)
    clue.model, de.model = de.model, clue.model  # swap the models, nothing else
    np.testing.assert_array_equal(clue.predict(obs)[0], de_actions)
    np.testing.assert_array_equal(de.predict(obs)[0], clue_actions)


def test_one_planner_module() -> None:
    for cls in (CLUEAgent, DEMBRLAgent, OracleMPC):
        assert issubclass(cls, PlanningAgent)
        assert cls.predict is PlanningAgent.predict and cls._decide is PlanningAgent._decide
    root = Path(agents.__file__).parent
    users = sorted(
        str(p.relative_to(root)) for p in root.rglob("*.py") if "MPPIPlanner(" in p.read_text()
    )
    assert users == ["planning/agent.py"], users


def test_filtered_zone_falls_back_others_plan(data) -> None:
    model = Flat([0.1, 0.1, 2.0, 0.1, 0.1])
    agent = PlanningAgent(model, POWER, 0.5, MPPIConfig(**MPPI), seed=1)
    obs = data.observations[40]
    action, _ = agent.predict(obs)
    safe = agent.fallback.predict(obs)[0]
    assert agent.last_decision["fallback_zones"] == 1
    assert action[2] == safe[2] and action[7] == safe[7]
    assert agent.last_decision["threshold"] == 0.5
    free = PlanningAgent(model, POWER, None, MPPIConfig(**MPPI), seed=1)
    free.predict(obs)
    assert not free.last_decision["fallback"]


def test_shared_setpoints_expand_to_every_zone(data) -> None:
    model = Flat([0.1] * 5)
    agent = PlanningAgent(model, POWER, None, MPPIConfig(**MPPI), shared_setpoints=True)
    action, state = agent.predict(data.observations[40])
    assert action.shape == (2,) and state[0].shape == (1, MPPI["horizon"], 2)
    seen = model.actions[0]
    assert seen.shape == (MPPI["samples"], 10)
    assert torch.equal(seen[:, :5], seen[:, :1].expand(-1, 5))


def test_decisions_are_seeded_by_seed_and_observation(data) -> None:
    obs = data.observations[40:43]

    def make(seed: int) -> PlanningAgent:
        return PlanningAgent(Flat([0.1] * 5), POWER, None, MPPIConfig(**MPPI), seed=seed)

    first, again, other = make(0).predict(obs)[0], make(0).predict(obs)[0], make(1).predict(obs)[0]
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)
    assert "seed" in inspect.signature(PlanningAgent).parameters


def test_a_failing_model_gives_the_fallback(data) -> None:
    class Broken:
        def predict(self, *args):
            raise RuntimeError("boom")

    agent = PlanningAgent(Broken(), POWER, None, MPPIConfig(**MPPI))
    obs = data.observations[40]
    np.testing.assert_array_equal(agent.predict(obs)[0], agent.fallback.predict(obs)[0])
    assert agent.last_decision["fallback"]
    assert dataclasses.is_dataclass(agent.mppi)


def test_a_planning_error_is_reported_not_a_quiet_fallback(data, caplog) -> None:
    """A broken model acts safely, but the decision says "error", the agent counts it, and the
    first traceback is logged (once: a broken model fails on every step)."""

    class Broken:
        def predict(self, *args):
            raise RuntimeError("boom: a deliberately broken model")

    agent = PlanningAgent(Broken(), POWER, None, MPPIConfig(**MPPI))
    with caplog.at_level(logging.ERROR, logger="agents.planning.agent"):
        for obs in data.observations[40:43]:
            agent.predict(obs)
    assert agent.last_decision["fallback_reason"] == "error"
    assert agent.last_decision["planning_errors"] == agent.planning_errors == 3
    errors = [r for r in caplog.records if r.levelno == logging.ERROR]
    assert len(errors) == 1, "the traceback is logged once, later failures are counted"
    assert errors[0].exc_info is not None and "boom" in str(errors[0].exc_info[1])
    assert "fallback_reason='error'" in errors[0].getMessage()


def test_fallback_reasons_name_the_cause(data) -> None:
    obs = data.observations[40]
    planned = PlanningAgent(Flat([0.1] * 5), POWER, None, MPPIConfig(**MPPI))
    planned.predict(obs)
    assert planned.last_decision["fallback_reason"] == "none"
    filtered = PlanningAgent(Flat([0.1, 0.1, 9.0, 0.1, 0.1]), POWER, 0.5, MPPIConfig(**MPPI))
    filtered.predict(obs)
    assert filtered.last_decision["fallback_reason"] == "filter"
    bad = obs.copy()
    bad[planned.layout.index("zone_temperature_2")] = np.nan
    planned.predict(np.stack([obs, bad]))  # a batch reports its most severe row
    assert planned.last_decision["fallback_reason"] == "sensor"
    bad[planned.layout.index("wind_speed")] = np.nan
    planned.predict(np.stack([obs, bad]))
    assert planned.last_decision["fallback_reason"] == "observation"
    assert planned.planning_errors == 0


@pytest.mark.parametrize("reading", [np.nan, 95.0, -80.0])
def test_a_bad_zone_reading_sends_only_its_zone_to_the_fallback(data, reading) -> None:
    obs = data.observations[40].copy()
    agent = PlanningAgent(Flat([0.1] * 5), POWER, None, MPPIConfig(**MPPI))
    obs[agent.layout.index("zone_temperature_2")] = reading
    action = agent.predict(obs)[0]
    safe = agent.fallback.predict(obs)[0]
    assert action[1] == safe[1] and action[6] == safe[6], "zone 2 acts with the fallback"
    others = [z for z in range(5) if z != 1]
    planned = np.concatenate([action[others], action[[z + 5 for z in others]]])
    scheduled = np.concatenate([safe[others], safe[[z + 5 for z in others]]])
    assert not np.array_equal(planned, scheduled), "the other zones plan"
    assert agent.last_decision["fallback_reason"] == "sensor"
    assert agent.last_decision["fallback_zones"] == 1


def test_a_bad_shared_reading_or_a_shared_action_falls_back_whole(data) -> None:
    obs = data.observations[40].copy()
    agent = PlanningAgent(Flat([0.1] * 5), POWER, None, MPPIConfig(**MPPI))
    weather = obs.copy()
    weather[agent.layout.index("outdoor_temperature")] = np.nan
    np.testing.assert_array_equal(agent.predict(weather)[0], agent.fallback.predict(weather)[0])
    assert agent.last_decision["fallback_reason"] == "observation"
    assert agent.last_decision["fallback_zones"] == 5
    shared = PlanningAgent(Flat([0.1] * 5), POWER, None, MPPIConfig(**MPPI), shared_setpoints=True)
    obs[shared.layout.index("zone_temperature_4")] = np.nan
    expected = shared.fallback.predict(obs)[0]
    np.testing.assert_array_equal(shared.predict(obs)[0], expected)
    assert shared.last_decision["fallback_reason"] == "sensor"


BAD_PLANNER_OPTIONS = [
    ({"samples": -5}, "samples and horizon must be >= 1"),
    ({"horizon": 0}, "samples and horizon must be >= 1"),
    ({"temperature": 0.0}, "temperature and noise_std must be > 0"),
    ({"noise_std": -1.0}, "temperature and noise_std must be > 0"),
    ({"gamma": 1.5}, "gamma must be in (0, 1]"),
    ({"uncertainty_weight": -1.0}, "uncertainty_weight must be >= 0"),
    ({"comfort_margin": 2.0}, "comfort_margin must be in [0, 1)"),
    ({"fallback": "off"}, "fallback must be one of"),
]


@pytest.mark.parametrize(("options", "message"), BAD_PLANNER_OPTIONS)
@pytest.mark.parametrize("config", [CLUEConfig, DEMBRLConfig, OracleConfig])
def test_bad_planner_options_fail_when_the_config_is_made(config, options, message) -> None:
    # the config, not the planner built after minutes of data collection, refuses them
    with pytest.raises(ValueError, match=re.escape(message)):
        config(**options)


@pytest.mark.parametrize(
    ("config", "options", "message"),
    [
        (CLUEConfig, {"inducing": 0}, "inducing must be >= 1"),
        (CLUEConfig, {"finetune_iterations": -1}, "finetune_iterations"),
        (CLUEConfig, {"learning_rate": 0.0}, "learning_rate must be > 0"),
        (DEMBRLConfig, {"hidden": ()}, "hidden must hold layer widths"),
        (DEMBRLConfig, {"epochs": 0}, "epochs and batch_size must be >= 1"),
        (DEMBRLConfig, {"weight_decay": -1.0}, "weight_decay >= 0"),
    ],
)
def test_bad_model_options_fail_when_the_config_is_made(config, options, message) -> None:
    with pytest.raises(ValueError, match=re.escape(message)):
        config(**options)
