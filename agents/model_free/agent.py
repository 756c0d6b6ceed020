"""A trained SB3 model behind the clue-gym agent contract: raw observations in, °C out.

:class:`SB3Agent` holds an SB3 model trained on normalised observations and [-1, 1] actions
(:mod:`agents.model_free.train`), or that model's policy alone, its frozen observation statistics
(:class:`~agents.model_free.normalization.ObsNormalizer`) and where it came from. ``predict``
takes the env's raw observation ``(obs_dim,)`` or ``(n_envs, obs_dim)``, normalises it exactly as
``VecNormalize`` did in training, asks the model, and maps its [-1, 1] action back to °C
setpoints with :func:`~agents.model_free.wrappers.unit_to_celsius`: the same call as every other
agent, so our harness and SB3's ``evaluate_policy`` score it unchanged. Non-finite observation
entries are read as the running mean (after normalisation NaN → 0, ±inf → ±clip), so the answer
is always a finite in-bounds action.

An agent is stored in one of two files; ``save`` and ``load`` tell them apart by the suffix:

* the **agent file** (any name but ``*.npz``; ``clue-gym train`` writes ``agent.zip``): the
  whole SB3 model, to resume training from or inspect with SB3. A zip archive of three members:

  ====================  =======================================================================
  ``meta.json``         format tag, algorithm, env id and options, sizes, provenance (config, git)
  ``model.zip``         the SB3 model, as ``model.save`` writes it
  ``normalization.npz`` the observation statistics (plain arrays, no pickled VecEnv)
  ====================  =======================================================================

  Like every SB3 model file, ``model.zip`` holds cloudpickled objects (spaces, schedules) that
  run code as they load, so :meth:`SB3Agent.load` refuses an agent file unless the caller opts
  in with ``allow_pickle=True`` (the CLI's and suites' ``-O allow_pickle=true``): load only
  agent files you trust. Its meta and statistics are checked before anything is unpickled.

* the **policy file** (``*.npz``, :mod:`agents.model_free.policy_file`): the file to ship. Plain
  arrays read with ``allow_pickle=False`` (nothing is unpickled), the policy rebuilt from its
  stored options: the same actions, but only what acting needs (SAC/TD3 keep the actor alone),
  so it cannot resume training. An agent read from one holds the policy alone
  (``has_model`` is False) and saves only as a policy file.
"""

from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any, Self

import numpy as np

from agents.model_free.hyperparams import ALGOS
from agents.model_free.normalization import ObsNormalizer
from agents.model_free.wrappers import unit_to_celsius
from agents.provenance import jsonable

__all__ = ["FORMAT", "AgentFileError", "SB3Agent", "SB3AgentInfo", "algorithm_class"]

FORMAT = "clue-gym/sb3-agent/1"
MEMBERS = ("meta.json", "model.zip", "normalization.npz")
POLICY_MEMBER = "policy.npz"
"""The policy file in a run folder of ``clue-gym train`` (beside ``agent.zip``)."""
TRAIN_HINT = "train one with `clue-gym train --algo ALGO --env ENV_ID --out models/`"


class AgentFileError(ValueError):
    """An agent file that cannot be read as an :class:`SB3Agent`; the message says the fix."""


class PickleRefusedError(AgentFileError):
    """An agent file asked for without ``allow_pickle=True``: loading it would run the code its
    cloudpickled objects carry."""


def pickle_refused(file: str) -> PickleRefusedError:
    """The one-line refusal of the agent file ``file``, with both ways on."""
    return PickleRefusedError(
        f"{file} is an SB3 agent file: its model.zip holds cloudpickled objects that run code "
        f"as they load, so it is not loaded unless you trust where it came from and say so: "
        f"SB3Agent.load(path, allow_pickle=True), or -O allow_pickle=true in the CLI and "
        f"suites. A policy file (.npz: plain arrays, nothing runs) needs no such trust: the "
        f"policy.npz `clue-gym train` writes beside agent.zip, or `python -m "
        f"agents.model_free.policy_file --model {file} --allow-pickle --out NAME.npz`"
    )


