"""Hyperparameters as data: one YAML file per algorithm, keyed by env id, loaded into dataclasses.

The rl-zoo3 habit: ``hyperparams/{algo}.yaml`` holds a ``default`` entry and one entry per env
id; an env's entry replaces the keys it names and keeps the others from ``default`` (an env
without an entry gets ``default``). Every key must be a field of the algorithm's frozen
dataclass (:class:`PPOHyperparams`, :class:`SACHyperparams`, :class:`TD3Hyperparams`); an
unknown key, a value of the wrong type or out of range is a :class:`HyperparamsError` naming the
file, the entry and the valid keys::

    hp = load_hyperparams("sac", "CLUE-5Zone-Pittsburgh-v0")
    hp.learning_rate, hp.to_sb3_kwargs()
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass
from importlib import resources
from os import PathLike
from pathlib import Path
from typing import Any, Literal

import numpy as np

__all__ = [
    "ALGOS",
    "Algo",
    "Hyperparams",
    "HyperparamsError",
    "PPOHyperparams",
    "SACHyperparams",
    "TD3Hyperparams",
    "hyperparams_file",
    "load_hyperparams",
]

Algo = Literal["ppo", "sac", "td3"]
ALGOS: tuple[str, ...] = typing.get_args(Algo)


class HyperparamsError(ValueError):
    """A hyperparameter file or entry that cannot be used; the message says how to fix it."""


_NOT_SB3 = ("n_envs", "normalize_reward", "net_arch", "action_noise_sigma", "log_std_init")
"""Fields that are not SB3 constructor arguments (the training setup uses them)."""


@dataclass(frozen=True)
class _Common:
    """Fields every algorithm has."""

    n_envs: int = 1
    """Buildings simulated side by side in one process (SB3 DummyVecEnv)."""
    learning_rate: float = 3e-4
    """Adam learning rate (constant)."""
    gamma: float = 0.99
    """Discount per 15-minute step (0.99: an effective horizon of about 25 hours)."""
    net_arch: tuple[int, ...] = (64, 64)
    """Hidden layer widths of the policy and value networks."""
    normalize_reward: bool = False
    """Also scale rewards by VecNormalize's running return std (observations are always
    normalised)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "net_arch", tuple(int(w) for w in self.net_arch))
        if self.n_envs < 1 or not self.net_arch or min(self.net_arch) < 1:
            raise HyperparamsError(f"n_envs and every net_arch width must be >= 1: {self}")
        if not (0.0 < self.gamma <= 1.0 and self.learning_rate > 0.0):
            raise HyperparamsError(f"need 0 < gamma <= 1 and learning_rate > 0: {self}")

    def to_sb3_kwargs(self, action_dim: int) -> dict[str, Any]:
        """The SB3 algorithm's constructor keywords (``policy_kwargs`` included).

        Args:
            action_dim: the action size (for exploration noise where the algorithm has it).
        """
        kwargs = {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if f.name not in _NOT_SB3
        }
        kwargs["policy_kwargs"] = {"net_arch": list(self.net_arch)}
        return kwargs


@dataclass(frozen=True)
class PPOHyperparams(_Common):
    """PPO (Schulman et al. 2017) as SB3 implements it; names are SB3's arguments."""

    n_envs: int = 4
    """Buildings simulated side by side in one process (SB3 DummyVecEnv)."""
    n_steps: int = 512
    """Steps per env per rollout; a rollout is ``n_envs * n_steps`` transitions."""
    batch_size: int = 128
    """Minibatch size of each gradient step."""
    n_epochs: int = 10
    """Passes over each rollout."""
    gae_lambda: float = 0.95
    """GAE λ."""
    clip_range: float = 0.2
    """Policy ratio clipping ε."""
    ent_coef: float = 0.0
    """Entropy bonus coefficient."""
    vf_coef: float = 0.5
    """Value loss coefficient."""
    max_grad_norm: float = 0.5
    """Gradient norm clipping."""
    log_std_init: float = 0.0
    """Initial log std of the Gaussian policy in [-1, 1] action units (SB3's default 0.0 is
    ±7.5 °C of exploration; rl-zoo3 uses -2 to -1 for many continuous tasks)."""
    normalize_reward: bool = True
    """Also scale rewards by VecNormalize's running return std."""

    def to_sb3_kwargs(self, action_dim: int) -> dict[str, Any]:
        kwargs = super().to_sb3_kwargs(action_dim)
        kwargs["policy_kwargs"]["log_std_init"] = self.log_std_init
        return kwargs


@dataclass(frozen=True)
class _OffPolicy(_Common):
    buffer_size: int = 200_000
    """Replay buffer capacity, transitions."""
    learning_starts: int = 1000
    """Random-action steps before the first gradient step."""
    batch_size: int = 256
    """Minibatch size of each gradient step."""
    tau: float = 0.005
    """Polyak coefficient of the target networks."""
    train_freq: int = 1
    """Env steps between updates."""
    gradient_steps: int = 1
    """Gradient steps per update."""
    net_arch: tuple[int, ...] = (256, 256)
    """Hidden layer widths of the actor and critic networks."""


