"""The registry's side of the model-free agents: a config and ``make_sb3_agent(env, config)``.

``clue-gym evaluate --agent sac -O model=models/CLUE-5Zone-Pittsburgh-v0__sac__0/policy.npz``
loads a trained agent (and checks it fits the env); ``-O model=pretrained:NAME`` loads the policy
file ``NAME.npz`` shipped in ``agents/model_free/pretrained/`` (its ``PROVENANCE.md`` says how
each was trained and exported); without ``model`` the agent is trained first, in memory, on the
env's id and options for ``steps`` steps with the shipped hyperparameters and no periodic
evaluation. Training never sees the evaluated period's settings (episodes start on random days
of the year), so an agent trained for the same id, options, algorithm and config is reused
within the process (the leaderboard evaluates one agent on several periods).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

from agents.model_free.agent import SB3Agent
from agents.model_free.hyperparams import ALGOS, Algo
from agents.progress import build_progress

__all__ = ["PRETRAINED_DIR", "SB3Config", "make_sb3_agent", "model_path", "pretrained_names"]

PRETRAINED_DIR = Path(__file__).with_name("pretrained")
"""The shipped policy files, ``NAME.npz`` (package data)."""
PRETRAINED = "pretrained:"

_CACHE: OrderedDict[tuple, bytes] = OrderedDict()
_CACHE_SIZE = 8


@dataclass(frozen=True)
class SB3Config:
    """Options of the registered ``ppo``, ``sac`` and ``td3`` agents."""

    model: str | None = None
    """A policy file (NAME.npz: the policy.npz `clue-gym train` writes, or one from `python -m
    agents.model_free.policy_file`), a run folder of `clue-gym train` (its policy.npz), an agent
    file (agent.zip; only with ``allow_pickle``), or pretrained:NAME for the policy file NAME.npz
    shipped in agents/model_free/pretrained/; without one the agent is trained on the env first,
    for `steps` steps."""
    steps: int = 20_000
    """Training budget in env steps when no model is given (on one shared CPU core: PPO about
    20 s, SAC/TD3 about 10 min)."""
    seed: int = 0
    """Seed of that training."""
    allow_pickle: bool = False
    """Load an agent file (agent.zip) although the cloudpickled objects in its model run code
    as they load: only for files you trust. Policy files (.npz, pretrained:NAME) never need
    it."""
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
        FileNotFoundError, AgentFileError: a bad ``model`` file, an agent file without
            ``allow_pickle``, or no shipped file of a ``pretrained:NAME`` (the message lists
            the shipped names).
        ValueError: the file holds another algorithm, or its spaces do not fit ``env``; or
            ``env`` was not made by ``gymnasium.make`` (no id to train on).
    """
    if config.model is not None:
        agent = SB3Agent.load(model_path(config.model), allow_pickle=config.allow_pickle)
        if agent.info.algo != algo:
            raise ValueError(
                f"{config.model} holds a {agent.info.algo} agent; evaluate it "
                f"with --agent {agent.info.algo}"
            )
    else:
        agent = _trained(env, config, algo)
    agent.check_env(env)
    return agent


def pretrained_names() -> list[str]:
    """The ``NAME`` of every shipped policy file (``model=pretrained:NAME``), sorted."""
    return sorted(file.stem for file in PRETRAINED_DIR.glob("*.npz"))


def model_path(model: str) -> Path:
    """The file a ``model`` option names: ``pretrained:NAME`` → the shipped ``NAME.npz``, any
    other value the path itself.

    Raises:
        FileNotFoundError: no shipped file ``NAME.npz`` (the message lists the shipped names).
    """
    if not model.startswith(PRETRAINED):
        return Path(model)
    name = model.removeprefix(PRETRAINED)
    file = PRETRAINED_DIR / f"{name}.npz"
    if Path(name).name != name or name in ("", ".", "..") or not file.is_file():
        shipped = ", ".join(f"{PRETRAINED}{n}" for n in pretrained_names()) or "none yet"
        raise FileNotFoundError(
            f"no pretrained agent {name!r} in {PRETRAINED_DIR}; shipped: {shipped}. Pass one "
            f"of those, or model=PATH of an agent file (agent.zip) or policy file (.npz)"
        )
    return file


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
    if algo not in ALGOS:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {', '.join(ALGOS)}")
    key = (spec.id, algo, config, tuple(sorted((k, repr(v)) for k, v in kwargs.items())))
    if key not in _CACHE:
        run = TrainConfig(
            algo=cast(Algo, algo),  # one of ALGOS, checked above
            env=spec.id,
            steps=config.steps,
            seed=config.seed,
            episode_days=config.episode_days,
            eval_freq=0,
            progress=build_progress(),
        )
        _CACHE[key] = train(run, kwargs).agent.to_bytes()
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    # trained in this process: its own pickles, safe to read back
    return SB3Agent.from_bytes(
        _CACHE[key], name=f"the {algo} agent trained for {spec.id}", allow_pickle=True
    )