def algorithm_class(algo: str) -> Any:
    """The SB3 algorithm class of ``algo`` (``"ppo"`` → ``stable_baselines3.PPO``, ...)."""
    import stable_baselines3

    if algo not in ALGOS:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {', '.join(ALGOS)}")
    return getattr(stable_baselines3, algo.upper())


@dataclass(frozen=True)
class SB3AgentInfo:
    """Where a trained agent comes from.

    Attributes:
        algo: one of :data:`agents.model_free.hyperparams.ALGOS`.
        env_id: the registered id it was trained on.
        env_kwargs: the ``gymnasium.make`` options of training (forecast_steps, ...).
        timesteps: env steps of training.
        provenance: training config, hyperparameters, git revision, versions (JSON types).
    """

    algo: str
    env_id: str
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    timesteps: int = 0
    provenance: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_meta(cls, meta: Mapping[str, Any]) -> SB3AgentInfo:
        """The info recorded in an agent or policy file's ``meta`` (checked by the reader)."""
        return cls(
            meta["algo"],
            meta["env_id"],
            meta.get("env_kwargs", {}),
            int(meta.get("timesteps", 0)),
            meta.get("provenance", {}),
        )


class SB3Agent:
    """An SB3 model with its observation normalisation, answering in °C setpoints.

    Args:
        model: a trained ``PPO`` / ``SAC`` / ``TD3`` whose observation space is the env's (in
            normalised units) and action space ``Box(-1, 1, (action_dim,))``, or its policy
            alone (an SB3 ``BasePolicy``, as :func:`~agents.model_free.policy_file.load_policy`
            builds): both answer ``predict`` the same way.
        normalizer: the observation statistics of its training env.
        info: algorithm, env and provenance.

    Raises:
        TypeError: ``model`` is neither an SB3 algorithm nor an SB3 policy.
        AgentFileError: its spaces do not fit ``normalizer`` or [-1, 1] actions.
    """

    def __init__(self, model: Any, normalizer: ObsNormalizer, info: SB3AgentInfo) -> None:
        from gymnasium.spaces import Box
        from stable_baselines3.common.base_class import BaseAlgorithm
        from stable_baselines3.common.policies import BasePolicy

        if not isinstance(model, BaseAlgorithm | BasePolicy):
            raise TypeError(
                f"SB3Agent needs an SB3 model (PPO, SAC, TD3) or its policy, got "
                f"{type(model).__name__}"
            )
        obs_shape, act = model.observation_space.shape, model.action_space
        if obs_shape != (normalizer.obs_dim,):
            raise AgentFileError(
                f"the model takes observations {obs_shape} but its "
                f"normalisation has {normalizer.obs_dim} values; the file "
                f"mixes two trainings: {TRAIN_HINT}"
            )
        if not (isinstance(act, Box) and np.all(act.low == -1.0) and np.all(act.high == 1.0)):
            raise AgentFileError(
                f"the model's action space is {act}, expected Box(-1, 1): "
                f"train it through agents.model_free.train"
            )
        self.model, self.normalizer, self.info = model, normalizer, info
        self._has_model = isinstance(model, BaseAlgorithm)
        self._action_dim = int(act.shape[0])

    @property
    def has_model(self) -> bool:
        """Whether the agent holds the whole SB3 model (it was trained or read from an agent
        file) rather than its policy alone (read from a policy file)."""
        return self._has_model

    @property
    def policy(self) -> Any:
        """The SB3 policy that acts (``model.policy``, or ``model`` itself without a model)."""
        return self.model.policy if self._has_model else self.model

    @property
    def obs_dim(self) -> int:
        """Observation size the agent reads."""
        return self.normalizer.obs_dim

    @property
    def action_dim(self) -> int:
        """Action size it writes (10 per-zone setpoints, or 2 shared)."""
        return self._action_dim

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """°C setpoints for raw observations (SB3 ``PolicyPredictor`` call).

        Args:
            observation: ``(obs_dim,)`` or ``(n_envs, obs_dim)``, the env's raw values.
            state: recurrent state (None for these MLP policies), passed to the model.
            episode_start: ``(n_envs,)`` bool, passed to the model.
            deterministic: the policy's mean action (else a sample).

        Returns:
            ``(action, state)``: float32 ``(action_dim,)`` or ``(n_envs, action_dim)`` in
            [15, 30] °C, and the model's next state.
        """
        obs = np.asarray(observation, dtype=np.float32)
        if obs.ndim not in (1, 2) or obs.shape[-1] != self.obs_dim:
            raise ValueError(
                f"observation must be ({self.obs_dim},) or (n_envs, {self.obs_dim}), got shape "
                f"{obs.shape}; this agent was trained on {self.info.env_id} with "
                f"{dict(self.info.env_kwargs)}"
            )
        unit, state = self.model.predict(
            self.normalizer.normalize(obs.reshape(-1, self.obs_dim)),
            state=state,
            episode_start=episode_start,
            deterministic=deterministic,
        )
        action = unit_to_celsius(unit)
        return (action[0] if obs.ndim == 1 else action), state

    def check_env(self, env: Any) -> None:
        """Raise ``ValueError`` (naming the fix) unless ``env``'s spaces match the agent's."""
        obs_dim = int(env.observation_space.shape[0])
        action_dim = int(env.action_space.shape[0])
        if (obs_dim, action_dim) != (self.obs_dim, self.action_dim):
            raise ValueError(
                f"this {self.info.algo} agent was trained on {self.info.env_id} with "
                f"{dict(self.info.env_kwargs)} (observation {self.obs_dim}, action "
                f"{self.action_dim} values) but the env has observation {obs_dim}, action "
                f"{action_dim}: make the env with the same forecast_steps and shared_setpoints, "
                f"or {TRAIN_HINT} with those options"
            )

    # -- the file ---------------------------------------------------------------------
    def save(self, path: str | PathLike[str]) -> None:
        """Write the agent to exactly ``path``: the policy file when it ends in ``.npz``
        (:func:`~agents.model_free.policy_file.export_policy`), else the agent file (see the
        module docstring).

        Raises:
            TypeError: an agent file asked of an agent without its model (see :meth:`to_bytes`).
        """
        file = Path(path)
        if file.suffix == ".npz":
            from agents.model_free.policy_file import export_policy

            export_policy(self, file)
        else:
            file.write_bytes(self.to_bytes())

    def to_bytes(self) -> bytes:
        """The agent file's bytes (:meth:`from_bytes` reads them back).

        Raises:
            TypeError: the agent holds its policy alone (read from a policy file), not the
                SB3 model an agent file stores.
        """
        from stable_baselines3.common.base_class import BaseAlgorithm

        algorithm = self.model
        if not isinstance(algorithm, BaseAlgorithm):  # what has_model says
            raise TypeError(
                f"this {self.info.algo} agent was read from a policy file and holds its policy "
                f"alone, not the SB3 model an agent file stores: write a policy file instead, "
                f"agent.save('NAME.npz') or agents.model_free.policy_file.export_policy(agent, "
                f"'NAME.npz')"
            )
        model = io.BytesIO()
        algorithm.save(model)
        meta = {
            "format": FORMAT,
            "algo": self.info.algo,
            "env_id": self.info.env_id,
            "env_kwargs": jsonable(dict(self.info.env_kwargs)),
            "obs_dim": self.obs_dim,
            "action_dim": self.action_dim,
            "timesteps": int(self.info.timesteps),
            "provenance": jsonable(dict(self.info.provenance)),
        }
        out = io.BytesIO()
        with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as archive:
            archive.writestr("meta.json", json.dumps(meta, indent=2))
            archive.writestr("model.zip", model.getvalue())
            archive.writestr("normalization.npz", self.normalizer.to_bytes())
        return out.getvalue()

    @classmethod
    def load(
        cls, path: str | PathLike[str], device: str = "cpu", allow_pickle: bool = False
    ) -> SB3Agent:
        """Read a file written by :meth:`save`: a policy file when ``path`` ends in ``.npz``
        (:func:`~agents.model_free.policy_file.load_policy`), else an agent file; a run folder
        gives its ``policy.npz`` (else its ``agent.zip``).

        Args:
            allow_pickle: load an agent file, whose cloudpickled objects run code as they
                load (a policy file never needs it). Only for files you trust.

        Raises:
            FileNotFoundError: nothing at ``path``.
            PickleRefusedError: an agent file without ``allow_pickle=True`` (nothing ran).
            AgentFileError: not an agent (or policy) file, another format version, or parts
                that do not fit together (each message says what to do).
        """
        file = Path(path)
        if file.is_dir():
            for member in (POLICY_MEMBER, "agent.zip"):
                if (file / member).is_file():
                    file = file / member
                    break
        if file.suffix == ".npz":
            from agents.model_free.policy_file import load_policy

            return load_policy(file, device=device)
        if not file.is_file():
            raise FileNotFoundError(
                f"no SB3 agent or policy file at {file}; pass the policy.npz or agent.zip "
                f"that `clue-gym train` wrote (or its run folder), or {TRAIN_HINT}"
            )
        return cls.from_bytes(
            file.read_bytes(), device=device, name=str(file), allow_pickle=allow_pickle
        )

    @classmethod
    def from_bytes(
        cls,
        data: bytes,
        device: str = "cpu",
        name: str = "the agent file",
        allow_pickle: bool = False,
    ) -> Self:
        """The agent of :meth:`to_bytes` output; ``name`` labels error messages.

        Raises:
            PickleRefusedError: without ``allow_pickle=True``, after the file's meta and
                statistics are checked and before SB3 unpickles anything.
        """
        meta, model_bytes, normalizer = _read(io.BytesIO(data), name)
        if not allow_pickle:
            raise pickle_refused(name)
        try:
            model = algorithm_class(meta["algo"]).load(io.BytesIO(model_bytes), device=device)
        except Exception as error:  # SB3 raises many kinds on a foreign or damaged zip
            raise AgentFileError(
                f"{name}: its model.zip is not a loadable SB3 {meta['algo']} "
                f"model ({type(error).__name__}: {error}); {TRAIN_HINT}"
            ) from error
        info = SB3AgentInfo.from_meta(meta)
        try:
            return cls(model, normalizer, info)
        except AgentFileError as error:
            raise AgentFileError(f"{name}: {error}") from None

    def __repr__(self) -> str:
        return (
            f"SB3Agent({self.info.algo}, {self.info.env_id}, {dict(self.info.env_kwargs)}, "
            f"{self.info.timesteps} steps)"
        )


