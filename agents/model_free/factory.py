"""The registry's side of the model-free agents: a config and ``make_sb3_agent(env, config)``.

``clue-gym evaluate --agent sac -O model=models/CLUE-5Zone-Pittsburgh-v0__sac__0/agent.zip``
loads a trained agent (and checks it fits the env); without ``model`` the agent is trained
first, in memory, on the env's id and options for ``steps`` steps with the shipped
hyperparameters and no periodic evaluation. Training never sees the evaluated period's
settings (episodes start on random days of the year), so an agent trained for the same id,
options, algorithm and config is reused within the process (the leaderboard evaluates one
agent on several periods).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

from agents.model_free.agent import SB3Agent

__all__ = ["SB3Config", "make_sb3_agent"]

_CACHE: OrderedDict[tuple, bytes] = OrderedDict()
_CACHE_SIZE = 8


@dataclass(frozen=True)
class SB3Config:
    """Options of the registered ``ppo``, ``sac`` and ``td3`` agents."""

    model: str | None = None
    """Agent file written by `clue-gym train` (agent.zip, or its run folder); without one the
    agent is trained on the env first, for `steps` steps."""
    steps: int = 20_000
    """Training budget in env steps when no model is given (on one shared CPU core: PPO about
    20 s, SAC/TD3 about 10 min)."""
    seed: int = 0
    """Seed of that training."""
    episode_days: int = 7
    """Days per training episode of that training."""

    def __post_init__(self) -> None:
        if self.steps < 1 or self.episode_days < 1:
            raise ValueError(
                f"steps and episode_days must be >= 1, got {self.steps}, {self.episode_days}"
            )


def make_sb3_agent(env: Any, config: SB3Config, algo: str) -> SB3Agent:
    """The ``algo`` agent for ``env``: loaded from ``config.model`` or trained on its id.

    Raises:
        FileNotFoundError, AgentFileError: a bad ``model`` file.
        ValueError: the file holds another algorithm, or its spaces do not fit ``env``; or
            ``env`` was not made by ``gymnasium.make`` (no id to train on).
    """
    if config.model is not None:
        agent = SB3Agent.load(config.model)
        if agent.info.algo != algo:
            raise ValueError(
                f"{config.model} holds a {agent.info.algo} agent; evaluate it "
                f"with --agent {agent.info.algo}"
            )
    else:
        agent = _trained(env, config, algo)
    agent.check_env(env)
    return agent


def _trained(env: Any, config: SB3Config, algo: str) -> SB3Agent:
    from agents.model_free.train import TrainConfig, train

    spec = getattr(env, "spec", None)
    if spec is None or spec.id is None:
        raise ValueError(
            f"training an {algo} agent needs an env made by gymnasium.make(id, "
            f"...) to know its id; got {type(env).__name__}: make it with "
            f"gymnasium.make, or pass -O model=PATH of a trained agent"
        )
    kwargs = {
        k: v for k, v in (spec.kwargs or {}).items() if k not in ("city", "period", "render_mode")
    }
    key = (spec.id, algo, config, tuple(sorted((k, repr(v)) for k, v in kwargs.items())))
    if key not in _CACHE:
        run = TrainConfig(
            algo=algo,
            env=spec.id,
            steps=config.steps,
            seed=config.seed,
            episode_days=config.episode_days,
            eval_freq=0,
            progress=False,
        )
        _CACHE[key] = train(run, kwargs).agent.to_bytes()
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    return SB3Agent.from_bytes(_CACHE[key], name=f"the {algo} agent trained for {spec.id}")
