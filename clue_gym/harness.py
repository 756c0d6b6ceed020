"""The evaluation harness: run an agent on a five-zone env, log every step, summarise.

::

    import clue_gym
    from clue_gym.harness import evaluate

    result = evaluate("sinergym-rbc", "CLUE-5Zone-Pittsburgh-v0", period="jan", seed=0)
    print(result.to_frame().T)
    result.to_csv("log.csv"); result.to_json("run.json"); result.plot("day.png")

``agent`` is a registry name or any object with SB3's ``predict`` (our agents, SB3 models).
The harness reads the physics from ``step()``'s ``info`` (it never recomputes it), times each
``predict`` call alone with :func:`time.perf_counter`, records ``last_decision`` where the agent
has one (:class:`clue_gym.agent.SupportsLastDecision`), and, unless told not to, runs the
building's :class:`agents.DefaultSchedule` on the same env, period and seeds so every result
carries ``*_vs_default`` comparisons. Metric conventions are in :mod:`clue_gym.metrics`.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

import gymnasium as gym
import numpy as np
import pandas as pd

from agents.progress import showing_build_progress
from agents.provenance import jsonable
from clue_gym.agent import Agent, SupportsLastDecision
from clue_gym.agents_registry import agent_spec
from clue_gym.metrics import DEFAULT_TOLERANCE_K, Metrics, check_tolerance, compute_metrics
from clue_gym.results import EvalResult, git_revision, package_version
from envs import FiveZoneEnv, unwrap_five_zone
from envs.layout import action_names

__all__ = [
    "EnvOptions",
    "EvalResult",
    "Period",
    "SetupError",
    "evaluate",
    "parse_period",
    "run_episodes",
]

Period = str | tuple[str, int]
"""``"jan"``..``"dec"``, ``"year"``, or ``(start "MM-DD", days)``."""


@dataclass(frozen=True)
class EnvOptions:
    """The env's construction options other than the period (``gymnasium.make`` keywords)."""

    forecast_steps: int = 20
    """Steps F of the disturbance forecast in the observation (0 removes it)."""
    shared_setpoints: bool = False
    """One (heating, cooling) pair for all zones instead of one per zone."""
    reward: Literal["clue", "sinergym"] = "clue"
    """Reward function: "clue" (the CLUE paper's) or "sinergym" (Sinergym's linear reward)."""
    weather_noise: bool = False
    """Perturb the weather (seeded by the episode seed)."""
    forecast_noise: bool = False
    """Perturb the forecast the agent sees (the true weather is unchanged)."""
    warmup_days: int = 7
    """Days simulated under the default schedule before the period, to settle the state."""
    holidays: tuple[str, ...] = ()
    """Extra holidays as "MM-DD"; they follow the weekend/holiday thermostat schedule."""
    hemisphere: Literal["auto", "north", "south"] = "auto"
    """Seasons of the comfort band: "auto" (the weather site's, from its latitude), "north"
    (summer Jun 1-Sep 30) or "south" (Dec 1-Mar 31)."""
    faults: str | None = None
    """A fault scenario of envs.faults.FAULT_SCENARIOS (e.g. temperature-stuck) wrapped around
    the env: sensors or a thermostat fail from the second day's 08:00."""

    def __post_init__(self) -> None:
        from envs.faults import FAULT_SCENARIOS

        if self.faults is not None and self.faults not in FAULT_SCENARIOS:
            raise ValueError(
                f"unknown fault scenario {self.faults!r}; known: {', '.join(FAULT_SCENARIOS)}"
            )

    def to_kwargs(self) -> dict[str, Any]:
        """The ``gymnasium.make`` keywords (the fault scenario is a wrapper, not one)."""
        kwargs = dataclasses.asdict(self)
        kwargs.pop("faults")
        return kwargs


class SetupError(ValueError):
    """The env or the agent could not be built (a bad option, file or device): raised by
    :func:`evaluate` before any episode runs, with the cause's one-line message."""


def parse_period(text: str | Period) -> Period:
    """A period from its CLI form: ``jan``..``dec``, ``year`` or ``MM-DD:DAYS`` (``01-09:1``).

    Tuples ``(start "MM-DD", days)`` pass through; every period is checked against the env's
    own parser (:func:`envs.parse_period`).

    Raises:
        ValueError: not one of those forms (the message lists them).
    """
    from envs import parse_period as env_parse_period

    period: Period
    if isinstance(text, tuple | list):
        period = (str(text[0]), int(text[1]))
    elif ":" in text:
        start, _, days = text.strip().partition(":")
        period = (start.strip(), int(days)) if days.strip().isdigit() else ("", 0)
    else:
        period = text.strip().lower()
    try:
        env_parse_period(period)
    except ValueError:
        raise ValueError(
            f"period {text!r} is not a month (jan, jul, ...), year, or MM-DD:DAYS "
            f"(e.g. 01-09:1 for one day from January 9)"
        ) from None
    return period


