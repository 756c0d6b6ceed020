"""The table of agent names: name → factory(env, config), config class and description.

Like Gymnasium's id registry, every agent the CLI and the leaderboard know is one
:func:`register_agent` call at the bottom of this module. A factory builds a ready-to-run agent
for a given env from a frozen config dataclass; heavy agents import their modules inside the
factory and may name their config class as a ``"module:attribute"`` string, so listing the
agents (``clue-gym agents``) imports neither torch nor gpytorch.

Adding an agent::

    @dataclass(frozen=True)
    class MyConfig:
        horizon: int = 12
        \"\"\"Planning horizon in 15-minute steps.\"\"\"

    def _make_mine(env: gym.Env, config: MyConfig) -> Agent:
        from agents.mine import MyAgent
        return MyAgent.for_env(env, config)

    register_agent("mine", _make_mine, MyConfig, "One line for `clue-gym agents`.")
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym

from agents.progress import build_progress
from clue_gym.agent import Agent
from envs.rules import SUMMER_BAND, WINTER_BAND

__all__ = [
    "AgentSpec",
    "NoConfig",
    "UnknownAgentError",
    "agent_names",
    "agent_spec",
    "make_agent",
    "register_agent",
]


class UnknownAgentError(KeyError):
    """An agent name that is not in the registry; the message lists the valid names."""

    def __str__(self) -> str:  # KeyError would print the message with quotes
        return str(self.args[0])


@dataclass(frozen=True)
class NoConfig:
    """The config of an agent that has no options."""


AgentFactory = Callable[[gym.Env, Any], Agent]
"""``factory(env, config) -> agent``: an agent shaped for ``env`` (observation/action dims)."""


@dataclass(frozen=True)
class AgentSpec:
    """One registered agent.

    Attributes:
        name: the registry name, lower-case with dashes (``"default-schedule"``).
        factory: ``factory(env, config) -> agent``.
        config_cls: the agent's frozen config dataclass, or ``"module:attribute"`` naming it.
        description: one line shown by ``clue-gym agents``.
        smoke: config field overrides for a cheap but complete build (tiny data, few samples),
            used by the conformance suite and CLI smoke tests; empty for agents that are
            already cheap.
    """

    name: str
    factory: AgentFactory
    config_cls: type | str
    description: str
    smoke: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    def smoke_config(self) -> Any:
        """The config with :attr:`smoke` applied to the defaults."""
        return self.resolve_config_cls()(**self.smoke)

    def resolve_config_cls(self) -> type:
        """The config dataclass, importing it if it was registered by name."""
        if isinstance(self.config_cls, type):
            return self.config_cls
        module, _, attr = self.config_cls.partition(":")
        return getattr(importlib.import_module(module), attr)

    def make(self, env: gym.Env, config: Any | None = None) -> Agent:
        """Build the agent for ``env``; ``config`` defaults to the config class's defaults."""
        cls = self.resolve_config_cls()
        if config is None:
            config = cls()
        elif not isinstance(config, cls):
            raise TypeError(
                f"agent {self.name!r} takes a {cls.__name__} config, got "
                f"{type(config).__name__}; build it with {cls.__module__}.{cls.__name__}(...)"
            )
        return self.factory(env, config)


_REGISTRY: dict[str, AgentSpec] = {}


def register_agent(
    name: str,
    factory: AgentFactory,
    config_cls: type | str = NoConfig,
    description: str = "",
    smoke: Mapping[str, Any] | None = None,
) -> AgentSpec:
    """Add an agent to the registry.

    Args:
        name: lower-case letters, digits and dashes, unique.
        factory: ``factory(env, config) -> agent``.
        config_cls: a frozen dataclass (every field with a default), or ``"module:attribute"``.
        description: one line for ``clue-gym agents``.
        smoke: config overrides for a cheap build (see :attr:`AgentSpec.smoke`).

    Returns:
        The new spec.
    """
    if name in _REGISTRY:
        raise ValueError(f"agent {name!r} is already registered; pick another name")
    if not name or name != name.lower() or not name.replace("-", "").isalnum():
        raise ValueError(f"agent names are lower-case letters, digits and dashes, got {name!r}")
    if isinstance(config_cls, type) and not dataclasses.is_dataclass(config_cls):
        raise TypeError(f"config_cls of {name!r} must be a dataclass, got {config_cls!r}")
    spec = AgentSpec(name, factory, config_cls, description, dict(smoke or {}))
    _REGISTRY[name] = spec
    return spec


def agent_names() -> tuple[str, ...]:
    """The registered agent names, in registration order."""
    return tuple(_REGISTRY)


def agent_spec(name: str) -> AgentSpec:
    """The spec of a registered agent.

    Raises:
        UnknownAgentError: ``name`` is not registered (the message lists the valid names).
    """
    try:
        return _REGISTRY[name]
    except KeyError:
        raise UnknownAgentError(
            f"unknown agent {name!r}; valid agents: {', '.join(agent_names())} "
            f"(`clue-gym agents` describes them)"
        ) from None


