"""The policy file: a trained SB3 agent's acting networks as plain arrays, safe to ship.

An agent file (``agent.zip``, :meth:`SB3Agent.save <agents.model_free.agent.SB3Agent.save>`)
holds SB3's ``model.zip``, whose cloudpickled objects run when it loads; it is the file to
resume training from. The policy file is one ``.npz`` (``np.savez_compressed``) that
``np.load(path, allow_pickle=False)`` reads whole: :func:`load_policy` unpickles nothing, it
builds the SB3 policy (``algorithm_class(algo).policy_aliases["MlpPolicy"]``) from the stored
constructor options and loads the arrays into it. The agent it gives acts exactly as the one
exported (deterministic and stochastic ``predict``) but cannot learn: it holds no optimiser
state and, for SAC and TD3, only the actor (the critics and target networks it builds are left
at their random initialisation; they are not needed to act).

==========================  ======================================================================
``meta``                    0-d unicode array, JSON: ``format`` (:data:`FORMAT`), ``algo``,
                            ``env_id``, ``env_kwargs``, ``obs_dim``, ``action_dim``,
                            ``timesteps``, ``provenance`` (training config, hyperparameters, git
                            revision, versions, training ``world``) and ``policy``: ``class``
                            and ``kwargs`` (net_arch, activation_fn by name, log_std_init, ...)
``normalizer.FIELD``        the :class:`~agents.model_free.normalization.ObsNormalizer` fields:
                            ``mean``, ``var`` ``(obs_dim,)`` float64; ``count``, ``clip_obs``,
                            ``epsilon`` 0-d
``observation_space.low``   ``(obs_dim,)`` float32 bounds of the policy's observation space (the
``observation_space.high``  env's raw Box: ``VecNormalize`` keeps it in training)
``policy.KEY``              the policy's ``state_dict`` entries, float32: PPO all of them (actor
                            and value net, about 35k values at 64x64); SAC and TD3 only
                            ``actor.*`` (about 120k values at 256x256)
==========================  ======================================================================

The action space is ``Box(-1, 1, (action_dim,))``, as in training. Make one from a run folder
or agent file (it checks the exported actions against the original's on the training env)::

    python -m agents.model_free.policy_file --model models/CLUE-5Zone-Pittsburgh-v0__sac__0 \\
        --allow-pickle --out sac.npz

(``--allow-pickle``: the agent file's cloudpickled objects run code as they load; convert only
files you trust. ``clue-gym train`` writes ``policy.npz`` beside ``agent.zip`` already.)

``SB3Agent.load("sac.npz")`` (a ``.npz`` path) and ``SB3Agent.save("sac.npz")`` use this file.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import zipfile
from collections.abc import Mapping, Sequence
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from agents.model_free.agent import (
    MEMBERS,
    AgentFileError,
    SB3Agent,
    SB3AgentInfo,
    algorithm_class,
)
from agents.model_free.hyperparams import ALGOS
from agents.model_free.normalization import ObsNormalizer
from agents.provenance import jsonable

__all__ = ["FORMAT", "export_policy", "load_policy", "main"]

FORMAT = "clue-gym/sb3-policy/1"
EXPORT_HINT = (
    "export one from its agent.zip with `python -m agents.model_free.policy_file "
    "--model AGENT_ZIP_OR_RUN_FOLDER --allow-pickle --out NAME.npz` (an agent file you "
    "trust)"
)
NORMALIZER_FIELDS = tuple(f.name for f in dataclasses.fields(ObsNormalizer))
SPACE_MEMBERS = ("observation_space.low", "observation_space.high")
_NOT_STORED = ("observation_space", "action_space", "lr_schedule", "optimizer_class")
"""Constructor options not in ``meta``: the spaces are arrays or fixed, the schedule and the
optimiser matter only for training (``optimizer_kwargs`` is dropped for the same reason)."""
_LEFT_OUT = {
    "ppo": (),
    "sac": ("critic.", "critic_target."),
    "td3": ("actor_target.", "critic.", "critic_target."),
}
"""``state_dict`` key prefixes a policy file leaves out, per algorithm (not needed to act)."""


# -- writing ------------------------------------------------------------------------------
def export_policy(agent: SB3Agent, path: str | PathLike[str]) -> None:
    """Write ``agent``'s policy file (see the module docstring) to exactly ``path``.

    PPO keeps the whole ``ActorCriticPolicy`` state (it is small); SAC and TD3 keep only the
    ``actor.*`` parameters: critics and target networks are not needed to act, so the file
    cannot resume training (the agent.zip can).

    Args:
        agent: a trained agent (or one loaded from a policy file).
        path: the ``.npz`` file to write; its folder must exist.

    Raises:
        ValueError: ``path`` does not end in ``.npz``, or the policy is not a plain
            ``MlpPolicy`` (another features extractor or activation outside ``torch.nn``).
    """
    file = Path(path)
    if file.suffix != ".npz":
        raise ValueError(
            f"a policy file ends in .npz (SB3Agent.load tells it from an agent.zip by the "
            f"suffix); got {file}: name it {file.with_suffix('.npz').name}"
        )
    algo, policy = agent.info.algo, agent.policy
    meta = {
        "format": FORMAT,
        "algo": algo,
        "env_id": agent.info.env_id,
        "env_kwargs": jsonable(dict(agent.info.env_kwargs)),
        "obs_dim": agent.obs_dim,
        "action_dim": agent.action_dim,
        "timesteps": int(agent.info.timesteps),
        "provenance": jsonable(dict(agent.info.provenance)),
        "policy": {"class": type(policy).__name__, "kwargs": _policy_options(algo, policy)},
    }
    arrays = {"meta": np.array(json.dumps(meta, indent=2))}
    for name in NORMALIZER_FIELDS:
        arrays[f"normalizer.{name}"] = np.asarray(getattr(agent.normalizer, name))
    low, high = policy.observation_space.low, policy.observation_space.high
    arrays |= dict(zip(SPACE_MEMBERS, (low, high), strict=True))
    for key, value in policy.state_dict().items():
        if algo == "ppo" or key.startswith("actor."):
            arrays[f"policy.{key}"] = value.detach().cpu().numpy()
        else:
            assert key.startswith(_LEFT_OUT[algo]), f"unknown {algo} policy parameter {key}"
    with file.open("wb") as out:
        # Plain arrays only: load_policy reads them with allow_pickle=False. Naming the keyword
        # also tells mypy that no key of ``arrays`` binds it.
        np.savez_compressed(out, allow_pickle=False, **arrays)


def _policy_options(algo: str, policy: Any) -> dict[str, Any]:
    """The JSON constructor options that rebuild ``policy`` (SB3's own list of them)."""
    import torch
    from stable_baselines3.common.torch_layers import FlattenExtractor

    expected = algorithm_class(algo).policy_aliases["MlpPolicy"]
    if type(policy) is not expected:
        raise ValueError(
            f"a policy file holds an {algo} MlpPolicy ({expected.__name__}), this agent has a "
            f"{type(policy).__name__}: keep its agent.zip instead"
        )
    params = dict(policy._get_constructor_parameters())  # what SB3's policy.save stores
    extractor = params.pop("features_extractor_class")
    if extractor is not FlattenExtractor or params.pop("features_extractor_kwargs"):
        raise ValueError(
            f"a policy file rebuilds the MlpPolicy's FlattenExtractor, this policy has "
            f"{extractor.__name__}: keep its agent.zip instead"
        )
    activation = params.pop("activation_fn")
    activation_name = activation.__name__
    if getattr(torch.nn, activation_name, None) is not activation:
        raise ValueError(
            f"a policy file names its activation in torch.nn, {activation} is not there: "
            f"keep its agent.zip instead"
        )
    params.pop("optimizer_kwargs", None)
    options = {k: v for k, v in params.items() if k not in _NOT_STORED and v is not None}
    options["share_features_extractor"] = bool(policy.share_features_extractor)
    options["activation_fn"] = activation_name
    bad = {k: v for k, v in options.items() if not _is_json(v)}
    if bad:
        raise ValueError(f"cannot store the policy options {bad} as JSON: keep its agent.zip")
    return options


def _is_json(value: Any) -> bool:
    """Whether ``value`` is made of JSON types (lists and tuples, str-keyed dicts, scalars)."""
    if isinstance(value, dict):
        return all(isinstance(k, str) and _is_json(v) for k, v in value.items())
    if isinstance(value, list | tuple):
        return all(_is_json(v) for v in value)
    return isinstance(value, bool | int | float | str)


# -- reading ------------------------------------------------------------------------------
def load_policy(path: str | PathLike[str], device: str = "cpu") -> SB3Agent:
    """The agent of a policy file written by :func:`export_policy`; nothing is unpickled.

    Args:
        path: the ``.npz`` file.
        device: torch device of the policy.

    Returns:
        An :class:`SB3Agent` holding the policy alone (``agent.has_model`` is False): it
        predicts as the exported agent did, and saves only as a policy file.

    Raises:
        FileNotFoundError: nothing at ``path``.
        AgentFileError: not a policy file, another format version, or parts that do not fit
            together (each message says what to do).
    """
    file = Path(path)
    if not file.is_file():
        raise FileNotFoundError(
            f"no policy file at {file}; pass a .npz written by export_policy, or {EXPORT_HINT}"
        )
    arrays = _arrays(file)
    meta = _meta(arrays, file)
    normalizer = _normalizer(arrays, meta, file)
    policy = _policy(arrays, meta, file, device)
    info = SB3AgentInfo.from_meta(meta)
    _warn_if_other_world(info, file)
    try:
        return SB3Agent(policy, normalizer, info)
    except AgentFileError as error:
        raise AgentFileError(f"{file}: {error}") from None


def _warn_if_other_world(info: SB3AgentInfo, file: Path) -> None:
    """Warn if the policy was trained in another world than its env id's today.

    The training provenance records the world (``provenance["world"]``, since World v1); a
    file without one (the shipped policies, trained on this world before it was fingerprinted)
    loads silently.
    """
    from envs.fingerprint import warn_if_other_world, world_of

    try:
        current = world_of(info.env_id, info.env_kwargs)
    except (ValueError, FileNotFoundError):
        return  # an env this checkout cannot make: SB3Agent reports what matters to act
    warn_if_other_world(
        info.provenance.get("world"),
        current,
        f"policy file {file}",
        "retrain it (python -m agents.model_free.train) or expect other returns",
        missing_ok=True,
    )


def _arrays(file: Path) -> dict[str, np.ndarray]:
    """Every member of the ``.npz`` at ``file`` (plain arrays only, no pickles)."""
    try:
        loaded = np.load(file, allow_pickle=False)
        if not isinstance(loaded, np.lib.npyio.NpzFile):
            raise ValueError("it holds a single array")
        with loaded as npz:
            arrays = {name: npz[name] for name in npz.files}
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as error:
        raise AgentFileError(
            f"{file} is not a policy file: not an .npz archive of plain arrays ({error}); "
            f"{EXPORT_HINT}"
        ) from None
    if "meta" not in arrays:
        agent_zip = set(MEMBERS) <= set(arrays)
        raise AgentFileError(
            f"{file} has no meta member: "
            + (
                f"it is an agent file (agent.zip) named .npz: rename it {file.stem}.zip, or "
                + EXPORT_HINT
                if agent_zip
                else f"it is not a policy file written by export_policy; {EXPORT_HINT}"
            )
        )
    return arrays


def _meta(arrays: Mapping[str, Any], file: Path) -> dict[str, Any]:
    """The checked ``meta`` JSON of a policy file's ``arrays``."""
    raw = arrays["meta"]
    try:
        if not (isinstance(raw, np.ndarray) and raw.dtype.kind == "U" and raw.ndim == 0):
            raise ValueError(f"meta is not a 0-d text array but {type(raw).__name__}")
        meta = json.loads(str(raw[()]))
    except ValueError as error:
        raise AgentFileError(f"{file}: unreadable meta ({error}); {EXPORT_HINT}") from None
    found = meta.get("format") if isinstance(meta, dict) else None
    if found != FORMAT:
        raise AgentFileError(
            f"{file} has format {found!r}, this clue-gym reads {FORMAT!r}; re-export it "
            f"with this version from its agent.zip: {EXPORT_HINT}"
        )
    if meta.get("algo") not in ALGOS:
        raise AgentFileError(
            f"{file}: unknown algorithm {meta.get('algo')!r} (known: {', '.join(ALGOS)})"
        )
    required = {"env_id": str, "obs_dim": int, "action_dim": int, "policy": dict}
    wrong = [key for key, kind in required.items() if not isinstance(meta.get(key), kind)]
    if wrong or not isinstance(meta["policy"].get("kwargs"), dict):
        raise AgentFileError(
            f"{file}: meta lacks or mistypes {', '.join(wrong) or 'policy.kwargs'}; re-export "
            f"it: {EXPORT_HINT}"
        )
    return meta


def _normalizer(arrays: Mapping[str, Any], meta: Mapping[str, Any], file: Path) -> ObsNormalizer:
    """The observation statistics, checked against ``meta``'s ``obs_dim``."""
    names = [f"normalizer.{name}" for name in NORMALIZER_FIELDS]
    missing = [name for name in (*names, *SPACE_MEMBERS) if name not in arrays]
    if missing:
        raise AgentFileError(f"{file} lacks {', '.join(missing)}; re-export it: {EXPORT_HINT}")
    mean, var, count, clip_obs, epsilon = (np.asarray(arrays[name]) for name in names)
    try:
        normalizer = ObsNormalizer(
            mean.astype(np.float64),
            var.astype(np.float64),
            float(count),
            float(clip_obs),
            float(epsilon),
        )
    except (ValueError, TypeError) as error:
        raise AgentFileError(f"{file}: damaged normaliser ({error}); {EXPORT_HINT}") from None
    shapes = {name: np.shape(arrays[name]) for name in ("normalizer.mean", *SPACE_MEMBERS)}
    if any(shape != (meta["obs_dim"],) for shape in shapes.values()):
        raise AgentFileError(
            f"{file}: meta says obs_dim {meta['obs_dim']} but the sizes are {shapes}; the file "
            f"mixes two agents: {EXPORT_HINT}"
        )
    return normalizer


def _policy(arrays: Mapping[str, Any], meta: Mapping[str, Any], file: Path, device: str) -> Any:
    """The SB3 policy of ``meta``'s options with the file's parameters, in eval mode."""
    from gymnasium import spaces
    from stable_baselines3.common.utils import ConstantSchedule  # the optimiser is never stepped

    algo, spec = meta["algo"], meta["policy"]
    cls = algorithm_class(algo).policy_aliases["MlpPolicy"]
    if spec.get("class") != cls.__name__:
        raise AgentFileError(
            f"{file} holds a {spec.get('class')!r} policy, this clue-gym builds {algo} as "
            f"{cls.__name__}; re-export it with this version: {EXPORT_HINT}"
        )
    known = {"meta", *(f"normalizer.{name}" for name in NORMALIZER_FIELDS), *SPACE_MEMBERS}
    unexpected = sorted(k for k in arrays if k not in known and not k.startswith("policy."))
    if unexpected:
        raise AgentFileError(
            f"{file} has members a policy file does not: {', '.join(unexpected)} (expected meta, "
            f"normalizer.*, observation_space.*, policy.*); {EXPORT_HINT}"
        )
    low, high = (np.asarray(arrays[name], dtype=np.float32) for name in SPACE_MEMBERS)
    if np.isnan(low).any() or np.isnan(high).any() or (low > high).any():
        raise AgentFileError(
            f"{file}: its observation space bounds are NaN or have low > high; the file is "
            f"damaged or edited; re-export it: {EXPORT_HINT}"
        )
    action_space = spaces.Box(-1.0, 1.0, (meta["action_dim"],), dtype=np.float32)
    try:
        kwargs = {**spec["kwargs"], "activation_fn": _activation(spec["kwargs"])}
        observation_space = spaces.Box(low, high, dtype=np.float32)
        policy = cls(observation_space, action_space, ConstantSchedule(0.0), **kwargs)
    except (TypeError, ValueError) as error:
        raise AgentFileError(
            f"{file}: cannot build an {algo} {cls.__name__} from its options "
            f"{spec['kwargs']} ({error}); re-export it with this version: {EXPORT_HINT}"
        ) from None
    policy = policy.to(device)
    _load_parameters(policy, arrays, algo, file)
    policy.set_training_mode(False)
    return policy


def _activation(kwargs: Mapping[str, Any]) -> Any:
    """The ``torch.nn`` activation class named in ``kwargs["activation_fn"]``."""
    import torch

    name = kwargs.get("activation_fn")
    found = getattr(torch.nn, name, None) if isinstance(name, str) else None
    if not (isinstance(found, type) and issubclass(found, torch.nn.Module)):
        raise ValueError(f"activation_fn {name!r} is not a torch.nn module")
    return found


def _load_parameters(policy: Any, arrays: Mapping[str, Any], algo: str, file: Path) -> None:
    """Copy the file's ``policy.*`` arrays into ``policy`` (all PPO keys; SAC/TD3 the actor)."""
    import torch

    saved = {k.removeprefix("policy."): v for k, v in arrays.items() if k.startswith("policy.")}
    state = policy.state_dict()
    unexpected = sorted(f"policy.{k}" for k in set(saved) - set(state))
    missing = sorted(
        f"policy.{k}" for k in set(state) - set(saved) if not k.startswith(_LEFT_OUT[algo])
    )
    wrong = {
        f"policy.{k}": (tuple(np.shape(v)), tuple(state[k].shape))
        for k, v in saved.items()
        if k in state and tuple(np.shape(v)) != tuple(state[k].shape)
    }
    not_finite = sorted(
        f"policy.{k}"
        for k, v in saved.items()
        if np.asarray(v).dtype.kind not in "fiub" or not np.isfinite(np.asarray(v)).all()
    )
    if not_finite:
        raise AgentFileError(
            f"{file}: parameters that are not finite numbers ({', '.join(not_finite[:3])}"
            f"{', ...' if len(not_finite) > 3 else ''}): the file is damaged or edited; "
            f"re-export it: {EXPORT_HINT}"
        )
    if unexpected or missing or wrong:
        problems = [
            f"unexpected parameters {unexpected}" if unexpected else "",
            f"missing parameters {missing}" if missing else "",
            f"shapes (file, policy) {wrong}" if wrong else "",
        ]
        raise AgentFileError(
            f"{file}: its parameters do not fit the {algo} policy its options build: "
            f"{'; '.join(p for p in problems if p)}; re-export it: {EXPORT_HINT}"
        )
    result = policy.load_state_dict(
        {k: torch.as_tensor(v) for k, v in saved.items()}, strict=algo == "ppo"
    )
    assert not result.unexpected_keys and all(
        k.startswith(_LEFT_OUT[algo]) for k in result.missing_keys
    ), result


# -- command line -------------------------------------------------------------------------
def main(argv: Sequence[str] | None = None) -> int:
    """``python -m agents.model_free.policy_file --model RUN_OR_ZIP --out PATH.npz``.

    Exports the agent's policy, reads it back and compares its deterministic actions with the
    original's on ``--observations`` observations of the training env (random actions step
    it). Exit code 0 when they are identical, 1 when not, 2 on a usage error.
    """
    parser = argparse.ArgumentParser(
        prog="python -m agents.model_free.policy_file",
        description="Write the policy file (.npz, no pickles, actor only) of a trained SB3 "
        "agent, to ship in agents/model_free/pretrained/.",
    )
    parser.add_argument("--model", required=True, help="agent.zip or the run folder holding it")
    parser.add_argument(
        "--allow-pickle",
        action="store_true",
        help="load the agent file although its cloudpickled objects run code as they load "
        "(required: only for files you trust)",
    )
    parser.add_argument("--out", required=True, help="the .npz policy file to write")
    parser.add_argument("--seed", type=int, default=0, help="seed of the check's env episode")
    parser.add_argument("--observations", type=int, default=64, help="observations checked")
    args = parser.parse_args(argv)
    try:
        source = Path(args.model)
        if source.is_dir():  # the agent file, not the run folder's policy.npz
            source = source / "agent.zip"
        agent = SB3Agent.load(source, allow_pickle=args.allow_pickle)
        export_policy(agent, args.out)
        exported = load_policy(args.out)
    except (FileNotFoundError, ValueError) as error:  # AgentFileError is a ValueError
        parser.error(str(error))
    size = Path(args.out).stat().st_size / 1024
    print(f"wrote {args.out}: {size:.1f} KB, {agent!r}")
    observations = _observations(agent.info, args.observations, args.seed)
    delta = np.abs(agent.predict(observations)[0] - exported.predict(observations)[0]).max()
    same = delta == 0.0
    print(
        f"deterministic actions on {len(observations)} observations of {agent.info.env_id}: "
        f"max |Δ| = {delta:.3g} °C " + ("(identical)" if same else "(NOT identical)")
    )
    return 0 if same else 1


def _observations(info: SB3AgentInfo, n: int, seed: int) -> np.ndarray:
    """``(n, obs_dim)`` raw observations of ``info``'s env under random actions."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the env ids)

    env = gym.make(info.env_id, **dict(info.env_kwargs))
    env.action_space.seed(seed)
    rows = [env.reset(seed=seed)[0]]
    while len(rows) < n:
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        rows.append(env.reset()[0] if terminated or truncated else obs)
    env.close()
    return np.stack(rows)


if __name__ == "__main__":
    sys.exit(main())