def evaluate(
    agent: Agent | str,
    env_or_id: gym.Env | str,
    *,
    period: Period | None = None,
    seed: int = 0,
    episodes: int = 1,
    env_options: EnvOptions = EnvOptions(),
    agent_config: Any | None = None,
    tolerance: float = DEFAULT_TOLERANCE_K,
    baseline: bool = True,
    progress: bool | None = None,
) -> EvalResult:
    """Run ``agent`` for ``episodes`` episodes and summarise.

    Args:
        agent: a registered agent name (built for the env with ``agent_config``) or an object
            with SB3's ``predict``.
        env_or_id: a registered env id, or an env instance (possibly wrapped).
        period: for an env id, the simulated period (None means ``"jan"``); must stay None for
            an env instance, whose period was fixed when it was made.
        seed: episode k is reset with seed ``seed + k``.
        episodes: number of episodes.
        env_options: ``gymnasium.make`` options for an env id; must stay default for an
            instance.
        agent_config: the registered agent's config (None: its defaults); only with a name.
        tolerance: K; a zone-step violates comfort when its violation exceeds this
            (default 0.01 K, see :mod:`clue_gym.metrics`).
        baseline: also run ``DefaultSchedule`` on the same env and seeds and attach the
            ``*_vs_default`` comparison; a DefaultSchedule agent is its own baseline (ratios 1,
            deltas 0) and is not run twice.
        progress: show a tqdm bar; None shows it only when stderr is a terminal.

    Returns:
        The :class:`EvalResult` (log, metrics, baseline metrics, comparison, config).

    Raises:
        TypeError: an env instance that does not wrap a ``FiveZoneEnv``.
    """
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    tolerance = check_tolerance(tolerance)  # before the episode, not after it
    try:
        env, owned = _resolve_env(env_or_id, period, env_options)
    except (ValueError, OSError) as error:  # the env's own checks: a bad option or file
        raise SetupError(f"cannot make the env: {error}") from error
    try:
        base = unwrap_five_zone(env)
        try:
            # the build's own bars (collection, fitting, training) when the episode's is shown
            with showing_build_progress(not _progress_disabled(progress)):
                agent_name, agent, config_dict = _resolve_agent(agent, env, agent_config)
        except (ValueError, OSError) as error:  # a bad model file, option or device
            raise SetupError(f"cannot build the agent: {error}") from error
        step_hours, floor_area = float(base.step_hours), float(base.floor_area_m2)
        log = run_episodes(
            agent, env, seed=seed, episodes=episodes, progress=progress, desc=agent_name
        )
        config = _run_config(
            env, base, agent_name, config_dict, seed, episodes, tolerance, baseline
        )
        if env_options.faults is not None:
            config["faults"] = env_options.faults
        result = EvalResult(
            run_name=run_name(config["env_id"], agent_name, config["period"], seed),
            config=config,
            log=log,
            metrics=compute_metrics(
                log, step_hours=step_hours, floor_area_m2=floor_area, tolerance=tolerance
            ),
            step_hours=step_hours,
            floor_area_m2=floor_area,
            version=package_version(),
            git_revision=git_revision(),
            world=base.world,
        )
        if baseline:
            result = result.with_baseline(
                result.metrics
                if _is_default_schedule(agent)
                else _default_schedule_metrics(env, seed, episodes, tolerance, progress)
            )
        return result
    finally:
        if owned:
            env.close()


def _default_schedule_metrics(
    env: gym.Env, seed: int, episodes: int, tolerance: float, progress: bool | None
) -> Metrics:
    """The DefaultSchedule's metrics on the same (unwrapped) env and seeds: the baseline."""
    from agents.rule_based import DefaultSchedule

    base = unwrap_five_zone(env)
    log = run_episodes(
        DefaultSchedule.for_env(base),
        base,
        seed=seed,
        episodes=episodes,
        progress=progress,
        desc="default-schedule (baseline)",
    )
    return compute_metrics(
        log,
        step_hours=float(base.step_hours),
        floor_area_m2=float(base.floor_area_m2),
        tolerance=tolerance,
    )