def _read(source: io.BytesIO, file: str) -> tuple[dict[str, Any], bytes, ObsNormalizer]:
    """``(meta, model.zip bytes, normalizer)`` of an agent file named ``file``, checked."""
    if not zipfile.is_zipfile(source):
        raise AgentFileError(
            f"{file} is not an SB3 agent file (not a zip archive); pass the "
            f"agent.zip that `clue-gym train` wrote, or {TRAIN_HINT}"
        )
    with zipfile.ZipFile(source) as archive:
        missing = [m for m in MEMBERS if m not in archive.namelist()]
        if missing:
            plain = "data" in archive.namelist()
            raise AgentFileError(
                f"{file} lacks {', '.join(missing)}: "
                + (
                    "it is a plain SB3 model (model.save); wrap it with its VecNormalize as "
                    "SB3Agent(model, ObsNormalizer.from_vec_normalize(vec), SB3AgentInfo(...)) "
                    "and save that"
                    if plain
                    else f"it is not an agent file written by SB3Agent.save; {TRAIN_HINT}"
                )
            )
        try:
            meta = json.loads(archive.read("meta.json"))
        except ValueError as error:
            raise AgentFileError(f"{file}: meta.json is not JSON ({error}); {TRAIN_HINT}") from None
        if not isinstance(meta, dict) or meta.get("format") != FORMAT:
            found = meta.get("format") if isinstance(meta, dict) else None
            raise AgentFileError(
                f"{file} has format {found!r}, this clue-gym reads {FORMAT!r}; "
                f"retrain with this version: {TRAIN_HINT}"
            )
        if meta.get("algo") not in ALGOS:
            raise AgentFileError(
                f"{file}: unknown algorithm {meta.get('algo')!r} (known: {', '.join(ALGOS)})"
            )
        try:
            normalizer = ObsNormalizer.from_bytes(archive.read("normalization.npz"))
        except (ValueError, KeyError, OSError) as error:
            raise AgentFileError(
                f"{file}: normalization.npz is damaged ({error}); {TRAIN_HINT}"
            ) from None
        return meta, archive.read("model.zip"), normalizer
