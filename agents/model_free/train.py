"""Training PPO, SAC and TD3 on a five-zone env: one config, one call, files on request.

::

    from agents.model_free import TrainConfig, train

    result = train(TrainConfig(algo="sac", env="CLUE-5Zone-Pittsburgh-v0", steps=200_000))
    result.save("models")          # models/CLUE-5Zone-Pittsburgh-v0__sac__0/{agent.zip, ...}
    action, _ = result.agent.predict(raw_observation)   # °C setpoints

The training env, per SB3's advice for continuous control: ``n_envs`` copies (DummyVecEnv, one
process) of :class:`~agents.model_free.wrappers.RandomStartEnv` (episodes of ``episode_days``
days on random days of ``train_period``, minus the days whose episode would overlap the held-out
``eval_period``) → :class:`~agents.model_free.wrappers.ComfortStats` →
:class:`~agents.model_free.wrappers.UnitAction` ([-1, 1] actions) → ``Monitor``, then
``VecNormalize`` (observations always, rewards where the hyperparameters say). Every
``eval_freq`` steps SB3's ``EvalCallback`` runs the deterministic policy for one episode of the
held-out period on an env wrapped the same way (statistics synced, not updated); the best such
agent is kept. Hyperparameters come from :func:`agents.model_free.hyperparams.load_hyperparams`.
"""

from __future__ import annotations

import dataclasses
import io
import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

from agents.model_free.agent import POLICY_MEMBER, SB3Agent, SB3AgentInfo, algorithm_class
from agents.model_free.curves import plot_learning_curve
from agents.model_free.hyperparams import Algo, Hyperparams, PPOHyperparams, load_hyperparams
from agents.model_free.normalization import ObsNormalizer
from agents.model_free.wrappers import ComfortStats, RandomStartEnv, UnitAction
from agents.provenance import git_revision, jsonable
from envs.rules import DAYS_PER_YEAR, STEPS_PER_DAY

__all__ = ["TrainConfig", "TrainResult", "fit_budget", "start_days", "train"]

_RESERVED_ENV_KWARGS = ("period", "render_mode", "city", "weather")


@dataclass(frozen=True)
class TrainConfig:
    """One training run (``clue-gym train`` generates its options from these fields)."""

    algo: Algo = "sac"
    """SB3 algorithm: ppo, sac or td3."""
    env: str = "CLUE-5Zone-Pittsburgh-v0"
    """Env id to train on (`clue-gym envs` lists them)."""
    steps: int = 200_000
    """Training budget in env steps (15 minutes each; 35,040 are one simulated year)."""
    seed: int = 0
    """Seeds the networks, exploration, start days and env noise."""
    episode_days: int = 7
    """Days per training episode."""
    train_period: str = "year"
    """Days training episodes may start on, drawn at random: year, a month (jan .. dec) or
    MM-DD:DAYS; days whose episode would overlap eval_period are left out."""
    eval_period: str = "02-01:14"
    """Held-out period of the periodic evaluation (winter, but not the January test month)."""
    eval_freq: int = 20_000
    """Env steps between evaluations on eval_period (0: none, and no best agent is kept)."""
    hyperparams: str | None = None
    """YAML file to read instead of the shipped agents/model_free/hyperparams/ALGO.yaml (same
    layout; keys it leaves out take the dataclass defaults, which equal the shipped default)."""
    progress: bool = True
    """Show SB3's progress bar (rich)."""
    device: str = "cpu"
    """Torch device (MLP policies on a CPU env train fastest on cpu)."""
    threads: int = 1
    """torch.set_num_threads during training."""

    def __post_init__(self) -> None:
        if self.steps < 1 or self.episode_days < 1 or self.eval_freq < 0 or self.threads < 1:
            raise ValueError(f"need steps, episode_days, threads >= 1 and eval_freq >= 0: {self}")

    @property
    def run_name(self) -> str:
        """``{env}__{algo}__{seed}``, the run's folder under ``--out``."""
        return f"{self.env}__{self.algo}__{self.seed}"