def make_agent(name: str, env: gym.Env, config: Any | None = None) -> Agent:
    """Build the registered agent ``name`` for ``env``.

    Args:
        name: a registered name (see :func:`agent_names`).
        env: the env the agent will act in (fixes observation and action shapes).
        config: an instance of the agent's config class; None uses its defaults.
    """
    return agent_spec(name).make(env, config)


# --------------------------------------------------------------------------- the table


def _rule_based(class_name: str) -> AgentFactory:
    """The factory of a rule-based controller of :mod:`agents.rule_based` (no config)."""

    def make(env: gym.Env, config: NoConfig) -> Agent:
        import agents.rule_based

        return getattr(agents.rule_based, class_name).for_env(env)

    return make


register_agent(
    "default-schedule",
    _rule_based("DefaultSchedule"),
    NoConfig,
    "the building's own thermostat schedule (epJSON Htg/Clg-SetP-Sch), clipped to [15, 30] °C",
)
register_agent(
    "sinergym-rbc",
    _rule_based("SinergymRBC"),
    NoConfig,
    f"Sinergym's RBC5Zone: {SUMMER_BAND[0]:g}/{SUMMER_BAND[1]:g} °C from Jun 1 to Sep 30 "
    f"(Dec 1 to Mar 31 south of the equator), {WINTER_BAND[0]:g}/{WINTER_BAND[1]:g} °C otherwise",
)
register_agent(
    "banded-schedule",
    _rule_based("BandedSchedule"),
    NoConfig,
    "the building's schedule with each occupied zone held inside the comfort band: the "
    "planning agents' fallback on its own",
)


def _make_clue(env: gym.Env, config: Any) -> Agent:
    """CLUE and its two variants: the config class (``CLUEStaticConfig``, ``CLUENoCBConfig``)
    fixes what makes each one."""
    from agents.clue.agent import CLUEAgent

    return CLUEAgent.for_env(env, config, progress=build_progress())


_CLUE_SMOKE = {"days": 2, "finetune_iterations": 5, "samples": 32, "horizon": 4, "inducing": 16}
register_agent(
    "clue",
    _make_clue,
    "agents.clue.agent:CLUEConfig",
    "CLUE: meta-learned GP that learns online, confidence-filtered MPPI, banded fallback",
    smoke=_CLUE_SMOKE,
)
register_agent(
    "clue-static",
    _make_clue,
    "agents.clue.agent:CLUEStaticConfig",
    "CLUE fitted once on its 7 days and never updated (the model the paper starts from)",
    smoke=_CLUE_SMOKE,
)
register_agent(
    "clue-no-cb",
    _make_clue,
    "agents.clue.agent:CLUENoCBConfig",
    "CLUE w/o CB: the same GP and MPPI without the confidence filter and fallback",
    smoke=_CLUE_SMOKE,
)


def _make_de_mbrl(env: gym.Env, config: Any) -> Agent:
    from agents.de_mbrl.agent import DEMBRLAgent

    return DEMBRLAgent.for_env(env, config, progress=build_progress())


def _make_oracle_mpc(env: gym.Env, config: Any) -> Agent:
    from agents.oracle import OracleMPC

    return OracleMPC.for_env(env, config, progress=build_progress())


register_agent(
    "de-mbrl",
    _make_de_mbrl,
    "agents.de_mbrl.agent:DEMBRLConfig",
    "DE-MBRL (MB2C): deep ensemble of 5 MLPs per zone + the same MPPI, no filter (183 days)",
    smoke={"days": 2, "epochs": 2, "hidden": (8,), "samples": 32, "horizon": 4},
)
register_agent(
    "oracle-mpc",
    _make_oracle_mpc,
    "agents.oracle:OracleConfig",
    "UPPER BOUND, not deployable: the same MPPI on the env's exact simulator (reads the env)",
    smoke={"days": 2, "samples": 16, "horizon": 4},
)


def _sb3_factory(algo: str) -> AgentFactory:
    def make(env: gym.Env, config: Any) -> Agent:
        from agents.model_free.factory import make_sb3_agent

        return make_sb3_agent(env, config, algo)

    return make


_SB3_SMOKE = {"steps": 100, "episode_days": 1}
register_agent(
    "ppo",
    _sb3_factory("ppo"),
    "agents.model_free.factory:SB3Config",
    "SB3 PPO (model-free): -O model=PATH from `clue-gym train --algo ppo`, else trained here",
    smoke=_SB3_SMOKE,
)
register_agent(
    "sac",
    _sb3_factory("sac"),
    "agents.model_free.factory:SB3Config",
    "SB3 SAC (model-free): -O model=PATH from `clue-gym train --algo sac`, else trained here",
    smoke=_SB3_SMOKE,
)
register_agent(
    "td3",
    _sb3_factory("td3"),
    "agents.model_free.factory:SB3Config",
    "SB3 TD3 (model-free): -O model=PATH from `clue-gym train --algo td3`, else trained here",
    smoke=_SB3_SMOKE,
)