def run_name(env_id: str, agent: str, period: str, seed: int) -> str:
    """The deterministic run name ``{env_id}__{agent}__{period}__{seed}``."""
    return f"{env_id}__{agent}__{period}__{seed}"


def run_episodes(
    agent: Agent,
    env: gym.Env,
    *,
    seed: int,
    episodes: int,
    progress: bool | None = None,
    desc: str = "",
) -> pd.DataFrame:
    """Roll ``agent`` out in ``env`` and return the per-step log.

    Args:
        agent: anything with SB3's ``predict``; called with one observation ``(obs_dim,)``.
        env: the env; episode k starts from ``env.reset(seed=seed + k)``.
        seed: the first episode's seed.
        episodes: number of episodes.
        progress: tqdm bar on/off; None: on when stderr is a terminal.
        desc: the bar's label.

    Returns:
        One row per step: ``episode``, ``step``, ``timestamp``, the flattened ``info``
        (per-zone arrays as ``<key>_<z>``), the requested ``action_<name>`` values,
        ``decision_ms`` and ``decision_<key>`` from ``last_decision`` (its 1-D arrays as
        ``decision_<key>_1..n``). The decision columns of row t are the decision made for step
        t, so ``decision_predicted_temperature_<z>`` of row t predicts ``zone_temperature_<z>``
        of the same row (the temperature step t ends at).
    """
    from tqdm.auto import tqdm

    base = env.unwrapped
    names = action_names(bool(getattr(base, "shared_setpoints", False)))
    action_columns = [f"action_{n}" for n in names]
    total = getattr(base, "n_steps", None)
    bar = tqdm(
        total=total * episodes if total else None,
        desc=desc or None,
        unit="step",
        disable=_progress_disabled(progress),
        leave=False,
    )
    rows: list[dict[str, Any]] = []
    with bar:
        for episode in range(episodes):
            obs, _ = env.reset(seed=seed + episode)
            state, start = None, np.ones((1,), dtype=bool)
            done = False
            records: bool | None = None  # whether the agent keeps a last_decision
            while not done:
                t0 = time.perf_counter()
                action, state = agent.predict(
                    obs, state=state, episode_start=start, deterministic=True
                )
                elapsed_ms = (time.perf_counter() - t0) * 1000.0
                start = np.zeros((1,), dtype=bool)
                obs, reward, terminated, truncated, info = env.step(action)
                row = {"episode": episode, **_flatten_info(info), "reward": float(reward)}
                row.update(
                    zip(
                        action_columns,
                        np.asarray(action, dtype=float).ravel().tolist(),
                        strict=False,
                    )
                )
                row["decision_ms"] = elapsed_ms
                if records is None:  # once its first predict ran (a protocol check is slow)
                    records = isinstance(agent, SupportsLastDecision)
                if records:
                    _put_decision_columns(row, agent)
                rows.append(row)
                done = bool(terminated or truncated)
                bar.update(1)
    return _to_frame(rows)