def period_days(period: str) -> np.ndarray:
    """The 1-based days of the year of ``period`` (``year``, ``jan``, ``MM-DD:DAYS``), ``(n,)``."""
    from envs import parse_period

    try:
        first, n_steps, _ = parse_period(_period_spec(period))
    except ValueError:
        raise ValueError(
            f"period {period!r} is not year, a month (jan .. dec) or MM-DD:DAYS "
            f"(02-01:14 is two weeks from February 1)"
        ) from None
    return (first // STEPS_PER_DAY + np.arange(n_steps // STEPS_PER_DAY)) % DAYS_PER_YEAR + 1


def start_days(train_period: str, eval_period: str | None, episode_days: int) -> np.ndarray:
    """Days of ``train_period`` whose ``episode_days``-day episode misses ``eval_period``.

    The TMY year wraps around (an episode from December 30 runs into January).

    Raises:
        ValueError: no day is left (the message names both periods).
    """
    days = period_days(train_period)
    if eval_period:
        held_out = set(period_days(eval_period).tolist())
        covered = (days[:, None] - 1 + np.arange(episode_days)) % DAYS_PER_YEAR + 1
        days = days[~np.isin(covered, list(held_out)).any(axis=1)]
    if days.size == 0:
        raise ValueError(
            f"no start day of {train_period!r} gives a {episode_days}-day episode "
            f"outside the held-out {eval_period!r}; widen train_period"
        )
    return days


def fit_budget(hp: Hyperparams, steps: int) -> Hyperparams:
    """``hp`` shrunk where a budget of ``steps`` env steps could not use it.

    PPO: a rollout (``n_envs * n_steps``) is at most the budget (``n_steps`` ≥ 8); a shortened
    rollout is one minibatch. SAC/TD3: ``learning_starts`` is at most half the budget. The
    result is what the training uses and records.
    """
    if isinstance(hp, PPOHyperparams):
        n_steps = min(hp.n_steps, max(8, steps // hp.n_envs))
        if n_steps == hp.n_steps:
            return hp
        return dataclasses.replace(hp, n_steps=n_steps, batch_size=n_steps * hp.n_envs)
    return dataclasses.replace(hp, learning_starts=min(hp.learning_starts, steps // 2))


def _wrapped(env: gym.Env) -> gym.Env:
    from stable_baselines3.common.monitor import Monitor

    return Monitor(UnitAction(ComfortStats(env)))


def _training_env(config: TrainConfig, hp: Hyperparams, env_kwargs: Mapping[str, Any]) -> Any:
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    days = start_days(config.train_period, config.eval_period, config.episode_days)

    def make() -> gym.Env:
        return _wrapped(RandomStartEnv(config.env, days, config.episode_days, env_kwargs))

    vec = DummyVecEnv([make] * hp.n_envs)
    return VecNormalize(vec, norm_obs=True, norm_reward=hp.normalize_reward, gamma=hp.gamma)


def _eval_env(config: TrainConfig, env_kwargs: Mapping[str, Any]) -> tuple[Any, ComfortStats, int]:
    """The held-out env (VecNormalize, not updated), its ComfortStats and its episode steps."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    base = gym.make(
        config.env, period=_period_spec(config.eval_period), disable_env_checker=True, **env_kwargs
    )
    stats = ComfortStats(base)
    env = DummyVecEnv([lambda: Monitor(UnitAction(stats))])
    vec = VecNormalize(env, training=False, norm_obs=True, norm_reward=False)
    return vec, stats, int(base.get_wrapper_attr("n_steps"))


def _period_spec(period: str) -> str | tuple[str, int]:
    """The env's period argument for the CLI form (``MM-DD:DAYS`` → ``("MM-DD", DAYS)``)."""
    text = period.strip().lower()
    if ":" in text:
        start, _, days = text.partition(":")
        return (start.strip(), int(days)) if days.strip().isdigit() else ("", 0)
    return text


@dataclass
class TrainResult:
    """A finished training run.

    Attributes:
        config: the run's config.
        hyperparams: the hyperparameters used (after :func:`fit_budget`).
        agent: the final agent.
        best_agent: the agent of the best held-out evaluation (None without evaluations).
        curve: the learning-curve table (:mod:`agents.model_free.curves`).
        seconds: wall time of ``model.learn``.
        timesteps: env steps trained.
        env_kwargs: the ``gymnasium.make`` options of the training env.
    """

    config: TrainConfig
    hyperparams: Hyperparams
    agent: SB3Agent
    best_agent: SB3Agent | None
    curve: pd.DataFrame
    seconds: float
    timesteps: int
    env_kwargs: Mapping[str, Any]

    @property
    def steps_per_second(self) -> float:
        """Env steps per wall-clock second of training (updates included)."""
        return self.timesteps / max(self.seconds, 1e-9)

    def to_json(self) -> dict[str, Any]:
        """Config, hyperparameters, timing, the final evaluation and provenance."""
        held_out = self.curve[self.curve.source == "eval"]
        return jsonable(
            {
                "run_name": self.config.run_name,
                "config": dataclasses.asdict(self.config),
                "hyperparams": dataclasses.asdict(self.hyperparams),
                "env_kwargs": dict(self.env_kwargs),
                "timesteps": self.timesteps,
                "seconds": self.seconds,
                "steps_per_second": self.steps_per_second,
                "last_eval": held_out.iloc[-1].to_dict() if len(held_out) else None,
                "git_revision": self.agent.info.provenance.get("git_revision"),
                "versions": self.agent.info.provenance.get("versions"),
            }
        )

    def save(self, out: str | Path) -> dict[str, Path]:
        """Write ``out/{run_name}/``: agent.zip (to resume training; loads only with
        ``allow_pickle``), policy.npz (its policy as plain arrays, the file to evaluate and
        ship), best_agent.zip (with evaluations), learning_curve.csv, learning_curve.png and
        train.json; returns them by kind."""
        folder = Path(out) / self.config.run_name
        folder.mkdir(parents=True, exist_ok=True)
        files = {
            "agent": folder / "agent.zip",
            "policy": folder / POLICY_MEMBER,
            "curve_csv": folder / "learning_curve.csv",
            "curve_png": folder / "learning_curve.png",
            "json": folder / "train.json",
        }
        self.agent.save(files["agent"])
        self.agent.save(files["policy"])
        if self.best_agent is not None:
            files["best_agent"] = folder / "best_agent.zip"
            self.best_agent.save(files["best_agent"])
        self.curve.to_csv(files["curve_csv"], index=False)
        plot_learning_curve(self.curve, files["curve_png"], title=self.config.run_name)
        files["json"].write_text(json.dumps(self.to_json(), indent=2))
        return files


def train(config: TrainConfig, env_kwargs: Mapping[str, Any] | None = None) -> TrainResult:
    """Train ``config.algo`` on ``config.env`` for ``config.steps`` env steps (nothing written).

    Args:
        config: the run.
        env_kwargs: ``gymnasium.make`` options of the env other than the period
            (``forecast_steps``, ``shared_setpoints``, ``reward``, ...; e.g.
            ``clue_gym.harness.EnvOptions(...).to_kwargs()``); None: the env's defaults. They
            are stored in the agent file.

    Returns:
        The :class:`TrainResult`; ``result.save(folder)`` writes its files.
    """
    import torch

    from agents.model_free.callbacks import LearningCurve

    env_kwargs = dict(env_kwargs or {})
    reserved = sorted(set(env_kwargs) & set(_RESERVED_ENV_KWARGS))
    if reserved:
        raise ValueError(
            f"env_kwargs may not set {reserved}: the env id fixes the city and "
            f"training chooses the periods (train_period, eval_period)"
        )
    hp = fit_budget(load_hyperparams(config.algo, config.env, config.hyperparams), config.steps)
    provenance = _provenance(config, hp)
    threads = torch.get_num_threads()
    torch.set_num_threads(config.threads)
    venv = _training_env(config, hp, env_kwargs)
    try:
        model = algorithm_class(config.algo)(
            "MlpPolicy",
            venv,
            seed=config.seed,
            device=config.device,
            verbose=0,
            **hp.to_sb3_kwargs(int(venv.action_space.shape[0])),
        )

        def snapshot() -> SB3Agent:
            """An independent copy of the model with the current statistics."""
            info = SB3AgentInfo(
                config.algo, config.env, env_kwargs, int(model.num_timesteps), provenance
            )
            return SB3Agent(_copy(model, config.algo), ObsNormalizer.from_vec_normalize(venv), info)

        curve = LearningCurve()
        evaluation = _evaluation(config, hp, env_kwargs, curve, snapshot)
        start = time.perf_counter()
        model.learn(
            total_timesteps=config.steps,
            progress_bar=config.progress,
            callback=[curve] if evaluation is None else [curve, evaluation],
        )
        seconds = time.perf_counter() - start
        best = None
        if evaluation is not None:
            best = evaluation.callback_on_new_best.best
            evaluation.eval_env.close()
        return TrainResult(
            config,
            hp,
            snapshot(),
            best,
            curve.to_frame(),
            seconds,
            int(model.num_timesteps),
            env_kwargs,
        )
    finally:
        venv.close()
        torch.set_num_threads(threads)


def _copy(model: Any, algo: str) -> Any:
    """A detached copy of an SB3 model (through its own save format)."""
    buffer = io.BytesIO()
    model.save(buffer)
    return algorithm_class(algo).load(io.BytesIO(buffer.getvalue()), device="cpu")


def _evaluation(
    config: TrainConfig,
    hp: Hyperparams,
    env_kwargs: Mapping[str, Any],
    curve: Any,
    snapshot: Callable[[], SB3Agent],
) -> Any:
    """SB3's ``EvalCallback`` on the held-out period (None when ``eval_freq`` is 0); it adds
    each evaluation to ``curve`` and keeps the best agent in ``.callback_on_new_best.best``."""
    from stable_baselines3.common.callbacks import EvalCallback

    from agents.model_free.callbacks import KeepBest, RecordEval

    if not config.eval_freq:
        return None
    eval_env, stats, steps = _eval_env(config, env_kwargs)
    return EvalCallback(
        eval_env,
        callback_on_new_best=KeepBest(snapshot),
        callback_after_eval=RecordEval(curve, stats, steps),
        n_eval_episodes=1,
        eval_freq=max(config.eval_freq // hp.n_envs, 1),
        deterministic=True,
        verbose=0,
        warn=False,
    )


def _provenance(config: TrainConfig, hp: Hyperparams) -> dict[str, Any]:
    """What the agent file records about its training."""
    return {
        "train_config": dataclasses.asdict(config),
        "hyperparams": dataclasses.asdict(hp),
        "git_revision": git_revision(),
        "versions": _versions(),
        "world": _world(config.env),
    }


def _world(env_id: str) -> dict[str, Any]:
    """The world trained on (``envs.fingerprint``): policy files warn when loaded in another."""
    from envs.fingerprint import world_of

    return world_of(env_id).to_dict()


def _versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for name in ("clue-gym", "stable-baselines3", "torch", "gymnasium"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "unknown"
    return out
