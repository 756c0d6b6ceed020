"""The agent registry: lookup, errors that list the valid names, plug-in of new agents."""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import pytest

import clue_gym  # noqa: F401
from agents import DefaultSchedule, SinergymRBC
from clue_gym import agents_registry as registry
from clue_gym.agents_registry import agent_spec
from clue_gym.config_args import parse_options

README = Path(__file__).resolve().parents[2] / "README.md"


@dataclass(frozen=True)
class DemoConfig:
    shared: bool = False
    """Emit shared setpoints."""
    forecast_steps: int = 20
    """Forecast length F."""


@pytest.fixture
def demo_registered():
    spec = registry.register_agent(
        "demo-agent",
        lambda env, config: SinergymRBC(config.forecast_steps, config.shared),
        DemoConfig,
        "a test agent",
    )
    yield spec
    registry._REGISTRY.pop("demo-agent")


def test_builtin_agents() -> None:
    assert registry.agent_names()[:2] == ("default-schedule", "sinergym-rbc")
    env = gym.make("CLUE-5Zone-Tucson-v0", period=("01-09", 1), shared_setpoints=True)
    agent = registry.make_agent("default-schedule", env)
    assert isinstance(agent, DefaultSchedule) and agent.shared_setpoints
    env.close()


def test_unknown_agent_lists_valid_names() -> None:
    with pytest.raises(registry.UnknownAgentError) as info:
        registry.agent_spec("clue-v9")
    assert "valid agents: default-schedule, sinergym-rbc" in str(info.value)
    assert "clue-gym agents" in str(info.value)


def test_plug_in(demo_registered) -> None:
    assert "demo-agent" in registry.agent_names()
    config = parse_options(DemoConfig, ["shared=true", "forecast-steps=4"])
    agent = demo_registered.make(None, config)
    assert agent.shared_setpoints and agent.forecast_steps == 4
    assert demo_registered.make(None).forecast_steps == 20  # the config's defaults
    with pytest.raises(TypeError, match="takes a DemoConfig config"):
        demo_registered.make(None, registry.NoConfig())


def test_config_class_by_name_resolves_lazily() -> None:
    spec = registry.AgentSpec("lazy", lambda env, config: None, "clue_gym.agent:Agent", "")
    from clue_gym.agent import Agent

    assert spec.resolve_config_cls() is Agent


def test_registration_errors() -> None:
    with pytest.raises(ValueError, match="already registered"):
        registry.register_agent("sinergym-rbc", lambda env, config: None)
    with pytest.raises(ValueError, match="lower-case"):
        registry.register_agent("My_Agent", lambda env, config: None)
    with pytest.raises(TypeError, match="dataclass"):
        registry.register_agent("not-a-dataclass", lambda env, config: None, dict)


def test_parse_options_errors() -> None:
    with pytest.raises(ValueError, match="valid: shared, forecast_steps"):
        parse_options(DemoConfig, ["horizon=3"])
    with pytest.raises(ValueError, match="takes a int"):
        parse_options(DemoConfig, ["forecast_steps=many"])
    with pytest.raises(ValueError, match="KEY=VALUE"):
        parse_options(DemoConfig, ["shared"])


def test_readme_agents_table_matches_registry() -> None:
    text = README.read_text()
    assert "<!-- agents-table -->" in text, "README.md lost its <!-- agents-table --> marker"
    table = text.split("<!-- agents-table -->", 1)[1].strip().split("\n\n", 1)[0]
    names = re.findall(r"^\| `([a-z0-9-]+)` \|", table, flags=re.M)
    assert names == list(registry.agent_names()), (
        "README's agents table must list the registered agents in registration order; "
        "update it from `clue-gym agents`"
    )


@pytest.mark.parametrize(
    ("agent", "field"), [("clue-static", "online"), ("clue-no-cb", "confidence")]
)
def test_a_variant_states_what_defines_it_and_refuses_the_opposite(agent: str, field: str) -> None:
    """clue-static's config says online=False (its results record what ran), and asking it
    for online=True is an error naming the agent that does that, not a silent override."""
    from leaderboard.jobs import settings_mismatch
    from leaderboard.suite import Job

    cls = agent_spec(agent).resolve_config_cls()
    assert getattr(cls(), field) is False and field in cls.FIXED
    with pytest.raises(ValueError, match="is the agent clue"):
        cls(**{field: True})
    job = Job("episode", agent, "CLUE-5Zone-Pittsburgh-v0", "jan", 0, ())
    config = dataclasses.asdict(job.config())
    record = {"config": {"agent_config": {**config, field: True}}}  # written before the fix
    assert settings_mismatch(record, job) is None


def test_agents_lists_inherited_option_docs_and_not_fixed_fields(capsys) -> None:
    from clue_gym.cli import main

    assert main(["agents"]) == 0
    out = capsys.readouterr().out
    static = out[out.index("\nclue-static\n") : out.index("\nclue-no-cb\n")]
    assert "-O samples=...  K, MPPI samples." in static and "-O online=" not in static