def _flatten_info(info: Mapping[str, Any]) -> dict[str, Any]:
    """Scalars as they are, 1-D arrays as ``<key>_1..n``; other entries are left out."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        if key == "timestamp":
            out[key] = np.datetime64(value, "ns")
        else:
            _put_columns(out, key, value)
    return out


def _put_columns(out: dict[str, Any], key: str, value: Any) -> None:
    """Into ``out``: a numeric or bool scalar as ``{key: value}``, a 1-D one as
    ``{key_1: .., key_n: ..}`` (zones count from 1); anything else (text, 2-D arrays,
    objects) not at all. On every step of every episode: the common types go first."""
    kind = type(value)
    if kind in _PLAIN_SCALARS:  # np.float64 is a float: its column is the same
        out[key] = value
        return
    if kind in _NUMPY_SCALARS:
        out[key] = value.item()
        return
    array = value if kind is np.ndarray else np.asarray(value)
    if array.dtype.kind not in "biuf":
        return
    if array.ndim == 0:
        out[key] = array.item()
    elif array.ndim == 1:
        out.update(zip(_column_names(key, array.shape[0]), array.tolist(), strict=True))


_PLAIN_SCALARS = frozenset((float, int, bool, np.float64))
_NUMPY_SCALARS = frozenset((np.float32, np.int64, np.int32, np.int16, np.int8, np.uint8, np.bool_))


@functools.lru_cache(maxsize=1024)
def _column_names(key: str, n: int) -> tuple[str, ...]:
    """``key_1 .. key_n``."""
    return tuple(f"{key}_{z}" for z in range(1, n + 1))


def _put_decision_columns(out: dict[str, Any], agent: Any) -> None:
    """``last_decision`` as ``decision_<key>`` columns: text and numeric or bool scalars as
    they are, 1-D numeric or bool arrays (per-zone records such as ``predicted_temperature``
    or ``flagged``) as ``decision_<key>_1..n``; other values are left out. ``agent`` is a
    :class:`SupportsLastDecision` (checked once by the caller)."""
    record = agent.last_decision
    if not record:
        return
    for key, value in record.items():
        if isinstance(value, str):
            out[f"decision_{key}"] = value
        else:
            _put_columns(out, f"decision_{key}", value)


def _to_frame(rows: list[dict[str, Any]]) -> pd.DataFrame:
    frame = pd.DataFrame.from_records(rows)
    front = [c for c in ("episode", "step", "timestamp") if c in frame]
    return frame[front + [c for c in frame.columns if c not in front]]


def _progress_disabled(progress: bool | None) -> bool:
    if progress is None:
        import sys

        return not sys.stderr.isatty()
    return not progress


def _resolve_env(
    env_or_id: gym.Env | str, period: Period | None, env_options: EnvOptions
) -> tuple[gym.Env, bool]:
    """The env to run and whether the harness made it (and so must close it)."""
    if isinstance(env_or_id, str):
        from clue_gym.registration import ENV_IDS

        if env_or_id not in ENV_IDS:
            raise ValueError(
                f"unknown env id {env_or_id!r}; valid ids: {', '.join(ENV_IDS)} "
                f"(`clue-gym envs` lists them)"
            )
        period = parse_period("jan" if period is None else period)
        env = gym.make(env_or_id, period=period, **env_options.to_kwargs())
        if env_options.faults is not None:
            from envs.faults import with_faults

            env = with_faults(env, env_options.faults)
        return env, True
    if period is not None or env_options != EnvOptions():
        raise ValueError(
            "period and env_options apply only to an env id; an env instance "
            "already has them: pass the id instead, or make the env with them"
        )
    return env_or_id, False


def _resolve_agent(
    agent: Agent | str, env: gym.Env, config: Any | None
) -> tuple[str, Agent, dict[str, Any]]:
    """``(name, agent, config as a dict)``; names are built from the registry."""
    if isinstance(agent, str):
        spec = agent_spec(agent)
        config = spec.resolve_config_cls()() if config is None else config
        return agent, spec.make(env, config), dataclasses.asdict(config)
    if config is not None:
        raise ValueError(
            "agent_config applies only to a registered agent name; configure "
            "an agent object when you build it"
        )
    if not isinstance(agent, Agent):
        raise TypeError(
            f"{type(agent).__name__} has no predict(observation, state, "
            f"episode_start, deterministic); pass an agent or a registry name"
        )
    return _kebab(type(agent).__name__), agent, {}


def _is_default_schedule(agent: Agent) -> bool:
    """The building's schedule itself (its own baseline), not a controller built on it such
    as ``BandedSchedule``, which is compared with it like any other agent."""
    from agents.rule_based import DefaultSchedule

    return type(agent) is DefaultSchedule


def _kebab(name: str) -> str:
    out = [name[0].lower()]
    for prev, char in zip(name, name[1:], strict=False):
        out.append(f"-{char.lower()}" if char.isupper() and prev.islower() else char.lower())
    return "".join(out)


def _run_config(
    env: gym.Env,
    base: FiveZoneEnv,
    agent_name: str,
    agent_config: dict[str, Any],
    seed: int,
    episodes: int,
    tolerance: float,
    baseline: bool,
) -> dict[str, Any]:
    """Everything needed to rerun the evaluation, JSON-ready (env kwargs from ``env.spec``,
    the period and building from ``base``, the ``FiveZoneEnv`` inside ``env``)."""
    spec = env.spec
    return {
        "env_id": spec.id if spec else type(base).__name__,
        "agent": agent_name,
        "agent_config": jsonable(agent_config),
        "period": str(base.period_label),
        "seed": int(seed),
        "episodes": int(episodes),
        "tolerance": float(tolerance),
        "baseline": bool(baseline),
        "env_kwargs": jsonable(dict(spec.kwargs) if spec else {}),
        "city": str(base.city),
        "hemisphere": str(base.hemisphere),  # the comfort band's seasons (the reward's)
        "period_start": str(base.period_start),
        "n_steps": int(base.n_steps),
        "step_hours": float(base.step_hours),
        "floor_area_m2": float(base.floor_area_m2),
    }