@dataclass(frozen=True)
class SACHyperparams(_OffPolicy):
    """SAC (Haarnoja et al. 2018) as SB3 implements it; names are SB3's arguments."""

    ent_coef: str = "auto"
    """Entropy coefficient: "auto" (learned, SB3's default), "auto_0.1" (learned from 0.1) or a
    fixed number as text ("0.05")."""

    def __post_init__(self) -> None:
        super().__post_init__()
        try:
            if not self.ent_coef.startswith("auto"):
                float(self.ent_coef)
        except ValueError:
            raise HyperparamsError(
                f"SAC ent_coef must be 'auto', 'auto_<float>' or a number "
                f"as text, got {self.ent_coef!r}"
            ) from None

    def to_sb3_kwargs(self, action_dim: int) -> dict[str, Any]:
        kwargs = super().to_sb3_kwargs(action_dim)
        if not self.ent_coef.startswith("auto"):
            kwargs["ent_coef"] = float(self.ent_coef)
        return kwargs


@dataclass(frozen=True)
class TD3Hyperparams(_OffPolicy):
    """TD3 (Fujimoto et al. 2018) as SB3 implements it; names are SB3's arguments."""

    learning_rate: float = 1e-3
    """Adam learning rate (constant)."""
    policy_delay: int = 2
    """Critic updates per actor update."""
    target_policy_noise: float = 0.2
    """Std of the target policy smoothing noise (action units of [-1, 1])."""
    target_noise_clip: float = 0.5
    """Clip of the target policy smoothing noise."""
    action_noise_sigma: float = 0.1
    """Std of the Gaussian exploration noise added to each action (units of [-1, 1])."""
    net_arch: tuple[int, ...] = (400, 300)
    """Hidden layer widths of the actor and critic networks."""

    def to_sb3_kwargs(self, action_dim: int) -> dict[str, Any]:
        from stable_baselines3.common.noise import NormalActionNoise

        noise = NormalActionNoise(
            np.zeros(action_dim), np.full(action_dim, self.action_noise_sigma)
        )
        return super().to_sb3_kwargs(action_dim) | {"action_noise": noise}


Hyperparams = PPOHyperparams | SACHyperparams | TD3Hyperparams
"""The hyperparameters of one of :data:`ALGOS`."""


HYPERPARAMS: dict[str, type[Hyperparams]] = {
    "ppo": PPOHyperparams,
    "sac": SACHyperparams,
    "td3": TD3Hyperparams,
}


def hyperparams_file(algo: str) -> Path:
    """The shipped YAML file of ``algo`` (``agents/model_free/hyperparams/{algo}.yaml``)."""
    _check_algo(algo)
    return Path(str(resources.files("agents.model_free") / "hyperparams" / f"{algo}.yaml"))


def load_hyperparams(
    algo: str, env_id: str, path: str | PathLike[str] | None = None
) -> Hyperparams:
    """The hyperparameters of ``algo`` for ``env_id``: ``default`` updated by the env's entry.

    Args:
        algo: ``"ppo"``, ``"sac"`` or ``"td3"``.
        env_id: a registered env id; one without an entry gets the ``default`` entry.
        path: a YAML file of the same layout; None reads the shipped one
            (:func:`hyperparams_file`).

    Raises:
        HyperparamsError: an unreadable file, no ``default`` entry, an unknown key, a wrongly
            typed or out-of-range value (the message names the file, entry and valid keys).
    """
    from agents.yaml_data import YAMLDataError, load_yaml_file

    cls = HYPERPARAMS[_check_algo(algo)]
    file = Path(path) if path is not None else hyperparams_file(algo)
    try:
        data = load_yaml_file(file)
    except (OSError, YAMLDataError) as error:
        raise HyperparamsError(f"cannot read hyperparameters {file}: {error}") from None
    if not isinstance(data, dict) or not isinstance(data.get("default"), dict):
        raise HyperparamsError(
            f"{file} must map env ids to key: value entries and hold a "
            f"'default' entry (see {hyperparams_file(algo)})"
        )
    values: dict[str, Any] = {}
    for entry in ("default", env_id):
        raw = data.get(entry) or {}
        if not isinstance(raw, dict):
            raise HyperparamsError(f"{file}: entry {entry!r} must be a mapping of key: value")
        values.update(_checked(cls, raw, file, entry))
    return cls(**values)


def _check_algo(algo: str) -> str:
    if algo not in HYPERPARAMS:
        raise HyperparamsError(f"unknown algorithm {algo!r}; choose one of {', '.join(ALGOS)}")
    return algo


def _checked(cls: type, raw: dict[str, Any], file: Path, entry: str) -> dict[str, Any]:
    """``raw`` with each value checked against the type of ``cls``'s field of that name."""
    hints = typing.get_type_hints(cls)
    out: dict[str, Any] = {}
    for key, value in raw.items():
        if key not in hints:
            raise HyperparamsError(
                f"{file}: entry {entry!r} has unknown key {key!r} for {cls.__name__}; valid "
                f"keys: {', '.join(f.name for f in dataclasses.fields(cls))}"
            )
        if not _has_type(value, hints[key]):
            raise HyperparamsError(
                f"{file}: entry {entry!r}: {key} must be {hints[key]}, got {value!r}"
            )
        out[key] = tuple(value) if isinstance(value, list) else value
    return out


def _has_type(value: Any, kind: Any) -> bool:
    if typing.get_origin(kind) is tuple:
        inner = typing.get_args(kind)[0]
        return isinstance(value, list | tuple) and all(_has_type(v, inner) for v in value)
    if kind is bool:
        return isinstance(value, bool)
    if kind is float:
        return isinstance(value, int | float) and not isinstance(value, bool)
    if kind is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, kind)
